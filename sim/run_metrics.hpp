#pragma once
// Summary figures of a run from the controller-period samples: overshoot,
// settling time and steady-state error per depth change, peak force,
// learning times. Depth changes come from the cut geometry; each is timed
// when the cutter's leading edge (axis + local radius at the deeper depth;
// smaller than D/2 on a ball end) reaches it, and judged on
// the samples up to the next change.

#include <vector>

#include "core/feed_controller.hpp"
#include "sim/run_result.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::sim {

class RunMetrics {
 public:
  explicit RunMetrics(const Scenario& scenario);
  /// One controller-period sample.
  void add(double t_s, double x_mm, double force_n, bool cutting, core::LearningPhase phase);
  /// Fills the event list and the derived figures of `summary`.
  void finish(RunSummary& summary) const;

 private:
  struct Sample {
    double t_s;
    double x_mm;
    double force_n;
    bool cutting;
  };
  struct Change {
    double x_mm;
    double before_mm;
    double after_mm;
    double reach_mm;  // radius of the cutter at the deeper of the two depths
  };

  double reference_n_;
  double band_;
  std::vector<Change> changes_;
  std::vector<Sample> samples_;
  double peak_n_ = 0.0;
  double entry_t_s_ = -1.0;
  double ebp_done_t_s_ = -1.0;
  double sn_done_t_s_ = -1.0;
};

}  // namespace cncfnn::sim
