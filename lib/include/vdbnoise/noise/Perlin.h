#pragma once

/// @file Perlin.h
/// @brief Perlin's improved gradient noise (Perlin 2002) exactly as pbrt-v3/v4 evaluate it
///        (pbrt-v4 book, section 10.6.1), with an exact coordinate split that keeps float
///        kernels accurate at any magnitude, and seeds that shift the lattice.
///
/// The math layer has no OpenVDB dependency: GLM vectors and plain functions. The definitions
/// (lattice, gradients, fade, seeds, the coordinate split) are in docs/NOISE.md, Perlin, and
/// docs/NOISE.md, Numerical stability.
///
/// @code
/// double n = vdbnoise::perlin(3.14, 42, 7);     // 0.13691995878400012, as pbrt and Perlin's Java
/// double s = vdbnoise::perlin(3.14, 42, 7, 5);  // seed 5: the lattice shifted by whole cells
/// // The float kernel on the exactly split coordinate: within 1e-5 of the double one, even at 1e9.
/// double f = vdbnoise::perlin(glm::dvec3(1e9 + 0.25, 42, 7), vdbnoise::Precision::Float);
/// @endcode

#include "vdbnoise/detail/PerlinPerm.h"

#include <glm/vec3.hpp>

#include <cmath>
#include <cstdint>

namespace vdbnoise {

/// Arithmetic of a kernel. Double reproduces pbrt's double build; Float runs the kernel in float
/// after the coordinate has been split exactly in double, so its error does not grow with |p|.
enum class Precision { Double, Float };

/// Period of the Perlin lattice on each axis, in noise-space units.
inline constexpr int kPerlinPeriod = 256;

/// Largest |value| Perlin noise can take (the true range is about ±1.036).
inline constexpr double kPerlinBound = 1.04;

/// A proven bound of |∂N/∂x_a| for Perlin noise N on every axis a, so |N(p) − N(c)| ≤
/// kPerlinAxisSlope·‖p − c‖₁ (the largest measured is 3.22, and gradients chosen corner by
/// corner reach 3.75 at a cell's centre; docs/NOISE.md, Clouds, "Bounds of Perlin"). In a cell,
/// N = Σ_c W_c·(g_c·d_c) over its 8 corners, W_c = w_x·w_y·w_z with w = 1 − fade(u) or fade(u),
/// d_c = p − c, and every gradient g_c has two components ±1 and one 0, so
///   ∂N/∂x = Σ_c T_c(g_c),  T_c(g) = ∂W_c/∂x·(g·d_c) + W_c·g_x,
/// each corner's term depending on its own gradient alone. The steepest slope over any hashing
/// is therefore at most max(Σ_c max_g T_c(g), −Σ_c min_g T_c(g)), which interval arithmetic
/// over sub-cubes of the cell, split where needed, keeps below 3.8 on every axis: the test
/// NoiseField.PerlinAxisSlopeBoundIsProvedByIntervalsOverTheCell is that proof. (A first,
/// hand-made bound, fade′ ≤ 15/8 times 3 plus 1, gave 6.625.)
inline constexpr double kPerlinAxisSlope = 3.8;

/// Proven bounds of Perlin's second derivatives, |∂²N/∂x_a²| and |∂²N/∂x_a∂x_b| (a ≠ b), by the
/// same argument and the same test as kPerlinAxisSlope: each derivative is a sum of one term
/// per corner, each depending on that corner's gradient alone. N is C² (the quintic fade), so
/// Taylor's remainder over a box is at most half their sum over the box's half extents.
inline constexpr double kPerlinAxisCurvature = 13.0;
inline constexpr double kPerlinCrossCurvature = 12.0;

namespace detail {

static_assert(kPerlinPermSize == 2 * kPerlinPeriod, "the permutation is the period, twice");

/// One coordinate split into a lattice cell residue in [0, 256) and a fraction in [0, 1).
struct LatticeSplit {
    int cell;     ///< floor(x) mod 256
    double frac;  ///< x − floor(x), exact in double
};

/// Splits x into lattice cell (mod 256) and fraction without converting anything beyond the
/// range of int64 to an integer. x must be finite.
inline LatticeSplit splitCoordinate(double x)
{
    const double fl = std::floor(x);
    LatticeSplit s;
    s.frac = x - fl;  // exact: fl and x share the binade or fl is 0/−1
    if (std::fabs(fl) < 9.0e18) {
        s.cell = static_cast<int>(static_cast<int64_t>(fl) & (kPerlinPeriod - 1));
    } else {
        // Beyond 2^63 every double is a multiple of 256, but stay general: fmod is exact.
        double r = std::fmod(fl, double(kPerlinPeriod));
        if (r < 0) r += kPerlinPeriod;
        s.cell = static_cast<int>(r);
    }
    return s;
}

/// pbrt's gradient rule: the dot product of the hashed gradient with (dx, dy, dz).
template <typename Real>
inline Real gradient(int x, int y, int z, Real dx, Real dy, Real dz)
{
    int h = kPerlinPerm[kPerlinPerm[kPerlinPerm[x] + y] + z];
    h &= 15;
    const Real u = h < 8 || h == 12 || h == 13 ? dx : dy;
    const Real v = h < 4 || h == 12 || h == 13 ? dy : dz;
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

/// Perlin's quintic fade 6t⁵ − 15t⁴ + 10t³, in pbrt's operation order.
template <typename Real>
inline Real fade(Real t)
{
    const Real t3 = t * t * t;
    const Real t4 = t3 * t;
    return 6 * t4 * t - 15 * t4 + 10 * t3;
}

/// pbrt's Lerp: (1 − t)·a + t·b.
template <typename Real>
inline Real lerp(Real t, Real a, Real b)
{
    return (1 - t) * a + t * b;
}

/// The noise kernel inside one lattice cell: cell residues in [0, 256), fractions in [0, 1].
template <typename Real>
inline Real perlinInCell(int ix, int iy, int iz, Real dx, Real dy, Real dz)
{
    // Gradient weights at the eight cell corners.
    const Real w000 = gradient<Real>(ix, iy, iz, dx, dy, dz);
    const Real w100 = gradient<Real>(ix + 1, iy, iz, dx - 1, dy, dz);
    const Real w010 = gradient<Real>(ix, iy + 1, iz, dx, dy - 1, dz);
    const Real w110 = gradient<Real>(ix + 1, iy + 1, iz, dx - 1, dy - 1, dz);
    const Real w001 = gradient<Real>(ix, iy, iz + 1, dx, dy, dz - 1);
    const Real w101 = gradient<Real>(ix + 1, iy, iz + 1, dx - 1, dy, dz - 1);
    const Real w011 = gradient<Real>(ix, iy + 1, iz + 1, dx, dy - 1, dz - 1);
    const Real w111 = gradient<Real>(ix + 1, iy + 1, iz + 1, dx - 1, dy - 1, dz - 1);

    // Trilinear interpolation with faded weights: x, then y, then z.
    const Real wx = fade(dx), wy = fade(dy), wz = fade(dz);
    const Real x00 = lerp(wx, w000, w100);
    const Real x10 = lerp(wx, w010, w110);
    const Real x01 = lerp(wx, w001, w101);
    const Real x11 = lerp(wx, w011, w111);
    const Real y0 = lerp(wy, x00, x10);
    const Real y1 = lerp(wy, x01, x11);
    return lerp(wz, y0, y1);
}

/// Lattice offset in [0, 256)³ for (seed, octave); seed 0 gives (0, 0, 0) for every octave so
/// that seed 0 is pbrt's noise exactly.
glm::ivec3 seedOffset(uint32_t seed, int octave);

}  // namespace detail

/// Perlin noise at p in noise space. Seed 0 is pbrt's Noise(x, y, z); other seeds shift the
/// lattice by a whole number of cells (exact, period preserved). Returns 0 for non-finite input.
template <typename Real = double>
inline Real perlin(const glm::dvec3& p, const glm::ivec3& latticeOffset = glm::ivec3(0))
{
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) return Real(0);
    const detail::LatticeSplit sx = detail::splitCoordinate(p.x);
    const detail::LatticeSplit sy = detail::splitCoordinate(p.y);
    const detail::LatticeSplit sz = detail::splitCoordinate(p.z);
    constexpr int kMask = kPerlinPeriod - 1;
    return detail::perlinInCell<Real>(
        (sx.cell + latticeOffset.x) & kMask, (sy.cell + latticeOffset.y) & kMask,
        (sz.cell + latticeOffset.z) & kMask, Real(sx.frac), Real(sy.frac), Real(sz.frac));
}

/// Perlin noise in double precision for a seed (seed 0: pbrt's noise).
inline double perlin(double x, double y, double z, uint32_t seed = 0)
{
    return perlin<double>(glm::dvec3(x, y, z), detail::seedOffset(seed, 0));
}

/// Perlin noise with the kernel precision chosen at run time.
inline double perlin(const glm::dvec3& p, Precision precision, uint32_t seed = 0)
{
    const glm::ivec3 off = detail::seedOffset(seed, 0);
    return precision == Precision::Double ? perlin<double>(p, off) : perlin<float>(p, off);
}

}  // namespace vdbnoise
