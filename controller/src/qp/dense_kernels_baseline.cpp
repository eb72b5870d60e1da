// The dense kernels for every x86-64 CPU (and any other architecture).
#define ODILAB_KERNEL_NAMESPACE baseline_build
#define ODILAB_KERNEL_TARGET
#define ODILAB_KERNEL_WIDTH 2
#include "dense_kernels_impl.inc"
