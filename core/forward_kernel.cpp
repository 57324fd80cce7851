#include "core/forward_kernel.hpp"

namespace cncfnn::core {

bool cpu_has_avx2_fma() noexcept {
#if defined(CNCFNN_HAVE_AVX2_KERNEL)
  // Baseline code: this must run on any x86-64 to decide.
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

namespace {
bool is_gaussian_min_2x7(const FnnShape& s) noexcept {
  return s.inputs == 2 && s.terms == 7 && s.tnorm == TNorm::kMin && !s.any_fnn5();  // every input Gaussian
}
}  // namespace

bool forward_kernel_supported(ForwardKernel kernel, const FnnShape& shape) noexcept {
  switch (kernel) {
    case ForwardKernel::kGeneric: return true;
    case ForwardKernel::kFixed2x7: return is_gaussian_min_2x7(shape);
    case ForwardKernel::kAvx2Fma2x7: return is_gaussian_min_2x7(shape) && cpu_has_avx2_fma();
  }
  return false;
}

ForwardKernel best_forward_kernel(const FnnShape& shape) noexcept {
  for (auto k : {ForwardKernel::kAvx2Fma2x7, ForwardKernel::kFixed2x7}) {
    if (forward_kernel_supported(k, shape)) return k;
  }
  return ForwardKernel::kGeneric;
}

std::string_view to_string(ForwardKernel kernel) noexcept {
  switch (kernel) {
    case ForwardKernel::kGeneric: return "generic";
    case ForwardKernel::kFixed2x7: return "fixed-2x7";
    case ForwardKernel::kAvx2Fma2x7: return "avx2-fma-2x7";
  }
  return "unknown";
}

}  // namespace cncfnn::core
