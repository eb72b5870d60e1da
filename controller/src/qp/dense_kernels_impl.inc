// Body of the dense kernels, included by dense_kernels_baseline.cpp and
// dense_kernels_avx2.cpp with ODILAB_KERNEL_NAMESPACE, ODILAB_KERNEL_TARGET (the function
// attribute selecting the instruction set) and ODILAB_KERNEL_WIDTH (doubles per vector
// register: 2 for SSE2, 4 for AVX2) defined. Only loops over raw arrays and GCC vector types,
// so that no inline function of a shared header is emitted with AVX2 instructions.
//
// Each kernel walks eight rows at a time (kRows / kWidth registers per column), keeping
// the accumulators or the block of W in registers while it sweeps the columns, so each
// element of A is loaded (and, for the updates, stored) once per call.

#include "dense_kernels.hpp"

namespace odilab::controller::qp::kernels::ODILAB_KERNEL_NAMESPACE {
namespace {

constexpr int kWidth = ODILAB_KERNEL_WIDTH;
constexpr int kRows = 8;
constexpr int kVecs = kRows / kWidth;

using Vec = double __attribute__((vector_size(kWidth * sizeof(double))));

#define ODILAB_LOAD(v, p) __builtin_memcpy(&(v), (p), sizeof(Vec))
#define ODILAB_STORE(p, v) __builtin_memcpy((p), &(v), sizeof(Vec))

// Sum of all lanes of kVecs accumulators.
ODILAB_KERNEL_TARGET inline double lane_sum(const Vec (&acc)[kVecs]) {
  Vec sum = acc[0];
  for (int v = 1; v < kVecs; ++v) {
    sum += acc[v];
  }
  double total = 0.0;
  for (int lane = 0; lane < kWidth; ++lane) {
    total += sum[lane];
  }
  return total;
}

}  // namespace

ODILAB_KERNEL_TARGET void gemv_t(const double* __restrict A, int ld, int rows, int cols,
                                 const double* __restrict x, double* __restrict y) {
  // Four columns at a time share each load of x (then the remaining columns one by one).
  const long l = ld;
  int c = 0;
  for (; c + 4 <= cols; c += 4) {
    const double* a = A + c * l;
    Vec acc[4][kVecs] = {};
    int i = 0;
    for (; i + kRows <= rows; i += kRows) {
      Vec xv[kVecs];
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_LOAD(xv[v], x + i + v * kWidth);
      }
      for (int j = 0; j < 4; ++j) {
        for (int v = 0; v < kVecs; ++v) {
          Vec av;
          ODILAB_LOAD(av, a + j * l + i + v * kWidth);
          acc[j][v] += av * xv[v];
        }
      }
    }
    Vec s0 = acc[0][0];
    Vec s1 = acc[1][0];
    Vec s2 = acc[2][0];
    Vec s3 = acc[3][0];
    for (int v = 1; v < kVecs; ++v) {
      s0 += acc[0][v];
      s1 += acc[1][v];
      s2 += acc[2][v];
      s3 += acc[3][v];
    }
#if ODILAB_KERNEL_WIDTH == 4
    // Shuffle tree: pairwise sums within s0, s1 and within s2, s3, then across halves.
#if defined(__clang__)
    const Vec h01 =
        __builtin_shufflevector(s0, s1, 0, 4, 2, 6) + __builtin_shufflevector(s0, s1, 1, 5, 3, 7);
    const Vec h23 =
        __builtin_shufflevector(s2, s3, 0, 4, 2, 6) + __builtin_shufflevector(s2, s3, 1, 5, 3, 7);
    Vec sums = __builtin_shufflevector(h01, h23, 0, 1, 4, 5) +
               __builtin_shufflevector(h01, h23, 2, 3, 6, 7);
#else
    using Mask = long long __attribute__((vector_size(4 * sizeof(long long))));
    const Vec h01 =
        __builtin_shuffle(s0, s1, Mask{0, 4, 2, 6}) + __builtin_shuffle(s0, s1, Mask{1, 5, 3, 7});
    const Vec h23 =
        __builtin_shuffle(s2, s3, Mask{0, 4, 2, 6}) + __builtin_shuffle(s2, s3, Mask{1, 5, 3, 7});
    Vec sums = __builtin_shuffle(h01, h23, Mask{0, 1, 4, 5}) +
               __builtin_shuffle(h01, h23, Mask{2, 3, 6, 7});
#endif
#else
    Vec sums = {s0[0] + s0[1], s1[0] + s1[1]};
    Vec sums_hi = {s2[0] + s2[1], s3[0] + s3[1]};
#endif
    for (int r = i; r < rows; ++r) {
      const double xr = x[r];
#if ODILAB_KERNEL_WIDTH == 4
      sums[0] += a[r] * xr;
      sums[1] += a[l + r] * xr;
      sums[2] += a[2 * l + r] * xr;
      sums[3] += a[3 * l + r] * xr;
#else
      sums[0] += a[r] * xr;
      sums[1] += a[l + r] * xr;
      sums_hi[0] += a[2 * l + r] * xr;
      sums_hi[1] += a[3 * l + r] * xr;
#endif
    }
    ODILAB_STORE(y + c, sums);
#if ODILAB_KERNEL_WIDTH == 2
    ODILAB_STORE(y + c + 2, sums_hi);
#endif
  }
  for (; c < cols; ++c) {
    const double* a = A + c * l;
    Vec acc[kVecs] = {};
    int i = 0;
    for (; i + kRows <= rows; i += kRows) {
      for (int v = 0; v < kVecs; ++v) {
        Vec av;
        Vec xv;
        ODILAB_LOAD(av, a + i + v * kWidth);
        ODILAB_LOAD(xv, x + i + v * kWidth);
        acc[v] += av * xv;
      }
    }
    y[c] = lane_sum(acc);
    for (int r = i; r < rows; ++r) {
      y[c] += a[r] * x[r];
    }
  }
}

ODILAB_KERNEL_TARGET void gemv_add(const double* __restrict A, int ld, int rows, int cols,
                                   const double* __restrict x, double* __restrict y) {
  const long l = ld;
  int i = 0;
  for (; i + kRows <= rows; i += kRows) {
    Vec acc[kVecs];
    for (int v = 0; v < kVecs; ++v) {
      ODILAB_LOAD(acc[v], y + i + v * kWidth);
    }
    for (int c = 0; c < cols; ++c) {
      const double xc = x[c];
      for (int v = 0; v < kVecs; ++v) {
        Vec av;
        ODILAB_LOAD(av, A + c * l + i + v * kWidth);
        acc[v] += av * xc;
      }
    }
    for (int v = 0; v < kVecs; ++v) {
      ODILAB_STORE(y + i + v * kWidth, acc[v]);
    }
  }
  for (; i < rows; ++i) {
    double sum = y[i];
    for (int c = 0; c < cols; ++c) {
      sum += A[c * l + i] * x[c];
    }
    y[i] = sum;
  }
}

ODILAB_KERNEL_TARGET void rank1_sub(double* __restrict A, int ld, int rows, int cols,
                                    const double* __restrict w, const double* __restrict v) {
  const long l = ld;
  int i = 0;
  for (; i + kRows <= rows; i += kRows) {
    Vec wv[kVecs];
    for (int k = 0; k < kVecs; ++k) {
      ODILAB_LOAD(wv[k], w + i + k * kWidth);
    }
    for (int c = 0; c < cols; ++c) {
      double* a = A + c * l + i;
      const double vc = v[c];
      for (int k = 0; k < kVecs; ++k) {
        Vec av;
        ODILAB_LOAD(av, a + k * kWidth);
        av -= wv[k] * vc;
        ODILAB_STORE(a + k * kWidth, av);
      }
    }
  }
  for (; i < rows; ++i) {
    for (int c = 0; c < cols; ++c) {
      A[c * l + i] -= w[i] * v[c];
    }
  }
}

ODILAB_KERNEL_TARGET void gemm_n4(const double* __restrict A, int ld, int rows, int cols,
                                  const double* __restrict V, int ldv, double* __restrict W,
                                  int ldw) {
  // W = A V: the 8 x 4 block of W stays in registers over the sweep of A's columns.
  const long l = ld;
  const long lv = ldv;
  const long lw = ldw;
  int i = 0;
  for (; i + kRows <= rows; i += kRows) {
    Vec acc[kBlockWidth][kVecs] = {};
    for (int c = 0; c < cols; ++c) {
      Vec av[kVecs];
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_LOAD(av[v], A + c * l + i + v * kWidth);
      }
      for (int k = 0; k < kBlockWidth; ++k) {
        const double vck = V[c + k * lv];
        for (int v = 0; v < kVecs; ++v) {
          acc[k][v] += av[v] * vck;
        }
      }
    }
    for (int k = 0; k < kBlockWidth; ++k) {
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_STORE(W + k * lw + i + v * kWidth, acc[k][v]);
      }
    }
  }
  for (; i < rows; ++i) {
    for (int k = 0; k < kBlockWidth; ++k) {
      double sum = 0.0;
      for (int c = 0; c < cols; ++c) {
        sum += A[c * l + i] * V[c + k * lv];
      }
      W[k * lw + i] = sum;
    }
  }
}

ODILAB_KERNEL_TARGET void gemm_t4_sub(double* __restrict A, int ld, int rows, int cols,
                                      const double* __restrict W, int ldw,
                                      const double* __restrict V, int ldv) {
  // A -= W V': the 8 x 4 block of W stays in registers while each column of A is read and
  // written once.
  const long l = ld;
  const long lv = ldv;
  const long lw = ldw;
  int i = 0;
  for (; i + kRows <= rows; i += kRows) {
    Vec wv[kBlockWidth][kVecs];
    for (int k = 0; k < kBlockWidth; ++k) {
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_LOAD(wv[k][v], W + k * lw + i + v * kWidth);
      }
    }
    for (int c = 0; c < cols; ++c) {
      double* a = A + c * l + i;
      Vec av[kVecs];
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_LOAD(av[v], a + v * kWidth);
      }
      for (int k = 0; k < kBlockWidth; ++k) {
        const double vck = V[c + k * lv];
        for (int v = 0; v < kVecs; ++v) {
          av[v] -= wv[k][v] * vck;
        }
      }
      for (int v = 0; v < kVecs; ++v) {
        ODILAB_STORE(a + v * kWidth, av[v]);
      }
    }
  }
  for (; i < rows; ++i) {
    for (int c = 0; c < cols; ++c) {
      double sum = 0.0;
      for (int k = 0; k < kBlockWidth; ++k) {
        sum += W[k * lw + i] * V[c + k * lv];
      }
      A[c * l + i] -= sum;
    }
  }
}

#undef ODILAB_LOAD
#undef ODILAB_STORE

}  // namespace odilab::controller::qp::kernels::ODILAB_KERNEL_NAMESPACE
