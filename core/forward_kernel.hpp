#pragma once
// Which implementation evaluates layers C-F of an FnnNetwork. All compute the
// same network (tests/core/forward_kernel_test.cpp: <= 1e-14 relative to the
// generic path); FnnNetwork picks best_forward_kernel() at construction.

#include <cstdint>
#include <string_view>

#include "core/fnn_shape.hpp"

namespace cncfnn::core {

enum class ForwardKernel : std::uint8_t {
  kGeneric = 0,      ///< any shape: Eigen over the n x T memberships, then a loop over the rules
  kFixed2x7 = 1,     ///< 2 inputs x 7 Gaussian terms, min: fixed-size Eigen, baseline x86-64
  kAvx2Fma2x7 = 2,   ///< same shape: AVX2+FMA kernel with its own exp, one pass over the rules
};

/// True if this CPU runs AVX2 and FMA code and the AVX2 kernel was built in.
[[nodiscard]] bool cpu_has_avx2_fma() noexcept;
/// True if `kernel` can evaluate a network of `shape` on this CPU.
[[nodiscard]] bool forward_kernel_supported(ForwardKernel kernel, const FnnShape& shape) noexcept;
/// The fastest supported kernel for `shape` on this CPU.
[[nodiscard]] ForwardKernel best_forward_kernel(const FnnShape& shape) noexcept;
[[nodiscard]] std::string_view to_string(ForwardKernel kernel) noexcept;

}  // namespace cncfnn::core
