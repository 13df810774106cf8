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

double octaveCount(const glm::dvec3& dpdx, const glm::dvec3& dpdy, const FractalParams& params)
{
    if (params.compat == Compat::Pbrt) return octaveCountPbrt(dpdx, dpdy, params.maxOctaves);
    const double len = std::max(glm::length(dpdx), glm::length(dpdy));
    return octaveCount(len, params.maxOctaves, params.octaveBias);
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
