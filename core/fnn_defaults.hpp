#pragma once
// The default (untrained) model of Zhou et al.: seven Gaussian terms NB..PB
// evenly spaced on [-6, 6], adjacent terms crossing at membership 0.5, and the
// paper's Table 1 as the initial consequents (NB..PB = -6..6).
//
// Sign convention (NOTES.md item 1): Table 1 is read with e = F_m - F_r and
// ec = F_m,k - F_m,k-1, so force above the reference (e positive) gives a
// negative output (a feed decrease). Eq. (56) prints e = F_r - F_m, which with
// Table 1 would be positive feedback; we do not use it.

#include <array>
#include <span>
#include <string_view>

#include "core/fnn_params.hpp"
#include "core/fnn_shape.hpp"

namespace cncfnn::core {

/// Table 1 of Zhou et al. in label indices 0..6 (NB..PB); rows e, columns ec.
inline constexpr std::array<std::array<int, 7>, 7> kZhouTable1 = {{
    {6, 6, 6, 6, 5, 4, 3},  // e = NB
    {6, 6, 5, 5, 4, 3, 2},  // e = NM
    {6, 5, 5, 4, 3, 2, 1},  // e = NS
    {5, 4, 4, 3, 2, 2, 1},  // e = ZO
    {4, 4, 3, 2, 1, 1, 0},  // e = PS
    {4, 3, 2, 1, 1, 0, 0},  // e = PM
    {3, 2, 1, 0, 0, 0, 0},  // e = PB
}};

/// Names of the seven terms.
inline constexpr std::array<std::string_view, 7> kSevenLabels = {"NB", "NM", "NS", "ZO",
                                                                 "PS", "PM", "PB"};

/// Value on the universe of term `index` when `terms` are evenly spaced.
[[nodiscard]] double term_value(int index, int terms) noexcept;

/// Width that makes adjacent evenly spaced Gaussian terms cross at 0.5.
[[nodiscard]] double default_sigma(int terms) noexcept;

/// Nearest term index to a value on the universe (clamped to the ends).
[[nodiscard]] int nearest_term(double value, int terms) noexcept;

/// Label of a term: NB..PB for seven terms, otherwise "T<index>".
[[nodiscard]] std::string_view term_label(int index, int terms) noexcept;

/// Default model. `input_gains` (n) and `output_gains` (m) give wa and wf.
/// Consequents: Table 1 for 2 inputs x 7 terms; otherwise the same sign
/// convention generalised, We_l = clamp(-sum_i value(j_i), -6, 6) snapped to
/// the nearest term. Throws std::invalid_argument on a size mismatch.
[[nodiscard]] FnnParams default_params(const FnnShape& shape, std::span<const double> input_gains,
                                       std::span<const double> output_gains);

}  // namespace cncfnn::core
