#pragma once

// The kernels' instruction sets in tests: those this machine runs, and a guard that restores the
// active one.

#include "vdbnoise/detail/LeafKernels.h"

#include <vector>

namespace vdbnoise::test {

/// The instruction sets this machine supports, narrowest first.
inline std::vector<detail::KernelIsa> supportedIsas()
{
    using detail::KernelIsa;
    std::vector<KernelIsa> isas;
    for (KernelIsa isa : {KernelIsa::Scalar, KernelIsa::Sse2, KernelIsa::Avx2, KernelIsa::Avx512}) {
        if (detail::kernelIsaSupported(isa)) isas.push_back(isa);
    }
    return isas;
}

/// Restores the active instruction set at the end of a test.
struct IsaGuard {
    detail::KernelIsa saved = detail::activeKernelIsa();
    ~IsaGuard() { detail::setKernelIsa(saved); }
};

}  // namespace vdbnoise::test
