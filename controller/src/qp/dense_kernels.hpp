#pragma once

// The level-2 and width-4 blocked kernels of the active-set solver's factorisation (column-major,
// leading dimension ld), in two builds of one source: `baseline` for every x86-64 CPU (SSE2, as the
// rest of the library) and `avx2` with AVX2 and FMA for the CPUs that have them, chosen
// once at run time (select()). Eigen's own kernels stay SSE2 in a portable build; these
// loops are the ones that dominate a solve whose H changes every tick (entering the warm
// set afresh: J'n and the reflection of J for every side, and the Cholesky factor).

namespace odilab::controller::qp::kernels {

// Width of the blocks of gemm_n4 and gemm_t4_sub.
constexpr int kBlockWidth = 4;

struct Kernels {
  // y = A' x for A rows x cols.
  void (*gemv_t)(const double* A, int ld, int rows, int cols, const double* x, double* y);
  // y += A x for A rows x cols.
  void (*gemv_add)(const double* A, int ld, int rows, int cols, const double* x, double* y);
  // A -= w v' for A rows x cols.
  void (*rank1_sub)(double* A, int ld, int rows, int cols, const double* w, const double* v);
  // W = A V for A rows x cols and V cols x 4 (W: rows x 4, leading dimension ldw).
  void (*gemm_n4)(const double* A, int ld, int rows, int cols, const double* V, int ldv, double* W,
                  int ldw);
  // A -= W V' for A rows x cols, W rows x 4, V cols x 4.
  void (*gemm_t4_sub)(double* A, int ld, int rows, int cols, const double* W, int ldw,
                      const double* V, int ldv);
  const char* name;
};

const Kernels& baseline();
// nullptr when this build or this CPU has no AVX2 and FMA.
const Kernels* avx2();
// avx2() when available unless `baseline_only`, else baseline().
const Kernels& select(bool baseline_only);

}  // namespace odilab::controller::qp::kernels
