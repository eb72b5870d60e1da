// Body of the dense kernels, included by dense_kernels_baseline.cpp and
// dense_kernels_avx2.cpp with ODILAB_KERNEL_NAMESPACE and ODILAB_KERNEL_TARGET defined.
// Plain loops only, so that each build's instruction set comes from the target attribute
// and no inline function of a shared header is emitted with AVX2 instructions. Sums run over
// kLanes partial accumulators (independent lanes the compiler vectorises), then in order.

#include "dense_kernels.hpp"

namespace odilab::controller::qp::kernels::ODILAB_KERNEL_NAMESPACE {
namespace {

constexpr int kLanes = 8;

// Four doubles (one AVX2 register, two SSE2 ones in the baseline build).
using Vec4 = double __attribute__((vector_size(32)));

#define ODILAB_LOAD4(v, p) __builtin_memcpy(&(v), (p), sizeof(Vec4))
#define ODILAB_STORE4(p, v) __builtin_memcpy((p), &(v), sizeof(Vec4))

#if defined(__clang__)
#define ODILAB_SHUFFLE4(a, b, i, j, k, l) __builtin_shufflevector((a), (b), i, j, k, l)
#else
using Mask4 = long long __attribute__((vector_size(32)));
#define ODILAB_SHUFFLE4(a, b, i, j, k, l) __builtin_shuffle((a), (b), Mask4{i, j, k, l})
#endif

ODILAB_KERNEL_TARGET double dot(const double* __restrict a, const double* __restrict b, int n) {
  double acc[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (int k = 0; k < kLanes; ++k) {
      acc[k] += a[i + k] * b[i + k];
    }
  }
  double sum = 0.0;
  for (; i < n; ++i) {
    sum += a[i] * b[i];
  }
  for (int k = 0; k < kLanes; ++k) {
    sum += acc[k];
  }
  return sum;
}

}  // namespace

ODILAB_KERNEL_TARGET void gemv_t(const double* __restrict A, int ld, int rows, int cols,
                                 const double* __restrict x, double* __restrict y) {
  // Four columns at a time, eight rows per step: each chunk of x is loaded once for the
  // four columns, and the four sums are reduced together at the end (one shuffle tree).
  int c = 0;
  for (; c + 4 <= cols; c += 4) {
    const double* a = A + static_cast<long>(c) * ld;
    const long l = ld;
    Vec4 acc[4][2] = {};
    int i = 0;
    for (; i + 8 <= rows; i += 8) {
      Vec4 x0;
      Vec4 x1;
      ODILAB_LOAD4(x0, x + i);
      ODILAB_LOAD4(x1, x + i + 4);
      for (int j = 0; j < 4; ++j) {
        Vec4 a0;
        Vec4 a1;
        ODILAB_LOAD4(a0, a + j * l + i);
        ODILAB_LOAD4(a1, a + j * l + i + 4);
        acc[j][0] += a0 * x0;
        acc[j][1] += a1 * x1;
      }
    }
    const Vec4 s0 = acc[0][0] + acc[0][1];
    const Vec4 s1 = acc[1][0] + acc[1][1];
    const Vec4 s2 = acc[2][0] + acc[2][1];
    const Vec4 s3 = acc[3][0] + acc[3][1];
    const Vec4 h01 = ODILAB_SHUFFLE4(s0, s1, 0, 4, 2, 6) + ODILAB_SHUFFLE4(s0, s1, 1, 5, 3, 7);
    const Vec4 h23 = ODILAB_SHUFFLE4(s2, s3, 0, 4, 2, 6) + ODILAB_SHUFFLE4(s2, s3, 1, 5, 3, 7);
    Vec4 sums = ODILAB_SHUFFLE4(h01, h23, 0, 1, 4, 5) + ODILAB_SHUFFLE4(h01, h23, 2, 3, 6, 7);
    for (; i < rows; ++i) {
      for (int j = 0; j < 4; ++j) {
        sums[j] += a[j * l + i] * x[i];
      }
    }
    ODILAB_STORE4(y + c, sums);
  }
  for (; c < cols; ++c) {
    y[c] = dot(A + static_cast<long>(c) * ld, x, rows);
  }
}

ODILAB_KERNEL_TARGET void gemv_add(const double* __restrict A, int ld, int rows, int cols,
                                   const double* __restrict x, double* __restrict y) {
  int c = 0;
  for (; c + 4 <= cols; c += 4) {
    const double* a0 = A + static_cast<long>(c) * ld;
    const double* a1 = a0 + ld;
    const double* a2 = a1 + ld;
    const double* a3 = a2 + ld;
    const double x0 = x[c];
    const double x1 = x[c + 1];
    const double x2 = x[c + 2];
    const double x3 = x[c + 3];
    for (int i = 0; i < rows; ++i) {
      y[i] += a0[i] * x0 + a1[i] * x1 + a2[i] * x2 + a3[i] * x3;
    }
  }
  for (; c < cols; ++c) {
    const double* a = A + static_cast<long>(c) * ld;
    const double xc = x[c];
    for (int i = 0; i < rows; ++i) {
      y[i] += a[i] * xc;
    }
  }
}

ODILAB_KERNEL_TARGET void rank1_sub(double* __restrict A, int ld, int rows, int cols,
                                    const double* __restrict w, const double* __restrict v) {
  for (int c = 0; c < cols; ++c) {
    double* a = A + static_cast<long>(c) * ld;
    const double vc = v[c];
    for (int i = 0; i < rows; ++i) {
      a[i] -= w[i] * vc;
    }
  }
}

ODILAB_KERNEL_TARGET void gemm_n4(const double* __restrict A, int ld, int rows, int cols,
                                  const double* __restrict V, int ldv, double* __restrict W,
                                  int ldw) {
  // W = A V, eight rows at a time: the 8 x 4 block of W stays in registers over the sweep of
  // A's columns (each column of A read once per block of rows).
  const long lv = ldv;
  const long lw = ldw;
  int i0 = 0;
  for (; i0 + 8 <= rows; i0 += 8) {
    Vec4 acc[kBlockWidth][2] = {};
    for (int c = 0; c < cols; ++c) {
      const double* a = A + static_cast<long>(c) * ld + i0;
      Vec4 a0;
      Vec4 a1;
      ODILAB_LOAD4(a0, a);
      ODILAB_LOAD4(a1, a + 4);
      for (int k = 0; k < kBlockWidth; ++k) {
        const double vck = V[c + k * lv];
        acc[k][0] += a0 * vck;
        acc[k][1] += a1 * vck;
      }
    }
    for (int k = 0; k < kBlockWidth; ++k) {
      ODILAB_STORE4(W + k * lw + i0, acc[k][0]);
      ODILAB_STORE4(W + k * lw + i0 + 4, acc[k][1]);
    }
  }
  for (; i0 < rows; ++i0) {
    for (int k = 0; k < kBlockWidth; ++k) {
      double sum = 0.0;
      for (int c = 0; c < cols; ++c) {
        sum += A[static_cast<long>(c) * ld + i0] * V[c + k * lv];
      }
      W[k * lw + i0] = sum;
    }
  }
}

ODILAB_KERNEL_TARGET void gemm_t4_sub(double* __restrict A, int ld, int rows, int cols,
                                      const double* __restrict W, int ldw,
                                      const double* __restrict V, int ldv) {
  // A -= W V', eight rows at a time: the 8 x 4 block of W stays in registers while each
  // column of A is read and written once.
  const long lv = ldv;
  const long lw = ldw;
  int i0 = 0;
  for (; i0 + 8 <= rows; i0 += 8) {
    Vec4 w[kBlockWidth][2];
    for (int k = 0; k < kBlockWidth; ++k) {
      ODILAB_LOAD4(w[k][0], W + k * lw + i0);
      ODILAB_LOAD4(w[k][1], W + k * lw + i0 + 4);
    }
    for (int c = 0; c < cols; ++c) {
      double* a = A + static_cast<long>(c) * ld + i0;
      Vec4 a0;
      Vec4 a1;
      ODILAB_LOAD4(a0, a);
      ODILAB_LOAD4(a1, a + 4);
      for (int k = 0; k < kBlockWidth; ++k) {
        const double vck = V[c + k * lv];
        a0 -= w[k][0] * vck;
        a1 -= w[k][1] * vck;
      }
      ODILAB_STORE4(a, a0);
      ODILAB_STORE4(a + 4, a1);
    }
  }
  for (; i0 < rows; ++i0) {
    for (int c = 0; c < cols; ++c) {
      double sum = 0.0;
      for (int k = 0; k < kBlockWidth; ++k) {
        sum += W[k * lw + i0] * V[c + k * lv];
      }
      A[static_cast<long>(c) * ld + i0] -= sum;
    }
  }
}

#undef ODILAB_LOAD4
#undef ODILAB_STORE4
#undef ODILAB_SHUFFLE4

}  // namespace odilab::controller::qp::kernels::ODILAB_KERNEL_NAMESPACE
