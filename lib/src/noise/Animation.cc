#include "vdbnoise/noise/Animation.h"

#include "vdbnoise/detail/Hash.h"

#include <algorithm>
#include <cmath>

namespace vdbnoise {

namespace {

/// A unit direction for (seed, octave): uniform on the sphere (z uniform in [−1, 1], azimuth
/// uniform), from 53-bit fractions of two hashes.
glm::dvec3 octaveDirection(uint32_t seed, int octave)
{
    const uint64_t h = detail::hashCombine(detail::mix64(uint64_t(seed) ^ 0xA5F1D2C3B4E59687ull),
                                           uint64_t(uint32_t(octave)));
    const uint64_t g = detail::mix64(h);
    constexpr double kUnit = 1.0 / 9007199254740992.0;  // 2⁻⁵³
    const double z = 2.0 * double(h >> 11) * kUnit - 1.0;
    const double phi = 2.0 * 3.14159265358979323846 * double(g >> 11) * kUnit;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return glm::dvec3(r * std::cos(phi), r * std::sin(phi), z);
}

}  // namespace

glm::dvec3 octaveTimeOffset(uint32_t seed, int octave, double time)
{
    if (time == 0.0 || !std::isfinite(time)) return glm::dvec3(0.0);
    const double speed = kOctaveDriftSpeed * std::pow(1.99, -double(octave) / 3.0);
    return (time * speed) * octaveDirection(seed, octave);
}

}  // namespace vdbnoise
