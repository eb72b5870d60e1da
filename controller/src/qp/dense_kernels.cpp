#include "dense_kernels.hpp"

namespace odilab::controller::qp::kernels {

#define ODILAB_KERNEL_DECLARE(ns)                                                                \
  namespace ns {                                                                                 \
  void gemv_t(const double* A, int ld, int rows, int cols, const double* x, double* y);          \
  void gemv_add(const double* A, int ld, int rows, int cols, const double* x, double* y);        \
  void rank1_sub(double* A, int ld, int rows, int cols, const double* w, const double* v);       \
  void gemm_n4(const double* A, int ld, int rows, int cols, const double* V, int ldv, double* W, \
               int ldw);                                                                         \
  void gemm_t4_sub(double* A, int ld, int rows, int cols, const double* W, int ldw,              \
                   const double* V, int ldv);                                                    \
  }
ODILAB_KERNEL_DECLARE(baseline_build)
#if defined(__x86_64__)
ODILAB_KERNEL_DECLARE(avx2_build)
#endif
#undef ODILAB_KERNEL_DECLARE

const Kernels& baseline() {
  static const Kernels k{&baseline_build::gemv_t,      &baseline_build::gemv_add,
                         &baseline_build::rank1_sub,   &baseline_build::gemm_n4,
                         &baseline_build::gemm_t4_sub, "baseline"};
  return k;
}

const Kernels* avx2() {
#if defined(__x86_64__)
  // __builtin_cpu_init first: a Solver constructed during static initialisation may get here
  // before libgcc's own constructor has read the CPU's features.
  static const bool supported = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  static const Kernels k{&avx2_build::gemv_t,  &avx2_build::gemv_add,    &avx2_build::rank1_sub,
                         &avx2_build::gemm_n4, &avx2_build::gemm_t4_sub, "avx2"};
  return supported ? &k : nullptr;
#else
  return nullptr;
#endif
}

const Kernels& select(bool baseline_only) {
  const Kernels* fast = baseline_only ? nullptr : avx2();
  return fast != nullptr ? *fast : baseline();
}

}  // namespace odilab::controller::qp::kernels
