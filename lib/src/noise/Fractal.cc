#include "vdbnoise/noise/Fractal.h"

#include <algorithm>
#include <cmath>

namespace vdbnoise {

double octaveCount(double footprintLength, int maxOctaves, double bias)
{
    const double maxN = double(std::clamp(maxOctaves, 0, kMaxOctaveLimit));
    const double len = std::fabs(footprintLength);
    if (std::isnan(len)) return 0.0;
    // A NaN bias is kAutoOctaveBias (noise/Noise.h): at a point that is pbrt's rule, bias 0, so a
    // FractalParams copied from a default NoiseSpec gives the point API's values.
    if (std::isnan(bias)) bias = 0.0;
    if (len == 0.0) return maxN;  // a point sample: everything the caller allows
    // pbrt's count, plus the bias once at least one octave is resolvable: the bias fades in
    // over n0 ∈ [0, 1], so voxels of half a cell or more still get no octave, and n stays
    // continuous in the footprint.
    const double n0 = -1.0 - std::log2(len);
    const double n = n0 + bias * std::clamp(n0, 0.0, 1.0);
    return std::clamp(n, 0.0, maxN);
}

double octaveCountPbrt(const glm::dvec3& dpdx, const glm::dvec3& dpdy, int maxOctaves)
{
    // pbrt-v3 texture.cpp: Float len2 = max(dpdx.LengthSquared(), dpdy.LengthSquared());
    //                      Float n = Clamp(-1 - .5f * Log2(len2), 0, maxOctaves);
    const double lx = dpdx.x * dpdx.x + dpdx.y * dpdx.y + dpdx.z * dpdx.z;
    const double ly = dpdy.x * dpdy.x + dpdy.y * dpdy.y + dpdy.z * dpdy.z;
    const double len2 = std::max(lx, ly);
    if (std::isnan(len2)) return 0.0;
    constexpr double kInvLog2 = 1.442695040888963387004650940071;  // pbrt's Log2
    const double n = -1 - double(.5f) * (std::log(len2) * kInvLog2);
    const double maxN = double(std::clamp(maxOctaves, 0, kMaxOctaveLimit));
    if (n < 0) return 0.0;
    if (n > maxN) return maxN;
    return n;
}

double nyquistOctaveCount(double footprintLength, double bias)
{
    const double len = std::fabs(footprintLength);
    if (std::isnan(len)) return 0.0;
    if (std::isnan(bias)) bias = 0.0;  // kAutoOctaveBias, as in octaveCount
    if (len == 0.0) return kNyquistCountLimit;
    const double log2Cutoff = -1.0 - std::log2(len) + bias;
    const double n = (log2Cutoff - kNyquistLog2Low) / std::log2(OctaveRule{}.lacunarity);
    return std::clamp(n, 0.0, kNyquistCountLimit);
}

double octaveCount(const glm::dvec3& dpdx, const glm::dvec3& dpdy, const FractalParams& params)
{
    if (params.compat == Compat::Pbrt) return octaveCountPbrt(dpdx, dpdy, params.maxOctaves);
    const double len = std::max(glm::length(dpdx), glm::length(dpdy));
    if (params.weighting == OctaveWeighting::Nyquist)
        return nyquistOctaveCount(len, params.octaveBias);
    return octaveCount(len, params.maxOctaves, params.octaveBias);
}

namespace {

/// perlinPowerBelow at log2(c) = kNyquistLog2Low + 0.25·i, printed by bench/perlin_spectrum.py
/// (the first node forced to 0: F(2^−3.25) = 0.0005 is dropped so octaves end continuously).
constexpr double kNyquistFraction[] = {
    0.000000, 0.001149, 0.002642, 0.005989, 0.013313, 0.028809, 0.060073, 0.119091,
    0.220706, 0.374818, 0.571359, 0.769440, 0.913829, 0.979162, 0.992452, 0.995907,
    0.999502, 0.999850, 0.999933, 0.999990, 0.999995, 0.999999, 1.000000,
};
constexpr int kNyquistNodes = int(sizeof kNyquistFraction / sizeof kNyquistFraction[0]);

}  // namespace

double perlinPowerBelowLog2(double log2Cutoff)
{
    if (std::isnan(log2Cutoff)) return 0.0;
    const double x = (log2Cutoff - kNyquistLog2Low) * 4.0;
    if (x <= 0.0) return 0.0;
    if (x >= double(kNyquistNodes - 1)) return 1.0;
    const int i = int(x);
    const double t = x - double(i);
    return kNyquistFraction[i] + t * (kNyquistFraction[i + 1] - kNyquistFraction[i]);
}

double perlinPowerBelow(double cutoff)
{
    return cutoff > 0 ? perlinPowerBelowLog2(std::log2(cutoff)) : 0.0;
}

double fractalWeightSum(double n, double omega)
{
    double sum = 0;
    OctaveSchedule(n, kMaxOctaveLimit, omega).forEachTouchedOctave([&](const Octave& o) {
        sum += o.weight;
    });
    return sum;
}

}  // namespace vdbnoise
