#pragma once

/// @file Fractal.h
/// @brief Fractional Brownian motion and turbulence over Perlin noise with pbrt's
///        footprint-driven octave count (pbrt-v4 book, section 10.6.2–10.6.3).
///
/// Octave i has frequency 1.99ⁱ and weight ωⁱ. The continuous octave count
/// n = clamp(−1 − log2(len) + bias, 0, maxOctaves) for a footprint of length len in noise space
/// (the bias fades in over the first octave, see octaveCount);
/// floor(n) octaves are summed in full and one more is faded in by smoothstep(0.3, 0.7, frac(n)).

#include "vdbnoise/noise/Animation.h"
#include "vdbnoise/noise/Perlin.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vdbnoise {

/// Which definitions a fractal follows.
enum class Compat {
    /// The library's: std::log2, double constants, continuous turbulence whose unused octaves
    /// contribute the measured mean of |N|.
    Default,
    /// pbrt-v3 to the bit: its Log2 (ln·1.4426950408889634), float literals 1.99f, 0.3f, 0.7f,
    /// 0.2f, and its turbulence that counts the partial octave's weight twice.
    Pbrt,
};

/// Mean of |N| over space for Perlin noise N: 0.217921 from 2·10⁸ uniform samples of one period
/// (standard error ~2e-5); TestFractal measures it again.
inline constexpr double kPerlinMeanAbs = 0.21792;

/// Largest octave count a fractal accepts; larger requests are clamped to it. Past ~40 octaves the
/// frequency 1.99ⁱ exceeds 2⁴⁰ and the octaves are far below any double's resolution.
inline constexpr int kMaxOctaveLimit = 64;

/// Octave bias the grid commands use by default: pbrt's count is 1–1.5 octaves too
/// conservative for point-sampled voxels (DESIGN §3; bench/ measures the alias error per bias).
inline constexpr double kGridOctaveBias = 1.5;

/// Octave bias for turbulence in grids: |N| folds each octave to about twice its frequency, and
/// the bias search (bench/, alias error for ω 0.5–0.85) finds +0.5 best, one octave below FBm's.
inline constexpr double kGridTurbulenceOctaveBias = 0.5;

/// Parameters shared by FBm and turbulence.
struct FractalParams {
    /// Weight ratio between successive octaves (pbrt's "roughness"), in [0, 1].
    double omega = 0.5;
    /// Most octaves summed; the footprint may allow fewer.
    int maxOctaves = 8;
    /// Octaves added to pbrt's count −1 − log2(len); 0 is pbrt's rule.
    double octaveBias = 0.0;
    /// Seed: 0 is pbrt's noise; others shift each octave's lattice by its own offset.
    uint32_t seed = 0;
    /// Definitions to follow (Compat::Pbrt for bit-exact comparison with pbrt).
    Compat compat = Compat::Default;
    /// Time (Animation.h): octave i is offset by octaveTimeOffset(seed, i, time); 0 is still.
    double time = 0.0;
};

/// Continuous octave count for a footprint of length footprintLength in noise space:
/// n0 = −1 − log2(footprintLength) (pbrt's rule), n = clamp(n0 + bias·clamp(n0, 0, 1), 0,
/// maxOctaves): the bias applies in full once one octave is resolvable and fades in below, so a
/// footprint of half a lattice cell or more always gives 0. A zero footprint gives maxOctaves;
/// a NaN footprint gives 0 (nothing can be resolved). maxOctaves is clamped to [0, 64].
double octaveCount(double footprintLength, int maxOctaves, double bias = 0.0);

/// pbrt-v3's octave count from two footprint differentials, with its own Log2 and float literal:
/// clamp(−1 − 0.5f·Log2(max(|dpdx|², |dpdy|²)), 0, maxOctaves).
double octaveCountPbrt(const glm::dvec3& dpdx, const glm::dvec3& dpdy, int maxOctaves);

/// Octave count for footprint differentials under the given parameters (pbrt's rule for
/// Compat::Pbrt, otherwise octaveCount of the longer differential with the parameters' bias).
double octaveCount(const glm::dvec3& dpdx, const glm::dvec3& dpdy, const FractalParams& params);

namespace detail {

/// pbrt's SmoothStep: 0 below a, 1 above b, Hermite in between.
inline double smoothStep(double a, double b, double x)
{
    if (a == b) return x < a ? 0.0 : 1.0;
    const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

/// Lacunarity and partial-octave blend edges for a compatibility mode.
struct FractalConstants {
    double lacunarity, blendLow, blendHigh, clampedMean;
};

inline FractalConstants fractalConstants(Compat compat)
{
    if (compat == Compat::Pbrt) return {double(1.99f), double(.3f), double(.7f), double(.2f)};
    return {1.99, 0.3, 0.7, kPerlinMeanAbs};
}

/// Octave i of a fractal: noise at lambda·(p + octaveTimeOffset(seed, i, time)) on the lattice
/// of (seed, i); at time 0, lambda·p.
template <typename Real>
inline Real octaveNoise(const glm::dvec3& p, double lambda, uint32_t seed, int octave,
                        double time = 0.0)
{
    if (time != 0.0) {
        return perlin<Real>(lambda * (p + octaveTimeOffset(seed, octave, time)),
                            seedOffset(seed, octave));
    }
    return perlin<Real>(lambda * p, seedOffset(seed, octave));
}

}  // namespace detail

/// FBm with a given continuous octave count n (from octaveCount): Σ ωⁱ N(1.99ⁱ p) over floor(n)
/// octaves, plus the next one weighted by smoothstep(0.3, 0.7, n − floor(n)).
template <typename Real = double>
Real fbmOctaves(const glm::dvec3& p, double n, const FractalParams& params)
{
    const auto k = detail::fractalConstants(params.compat);
    if (!(n > 0)) return Real(0);
    n = std::min(n, double(std::clamp(params.maxOctaves, 0, kMaxOctaveLimit)));
    const int nInt = int(std::floor(n));
    Real sum = 0;
    double lambda = 1, o = 1;
    for (int i = 0; i < nInt; ++i) {
        sum += Real(o) * detail::octaveNoise<Real>(p, lambda, params.seed, i, params.time);
        lambda *= k.lacunarity;
        o *= params.omega;
    }
    const double partial = detail::smoothStep(k.blendLow, k.blendHigh, n - nInt);
    if (partial > 0) {
        sum += Real(o * partial) *
               detail::octaveNoise<Real>(p, lambda, params.seed, nInt, params.time);
    }
    return sum;
}

/// Turbulence with a given continuous octave count n: Σ ωⁱ |N(1.99ⁱ p)|. Default: octaves past n
/// contribute ωⁱ·E|N| and the partial octave blends from E|N| to |N|, so the sum is continuous
/// in n. Compat::Pbrt reproduces pbrt's sum, which counts octave floor(n) twice.
template <typename Real = double>
Real turbulenceOctaves(const glm::dvec3& p, double n, const FractalParams& params)
{
    const auto k = detail::fractalConstants(params.compat);
    const int maxOctaves = std::clamp(params.maxOctaves, 0, kMaxOctaveLimit);
    n = n > 0 ? std::min(n, double(maxOctaves)) : 0.0;
    const int nInt = int(std::floor(n));
    Real sum = 0;
    double lambda = 1, o = 1;
    for (int i = 0; i < nInt; ++i) {
        sum += Real(o) *
               std::abs(detail::octaveNoise<Real>(p, lambda, params.seed, i, params.time));
        lambda *= k.lacunarity;
        o *= params.omega;
    }
    const double partial = detail::smoothStep(k.blendLow, k.blendHigh, n - nInt);
    if (params.compat == Compat::Pbrt) {
        // pbrt-v3: Lerp(partial, 0.2, |N|) at weight o, then 0.2f for octaves nInt..max−1.
        const Real absN =
            std::abs(detail::octaveNoise<Real>(p, lambda, params.seed, nInt, params.time));
        sum += Real(o) * detail::lerp<Real>(Real(partial), Real(0.2), absN);
        for (int i = nInt; i < maxOctaves; ++i) {
            sum += Real(o * k.clampedMean);
            o *= params.omega;
        }
        return sum;
    }
    if (nInt < maxOctaves) {
        const Real absN = partial > 0
                              ? std::abs(detail::octaveNoise<Real>(p, lambda, params.seed, nInt,
                                                                   params.time))
                              : Real(0);
        sum += Real(o) * detail::lerp<Real>(Real(partial), Real(k.clampedMean), absN);
        o *= params.omega;
        for (int i = nInt + 1; i < maxOctaves; ++i) {
            sum += Real(o * k.clampedMean);
            o *= params.omega;
        }
    }
    return sum;
}

/// FBm at p for footprint differentials dpdx, dpdy (pbrt's FBm for Compat::Pbrt and seed 0).
template <typename Real = double>
Real fbm(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy,
         const FractalParams& params)
{
    return fbmOctaves<Real>(p, octaveCount(dpdx, dpdy, params), params);
}

/// Turbulence at p for footprint differentials dpdx, dpdy (pbrt's Turbulence for Compat::Pbrt).
template <typename Real = double>
Real turbulence(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy,
                const FractalParams& params)
{
    return turbulenceOctaves<Real>(p, octaveCount(dpdx, dpdy, params), params);
}

/// Sum of the octave weights Σ ωⁱ over the octaves n touches (a bound on |FBm| / 1.04).
double fractalWeightSum(double n, double omega);

}  // namespace vdbnoise
