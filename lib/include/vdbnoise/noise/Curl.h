#pragma once

/// @file Curl.h
/// @brief Curl noise (Bridson, Hourihan, Nordenstam, "Curl-Noise for Procedural Fluid Flow",
///        SIGGRAPH 2007, section 2): a divergence-free velocity field v = ∇×ψ built from a
///        vector potential ψ of three FBm fields, with the curl taken from analytic gradients.
///
/// The paper takes the three components of ψ from uncorrelated noise fields, or from one noise
/// sampled at large offsets; here they are the same FBm (same parameters and seed) sampled at
/// p + kCurlPotentialOffsets[k]. The offsets are tens to hundreds of cells
/// apart and not whole numbers, so the components' lattices never line up (Perlin noise is
/// uncorrelated beyond one cell) and, for each of the 64 octaves and both lacunarities (1.99 and
/// 1.99f), 1.99ⁱ times any two offsets' difference is at least 22 cells from the nearest multiple
/// of the period 256 on some axis. Since ψ is C² (Perlin's quintic fade), ∇·v = 0 exactly in
/// exact arithmetic.

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Gradient.h"

#include <glm/vec3.hpp>

namespace vdbnoise {

/// Default ω of the potential's FBm for curl-noise grids (`vdbnoise field --noise curl`, scenes):
/// Kolmogorov's spectrum E(k) ∝ k^(−5/3) gives each octave of velocity 2^(−1/3) of the previous
/// one, and v = ∇×ψ adds a factor 2 per octave, so ψ's octaves fall by 2^(−4/3) ≈ 0.397. With
/// FBm's usual 0.5 every octave adds equally to |v| and the flow looks like white noise.
inline constexpr double kCurlPotentialOmega = 0.4;

/// Offsets in noise space at which the three components ψ1, ψ2, ψ3 of the potential sample FBm.
inline constexpr double kCurlPotentialOffsets[3][3] = {
    {0.0, 0.0, 0.0},
    {101.37, 53.91, 167.29},
    {-73.63, 139.17, -41.83},
};

namespace detail {

/// The point at which component k of the curl potential samples FBm.
inline glm::dvec3 curlPotentialPoint(const glm::dvec3& p, int k)
{
    return p + glm::dvec3(kCurlPotentialOffsets[k][0], kCurlPotentialOffsets[k][1],
                          kCurlPotentialOffsets[k][2]);
}

}  // namespace detail

/// The vector potential ψ(p) = (ψ1, ψ2, ψ3) whose curl is curlNoise: component k is
/// fbmOctaves<Real>(p + kCurlPotentialOffsets[k], octaves, params).
template <typename Real = double>
glm::vec<3, Real> curlPotential(const glm::dvec3& p, double octaves, const FractalParams& params)
{
    glm::vec<3, Real> psi;
    for (int k = 0; k < 3; ++k) {
        psi[k] = fbmOctaves<Real>(detail::curlPotentialPoint(p, k), octaves, params);
    }
    return psi;
}

/// Curl noise at p: v = ∇×ψ = (∂ψ3/∂y − ∂ψ2/∂z, ∂ψ1/∂z − ∂ψ3/∂x, ∂ψ2/∂x − ∂ψ1/∂y) from the
/// analytic FBm gradients of curlPotential; finite for every input (0 for non-finite p).
template <typename Real = double>
glm::vec<3, Real> curlNoise(const glm::dvec3& p, double octaves, const FractalParams& params)
{
    const auto g1 = fbmWithGradient<Real>(detail::curlPotentialPoint(p, 0), octaves, params);
    const auto g2 = fbmWithGradient<Real>(detail::curlPotentialPoint(p, 1), octaves, params);
    const auto g3 = fbmWithGradient<Real>(detail::curlPotentialPoint(p, 2), octaves, params);
    return glm::vec<3, Real>(g3.gradient.y - g2.gradient.z, g1.gradient.z - g3.gradient.x,
                             g2.gradient.x - g1.gradient.y);
}

}  // namespace vdbnoise
