// The dense kernels compiled for AVX2 with FMA (x86-64 only; called only on CPUs that
// report both, see dense_kernels.cpp).
#if defined(__x86_64__)
#define ODILAB_KERNEL_NAMESPACE avx2_build
#define ODILAB_KERNEL_TARGET __attribute__((target("avx2,fma")))
#define ODILAB_KERNEL_WIDTH 4
#include "dense_kernels_impl.inc"
#endif
