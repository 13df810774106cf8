#pragma once

/// @file detail/LeafKernels.h
/// @brief Grid-coherent kernels over one 8×8×8 leaf (not API): the float grid Perlin kernel and
///        its fractal sums, the leaf-coherent exact Worley search, and packing values into leaf
///        buffers. Compiled once per instruction set (lib/src/kernels/LeafKernels.inl) and chosen
///        at run time; every path gives the same bits.
///
/// **The float grid kernel.** Along each axis the voxel centres of a leaf are an arithmetic
/// sequence, so lattice cells, fractions and fade weights are per-axis tables of 8 values. Inside
/// a lattice cell Perlin noise is a sum of separable terms (Perlin 2002 with pbrt's gradients):
/// with W₀ = 1 − fade(f), W₁ = fade(f), A₀ = W₀·f, A₁ = W₁·(f − 1) per axis and g the corner
/// gradients (components in {−1, 0, 1}),
///
///     Qx_ab = Wz0·gx_ab0 + Wz1·gx_ab1,  Qy_ab = Wz0·gy_ab0 + Wz1·gy_ab1,  Qz_ab = Az0·gz_ab0 +
///     Az1·gz_ab1 Rx_a  = Wy0·Qx_a0 + Wy1·Qx_a1,    S_a   = (Ay0·Qy_a0 + Ay1·Qy_a1) + (Wy0·Qz_a0 +
///     Wy1·Qz_a1) N     = (Ax0·Rx_0 + Wx0·S_0) + (Ax1·Rx_1 + Wx1·S_1)
///
/// (a contraction over z, then y, then x). Mathematically this is pbrt's trilinear lerp of the
/// eight gradient dot products; in float it differs from perlin<float> by a few ulps (≤ 2e-7),
/// and it *is* the definition of Precision::Float in grids: NoiseField evaluates single points
/// with gridPerlin(), which runs the same expression for one voxel. A leaf shares Q between the
/// voxels of a z row and R between the voxels of a yz plane, which is where the speed comes from.
///
/// **Bit-identity rule.** Kernels use only IEEE +, −, ×, √, min, max and comparisons, in a fixed
/// order per voxel, never a reduction across voxels; -ffp-contract=off is set project-wide (no
/// FMA contraction) and -ffast-math is never used. Vectorising such code changes nothing but the
/// number of voxels per instruction, so the scalar, SSE2, AVX2 and AVX-512 builds of a kernel and
/// the single-point functions return identical bits (TestLeafKernels checks every path).

#include "vdbnoise/detail/KernelAbi.h"
#include "vdbnoise/detail/PerlinPerm.h"
#include "vdbnoise/noise/Worley.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>

namespace vdbnoise {

enum class NoiseType;
struct FractalParams;

namespace detail {

// ---------------------------------------------------------------------------------------------
// Instruction sets

/// The compiled variants of the leaf kernels, from plainest to widest.
enum class KernelIsa {
    Scalar,  ///< x86-64 baseline, compiler vectorisation off: the reference path
    Sse2,    ///< x86-64 baseline, vectorised (SSE2)
    Avx2,    ///< AVX2 (x86-64-v3 without FMA)
    Avx512,  ///< AVX-512 F/VL/BW/DQ, 512-bit vectors
};

/// Name of an instruction set ("scalar", "sse2", "avx2", "avx512").
const char* kernelIsaName(KernelIsa isa);

/// Whether this CPU (and OS) can run the variant.
bool kernelIsaSupported(KernelIsa isa);

/// The variant in use: the widest supported one, or VDBNOISE_SIMD=scalar|sse2|avx2|avx512 from
/// the environment at first use (clamped to what the CPU supports).
KernelIsa activeKernelIsa();

/// Selects a variant (benchmarks and tests); an unsupported one selects the widest supported.
/// Not thread-safe with concurrent kernel calls.
void setKernelIsa(KernelIsa isa);

// ---------------------------------------------------------------------------------------------
// Float grid Perlin kernel

/// The per-axis values of the grid kernel at one coordinate.
struct GridAxisValue {
    int cell;      ///< lattice cell, (floor(q) + lattice offset) mod 256
    float w0, w1;  ///< 1 − fade(f), fade(f)
    float a0, a1;  ///< w0·f, w1·(f − 1)
};

/// Splits q exactly (docs/NOISE.md §"Numerical stability": cell residue via int64, fraction in
/// double, then float) and
/// computes the fade tables. q must be finite.
GridAxisValue gridAxisValue(double q, int latticeOffset);

/// The plan of a noise type (Perlin, FBm, Turbulence, Wrinkled) for a continuous octave count n.
FractalPlan makeFractalPlan(NoiseType type, double n, const FractalParams& params);

/// The float grid Perlin kernel at one point q (noise space) on a lattice offset; returns 0 for
/// non-finite q. Identical bits to the leaf kernel at a voxel with the same coordinates.
float gridPerlin(const glm::dvec3& q, const glm::ivec3& lattice);

/// A plan at one point q.
float evaluateFractalPlan(const FractalPlan& plan, const glm::dvec3& q);

/// The least and the most a plan's term adds to its sum whatever its noise (|N| ≤ 1.04,
/// kPerlinBound): ±1.04·|w| for Store and Add (a Store's weight is 1), the range of w·|N| and of
/// w·(c + t·|N|) for AddAbs and AddLerpAbs.
void termRange(const OctaveTerm& term, double& least, double& most);

/// How much a plan's term moves its sum per unit its noise moves: |w|, and |w·t| for AddLerpAbs.
double termScale(const OctaveTerm& term);

/// A plan over a leaf whose voxels have noise-space coordinates (qx[i], qy[j], qz[k]), writing
/// out[64i + 8j + k]; equal, bit for bit, to evaluateFractalPlan at each voxel. With a finite
/// threshold the octaves stop once the partial sums plus a bound of everything still to come
/// (1.04 per unit of octave weight, the constants, a rounding margin) are at most threshold over
/// the whole leaf, and out holds the partial sums, all at most threshold
/// (Field::evaluateLeafAbove).
void evaluateFractalPlanLeaf(const FractalPlan& plan, const double qx[kLeafDim],
                             const double qy[kLeafDim], const double qz[kLeafDim], double* out,
                             double threshold = -std::numeric_limits<double>::infinity());

/// A plan of one noise alone (no octaves, no constants) straight into a leaf's buffer and value
/// mask (Field::evaluateLeafPacked): evaluateFractalPlanLeaf's values, kept where cutoff <
/// float(value) < +inf; returns the count kept, or −1 (nothing written) for any other plan or a
/// leaf the kernel declines (then evaluateFractalPlanLeaf gives the values).
int evaluateFractalPlanLeafPacked(const FractalPlan& plan, const double qx[kLeafDim],
                                  const double qy[kLeafDim], const double qz[kLeafDim],
                                  float cutoff, float* buffer, uint64_t* mask);

// ---------------------------------------------------------------------------------------------
// Leaf-coherent exact Worley search

/// The k nearest feature-point distances (k ≤ 4) of a leaf's voxels (qx[i], qy[j], qz[k]) in
/// noise space: dist[m·512 + n] is the (m+1)-th distance of voxel n = 64i + 8j + k, exactly as
/// worleyNearest returns it. Gathers the feature points of the cubes around the leaf once, tests
/// every voxel against that list, then extends ring by ring only for the voxels whose k-th
/// distance the gathered cubes cannot yet prove (the exactness argument is in WorleyLeaf.cc).
/// With a mask (8 words, bit n % 64 of word n / 64 for voxel n), only its voxels are searched and
/// the others are left infinite (their rows of 8 skipped when none of it is wanted).
void worleyLeafNearest(const double qx[kLeafDim], const double qy[kLeafDim],
                       const double qz[kLeafDim], int k, WorleyMetric metric,
                       const WorleyPointProcess& process, double* dist,
                       const uint64_t* mask = nullptr);

// ---------------------------------------------------------------------------------------------
// Per-ISA entry points (lib/src/kernels/LeafKernels.inl)

/// The table of the active instruction set.
const LeafKernelTable& leafKernels();

/// The table of a given instruction set (must be supported).
const LeafKernelTable& leafKernels(KernelIsa isa);

}  // namespace detail
}  // namespace vdbnoise
