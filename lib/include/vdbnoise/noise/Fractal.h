#pragma once

/// @file Fractal.h
/// @brief Fractional Brownian motion and turbulence over Perlin noise with pbrt's
///        footprint-driven octave count (pbrt-v4 book, section 10.6.2–10.6.3).
///
/// The continuous octave count n = clamp(−1 − log2(len) + bias, 0, maxOctaves) for a footprint of
/// length len in noise space (the bias fades in over the first octave, see octaveCount); the
/// octaves themselves (frequency 1.99ⁱ, weight ωⁱ, floor(n) in full and one more faded in by
/// smoothstep(0.3, 0.7, frac(n))) come from OctaveSchedule.
/// See docs/NOISE.md, FBm and turbulence, and docs/NOISE.md, Octave clamping in grids.
///
/// @code
/// vdbnoise::FractalParams params;                   // ω 0.5, at most 8 octaves, bias 0 (pbrt)
/// const glm::dvec3 p(0.5, 1.25, 2.0);
/// const glm::dvec3 dpdx(1.0 / 64, 0, 0), dpdy(0, 1.0 / 64, 0);  // a footprint of 1/64
/// double n = vdbnoise::octaveCount(dpdx, dpdy, params);  // −1 − log2(1/64) = 5 octaves
/// double v = vdbnoise::fbm(p, dpdx, dpdy, params);       // == fbmOctaves(p, n, params)
/// double t = vdbnoise::turbulence(p, dpdx, dpdy, params);
/// @endcode

#include "vdbnoise/noise/Animation.h"
#include "vdbnoise/noise/OctaveSchedule.h"
#include "vdbnoise/noise/Perlin.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vdbnoise {

/// Octave bias the grid commands use by default: pbrt's count is 1–1.5 octaves too
/// conservative for point-sampled voxels (docs/NOISE.md §"Octave clamping in grids"; bench/
/// measures the alias error per bias).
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
    /// How the octaves are weighted: Blend (pbrt's smoothstep; the default) or Nyquist (each
    /// octave by the fraction of its power below the grid's Nyquist limit; the count n is then
    /// nyquistOctaveCount's and the bias shifts the limit by that many octaves). Compat::Pbrt
    /// always blends as pbrt.
    OctaveWeighting weighting = OctaveWeighting::Blend;
    /// Time (Animation.h): octave i is offset by octaveTimeOffset(seed, i, time); 0 is still.
    double time = 0.0;
};

/// Continuous octave count for a footprint of length footprintLength in noise space:
/// n0 = −1 − log2(footprintLength) (pbrt's rule), n = clamp(n0 + bias·clamp(n0, 0, 1), 0,
/// maxOctaves): the bias applies in full once one octave is resolvable and fades in below, so a
/// footprint of half a lattice cell or more always gives 0. A zero footprint gives maxOctaves;
/// a NaN footprint gives 0 (nothing can be resolved); a NaN bias is kAutoOctaveBias, which at a
/// point means pbrt's rule (bias 0). maxOctaves is clamped to [0, 64].
double octaveCount(double footprintLength, int maxOctaves, double bias = 0.0);

/// pbrt-v3's octave count from two footprint differentials, with its own Log2 and float literal:
/// clamp(−1 − 0.5f·Log2(max(|dpdx|², |dpdy|²)), 0, maxOctaves).
double octaveCountPbrt(const glm::dvec3& dpdx, const glm::dvec3& dpdy, int maxOctaves);

/// Largest count nyquistOctaveCount returns (a point sample): every octave up to kMaxOctaveLimit
/// then has blend 1.
inline constexpr double kNyquistCountLimit = 2.0 * kMaxOctaveLimit;

/// The count n of the Nyquist weighting for a footprint of length footprintLength (noise units
/// per voxel): the grid's Nyquist wavenumber c0 = 2^bias / (2·len) in octave 0's units, encoded
/// as n = (log2 c0 − kNyquistLog2Low) / log2(1.99), so octave i has a positive weight exactly for
/// i < n. Clamped to [0, kNyquistCountLimit], not to maxOctaves (the schedule needs the cutoff;
/// it stops at maxOctaves itself). Zero length gives kNyquistCountLimit, NaN gives 0.
double nyquistOctaveCount(double footprintLength, double bias = 0.0);

/// Octave count for footprint differentials under the given parameters (pbrt's rule for
/// Compat::Pbrt, nyquistOctaveCount of the longer differential for the Nyquist weighting,
/// otherwise octaveCount of the longer differential with the parameters' bias).
double octaveCount(const glm::dvec3& dpdx, const glm::dvec3& dpdy, const FractalParams& params);

/// The octave schedule of FBm and turbulence for a continuous octave count n and parameters.
inline OctaveSchedule octaveSchedule(double n, const FractalParams& params)
{
    OctaveRule rule = OctaveRule::of(params.compat);
    if (params.compat != Compat::Pbrt) rule.weighting = params.weighting;
    return OctaveSchedule(n, params.maxOctaves, params.omega, rule);
}

namespace detail {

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
    Real sum = 0;
    octaveSchedule(n, params).forEachFbmOctave([&](const Octave& o) {
        sum += Real(o.weight * o.blend) *
               detail::octaveNoise<Real>(p, o.frequency, params.seed, o.index, params.time);
    });
    return sum;
}

/// Turbulence with a given continuous octave count n: Σ ωⁱ |N(1.99ⁱ p)|. Default: octaves past n
/// contribute ωⁱ·E|N| and the partial octave blends from E|N| to |N|, so the sum is continuous
/// in n. Compat::Pbrt reproduces pbrt's sum, which counts octave floor(n) twice.
template <typename Real = double>
Real turbulenceOctaves(const glm::dvec3& p, double n, const FractalParams& params)
{
    const OctaveSchedule schedule = octaveSchedule(n, params);
    const OctaveRule& rule = schedule.rule();
    Real sum = 0;
    schedule.forEachTurbulenceTerm([&](const Octave& o, TurbulenceTerm term) {
        const auto absNoise = [&] {
            return std::abs(
                detail::octaveNoise<Real>(p, o.frequency, params.seed, o.index, params.time));
        };
        switch (term) {
            case TurbulenceTerm::Abs: sum += Real(o.weight) * absNoise(); break;
            case TurbulenceTerm::Lerp: {
                const Real absN = schedule.lerpUsesNoise() ? absNoise() : Real(0);
                sum += Real(o.weight) *
                       detail::lerp<Real>(Real(o.blend), Real(rule.partialMean), absN);
                break;
            }
            case TurbulenceTerm::Mean: sum += Real(o.weight * rule.clampedMean); break;
        }
    });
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
