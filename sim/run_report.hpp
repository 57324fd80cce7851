#pragma once
// Text forms of a run: CSV trace rows, JSON summary, the side-by-side
// comparison table (plain text and Markdown).

#include <ostream>
#include <string>
#include <vector>

#include "sim/run_result.hpp"

namespace cncfnn::sim {

/// Header line of the CSV trace (no newline).
[[nodiscard]] std::string trace_csv_header();
/// One CSV row (no newline).
[[nodiscard]] std::string trace_csv_row(const TraceRow& row);

/// The summary as a JSON object (negative "not available" values as null).
[[nodiscard]] std::string summary_to_json(const RunSummary& summary);

/// Side-by-side table of several runs of one scenario (one column each).
[[nodiscard]] std::string comparison_table(const std::vector<RunSummary>& runs);
[[nodiscard]] std::string comparison_markdown(const std::vector<RunSummary>& runs);
/// Overshoot per depth change (rows) for each run (columns), beside the floor
/// of the loop measured by the react-at-once device (sim/reaction_bound_controller.hpp).
/// As a Markdown table; `floor` must have run on the same scenario.
[[nodiscard]] std::string overshoot_markdown(const std::vector<RunSummary>& runs, const RunSummary& floor);

}  // namespace cncfnn::sim
