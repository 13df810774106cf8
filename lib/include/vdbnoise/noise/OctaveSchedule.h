#pragma once

/// @file OctaveSchedule.h
/// @brief The octave schedule every fractal sum follows: for a continuous octave count n, the
///        frequency, weight and blend of each octave (pbrt-v4 book, section 10.6.2–10.6.3;
///        docs/NOISE.md §"FBm and turbulence").
///
/// Octave i has frequency λⁱ (λ = 1.99, the lacunarity) and weight ωⁱ, both running products in
/// double; floor(n) octaves have blend 1, octave floor(n) is faded in by smoothstep(0.3, 0.7,
/// n − floor(n)) and the octaves past it have blend 0. FBm, turbulence, their analytic gradient,
/// the SIMD leaf plans and Worley FBm all take their octaves from here, so they agree to the bit.
/// pbrt compatibility (its float literals, the partial octave its turbulence counts twice) is a
/// property of the schedule's rule, not of the sums.
///
/// OctaveWeighting::Nyquist replaces the smoothstep blend by what the grid can hold: octave i's
/// blend is the fraction of its power below the grid's Nyquist limit (perlinPowerBelow), and n is
/// then the count nyquistOctaveCount gives (octaves touched, from the footprint).
///
/// @code
/// const OctaveSchedule schedule(n, 8, 0.5);  // n from octaveCount, 8 octaves at most, ω = 0.5
/// double sum = 0;
/// schedule.forEachFbmOctave([&](const Octave& o) {
///     sum += o.weight * o.blend * perlin(o.frequency * p);
/// });
/// @endcode

#include <algorithm>
#include <cmath>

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

namespace detail {

/// pbrt's SmoothStep: 0 below a, 1 above b, Hermite in between.
inline double smoothStep(double a, double b, double x)
{
    if (a == b) return x < a ? 0.0 : 1.0;
    const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

}  // namespace detail

/// How the octaves past the resolvable ones are weighted.
enum class OctaveWeighting {
    /// pbrt's: floor(n) octaves in full, one faded in by smoothstep(0.3, 0.7, frac(n)).
    Blend,
    /// Each octave by the fraction of its power the voxel grid can hold: blend_i = F(c_i), F =
    /// perlinPowerBelow, c_i = 1/(2h·λⁱ) the grid's Nyquist wavenumber in octave i's units (h the
    /// footprint, noise units per voxel). The count n encodes h (nyquistOctaveCount).
    Nyquist,
};

/// Table range of perlinPowerBelow: F is 0 for log2(c) at or below kNyquistLog2Low.
inline constexpr double kNyquistLog2Low = -3.25;

/// The fraction of the power of Perlin noise (unit frequency) whose wavenumber lies in the cube
/// max |k_a| <= c (cycles per unit): the part a grid of voxel size 1/(2c) samples without
/// aliasing. Tabulated over log2(c) ∈ [−3.25, 2.25] every 0.25 (0 below, 1 above), linear in
/// between, from the separable spectrum of Perlin's gradient wavelets (bench/perlin_spectrum.py;
/// TestOctaveWeighting checks it against an FFT of Perlin samples). F(1/2) = 0.375, F(1) = 0.979.
double perlinPowerBelow(double cutoff);

/// perlinPowerBelow of 2^log2Cutoff.
double perlinPowerBelowLog2(double log2Cutoff);

/// The constants of an octave schedule.
struct OctaveRule {
    /// Frequency ratio between successive octaves.
    double lacunarity = 1.99;
    /// Edges of the smoothstep that fades in the partial octave.
    double blendLow = 0.3, blendHigh = 0.7;
    /// Turbulence: the value the partial octave's |N| is blended from.
    double partialMean = kPerlinMeanAbs;
    /// Turbulence: the value of an octave past n (the mean of |N|).
    double clampedMean = kPerlinMeanAbs;
    /// Turbulence: pbrt-v3's sum, which adds the partial octave's clamped mean as well.
    bool countPartialTwice = false;
    /// How octaves are weighted (Blend: pbrt's smoothstep).
    OctaveWeighting weighting = OctaveWeighting::Blend;

    /// The rule of a compatibility mode (Compat::Pbrt: pbrt-v3's float literals and turbulence).
    static OctaveRule of(Compat compat)
    {
        if (compat != Compat::Pbrt) return OctaveRule{};
        // pbrt-v3 texture.cpp: lambda *= 1.99f, SmoothStep(.3f, .7f, ·), Lerp(·, 0.2, |N|) for the
        // partial octave (a double literal), then o * 0.2f for octaves nInt..maxOctaves−1.
        return OctaveRule{double(1.99f), double(.3f), double(.7f),           0.2,
                          double(.2f),   true,        OctaveWeighting::Blend};
    }
};

/// One octave of a fractal sum.
struct Octave {
    int index;         ///< i, from 0 (the per-octave seed is derived from it)
    double frequency;  ///< lacunarityⁱ, as a running product
    double weight;     ///< ωⁱ, as a running product
    double blend;      ///< 1 below floor(n), smoothstep of n − floor(n) at floor(n), 0 past it
                       ///< (Nyquist: the fraction of the octave's power the grid holds)
};

/// How turbulence uses an octave (see OctaveSchedule::forEachTurbulenceTerm).
enum class TurbulenceTerm {
    Abs,   ///< a full octave: weight·|N|
    Lerp,  ///< the partial octave: weight·lerp(blend, partialMean, |N|)
    Mean,  ///< an octave past n: weight·clampedMean
};

/// The octaves of a fractal sum for a continuous octave count n.
class OctaveSchedule {
public:
    /// n is clamped to [0, maxOctaves] (NaN gives 0), maxOctaves to [0, kMaxOctaveLimit].
    /// Nyquist weighting: n is nyquistOctaveCount's (octave i is touched for i < n, and its
    /// cutoff is log2 c_i = n·log2(λ) + kNyquistLog2Low − log2(λⁱ)).
    OctaveSchedule(double n, int maxOctaves, double omega, const OctaveRule& rule = OctaveRule{})
        : mRule(rule), mOmega(omega), mMaxOctaves(std::clamp(maxOctaves, 0, kMaxOctaveLimit))
    {
        if (nyquist()) {
            mLog2Cutoff0 = (n > 0 ? n : 0.0) * std::log2(mRule.lacunarity) + kNyquistLog2Low;
            mCount = n > 0 ? std::min(n, double(mMaxOctaves)) : 0.0;
            mEnd = int(std::ceil(mCount));
            mFull = 0;
            forEach(mEnd, [&](const Octave& o) { mFull += o.blend == 1.0 ? 1 : 0; });
            mPartial = 0;
            forEach(std::min(mFull + 1, mEnd), [&](const Octave& o) { mPartial = o.blend; });
            if (mFull == mEnd) mPartial = 0;
            return;
        }
        mCount = n > 0 ? std::min(n, double(mMaxOctaves)) : 0.0;
        mFull = int(std::floor(mCount));
        mPartial = detail::smoothStep(mRule.blendLow, mRule.blendHigh, mCount - mFull);
    }

    /// The clamped octave count.
    double count() const { return mCount; }
    /// Whether the blends follow the grid's Nyquist limit.
    bool nyquist() const { return mRule.weighting == OctaveWeighting::Nyquist; }
    /// Octaves summed in full: floor(n) (Nyquist: the leading octaves of blend 1).
    int fullOctaves() const { return mFull; }
    /// Blend of octave floor(n) (Nyquist: of the first octave below 1, or 0).
    double partialBlend() const { return mPartial; }
    /// The clamped maximum octave count.
    int maxOctaves() const { return mMaxOctaves; }
    /// The schedule's constants.
    const OctaveRule& rule() const { return mRule; }

    /// Calls f(const Octave&) for octaves 0 .. end − 1 in order.
    template <typename F>
    void forEach(int end, F&& f) const
    {
        double frequency = 1, weight = 1;
        for (int i = 0; i < end; ++i) {
            double blend;
            if (nyquist()) {
                blend = i < mEnd ? perlinPowerBelowLog2(mLog2Cutoff0 - std::log2(frequency)) : 0.0;
            } else {
                blend = i < mFull ? 1.0 : i == mFull ? mPartial : 0.0;
            }
            f(Octave{i, frequency, weight, blend});
            frequency *= mRule.lacunarity;
            weight *= mOmega;
        }
    }

    /// FBm's octaves: the floor(n) full ones, then the partial one if its blend is positive.
    template <typename F>
    void forEachFbmOctave(F&& f) const
    {
        if (nyquist()) return forEach(mEnd, f);
        forEach(mFull + (mPartial > 0 ? 1 : 0), f);
    }

    /// The octaves n touches at all, ceil(n): a bound on the weight FBm can use.
    template <typename F>
    void forEachTouchedOctave(F&& f) const
    {
        forEach(int(std::ceil(mCount)), f);
    }

    /// Turbulence's terms in order, f(const Octave&, TurbulenceTerm): Abs for the full octaves,
    /// Lerp for octave floor(n) when it is below maxOctaves, Mean for the octaves after it up to
    /// maxOctaves. With rule.countPartialTwice (pbrt) octave floor(n) is a Lerp term even at
    /// maxOctaves and, below maxOctaves, a Mean term too. Nyquist: Abs for blend 1, Lerp for a
    /// blend in (0, 1), Mean for blend 0, each octave up to maxOctaves once.
    template <typename F>
    void forEachTurbulenceTerm(F&& f) const
    {
        if (nyquist()) {
            return forEach(mMaxOctaves, [&](const Octave& o) {
                f(o, o.blend == 1.0  ? TurbulenceTerm::Abs
                     : o.blend > 0.0 ? TurbulenceTerm::Lerp
                                     : TurbulenceTerm::Mean);
            });
        }
        const bool twice = mRule.countPartialTwice;
        forEach(twice ? std::max(mFull + 1, mMaxOctaves) : mMaxOctaves, [&](const Octave& o) {
            if (o.index < mFull) return f(o, TurbulenceTerm::Abs);
            if (o.index == mFull) {
                f(o, TurbulenceTerm::Lerp);
                if (!twice) return;
            }
            if (o.index < mMaxOctaves) f(o, TurbulenceTerm::Mean);
        });
    }

    /// Whether turbulence's Lerp term needs the octave's noise: pbrt always evaluates it, the
    /// default only when the blend is positive (otherwise |N| enters with weight 0).
    bool lerpUsesNoise() const { return mRule.countPartialTwice || mPartial > 0 || nyquist(); }

private:
    OctaveRule mRule;
    double mOmega;
    int mMaxOctaves;
    double mCount = 0;
    int mFull = 0;
    double mPartial = 0;
    int mEnd = 0;             // Nyquist: octaves touched, ceil(n)
    double mLog2Cutoff0 = 0;  // Nyquist: log2 of octave 0's cutoff
};

}  // namespace vdbnoise
