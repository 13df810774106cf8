// The leaf kernels for one instruction set (flags in lib/CMakeLists.txt); see LeafKernels.inl.
#define VDBNOISE_KERNEL_NS scalar
#include "LeafKernels.inl"
