// Leaf kernels, compiled once per instruction set: LeafKernels{Scalar,Sse2,Avx2,Avx512}.cc define
// VDBNOISE_KERNEL_NS and include this file with their own compiler flags.
//
// Rules (see detail/LeafKernels.h): IEEE +, −, ×, min, max, comparisons only, in the same order
// per voxel on every path; no reductions across voxels; nothing here is inline with external
// linkage (everything sits in an anonymous namespace inside the per-ISA namespace), so no
// AVX-512 code can leak into the baseline paths through the linker.
//
// By concern: LeafSimd.inl (the SIMD wrapper types, the only per-ISA #ifs), PerlinLeaf.inl (the
// float grid Perlin kernel and fractal sums), WorleyLeafKeys.inl (Worley keys),
// LeafArithmetic.inl (remap, clamp, packing); all are included here, inside the namespaces.

#include "vdbnoise/detail/KernelAbi.h"
#include "vdbnoise/detail/PerlinPerm.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

// GCC 12's AVX-512 intrinsics (_mm512_undefined_pd inside min/max/extract/convert) trip
// -Wuninitialized falsely (GCC bug 105593, fixed in GCC 13).
#if defined(__AVX512F__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#ifndef VDBNOISE_KERNEL_NS
#error "define VDBNOISE_KERNEL_NS before including LeafKernels.inl"
#endif

namespace vdbnoise::detail {
namespace VDBNOISE_KERNEL_NS {
namespace {

#include "LeafSimd16.inl"

#include "LeafSimd.inl"

#include "PerlinLeaf.inl"

#include "WorleyLeafKeys.inl"

#include "LeafArithmetic.inl"

}  // namespace

/// This instruction set's kernels.
extern const LeafKernelTable kTable;
const LeafKernelTable kTable = {
    octaveLeaf,  noiseLeaf,        noisePacked,   combineValues,   finishSum,  maxValue,
    worleyKeys,  worleyCubeHashes, worleyOffsets, worleyTables,    sqrtArray,  remapConstant,
    remapArrays, clampValues,      packLeaf,      worleyFbmOctave, worleyOpen, partialMask,
    bandOfSum,   bandOfProduct,    bandOfRemap,   bandSettle,      bandEnds};

}  // namespace VDBNOISE_KERNEL_NS
}  // namespace vdbnoise::detail
