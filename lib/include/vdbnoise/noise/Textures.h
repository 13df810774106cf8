#pragma once

/// @file Textures.h
/// @brief pbrt's procedural textures built on noise (pbrt-v4 book, section 10.6.4; pbrt-v3
///        src/textures/{marble,windy,wrinkled,dots}.h): marble, windy waves, wrinkled, polka
///        dots in 2D and a 3D variant with spheres in cells.

#include "vdbnoise/noise/Fractal.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

namespace vdbnoise {

/// Parameters of the marble texture (pbrt's defaults).
struct MarbleParams {
    /// Scale applied to p and its footprint before anything else.
    double scale = 1.0;
    /// Amplitude of the FBm perturbation of the sine's phase.
    double variation = 0.2;
    /// FBm parameters (omega, maxOctaves, seed, compat).
    FractalParams fractal{};
};

namespace detail {

/// Marble's nine control colours (pbrt's float literals, widened to double).
inline constexpr float kMarbleColors[9][3] = {
    {.58f, .58f, .6f}, {.58f, .58f, .6f}, {.58f, .58f, .6f}, {.5f, .5f, .5f},   {.6f, .59f, .58f},
    {.58f, .58f, .6f}, {.58f, .58f, .6f}, {.2f, .2f, .33f},  {.58f, .58f, .6f},
};

}  // namespace detail

/// Marble's colour for spline parameter t in [0, 1]: 1.5 × the cubic Bézier of control colours
/// c[first..first+3] at 6t − first, first = min(floor(6t), 5) (pbrt-v4's segment rule; pbrt-v3
/// clamps to 1 by mistake). Every channel lies in [1.5·0.2f, 1.5·0.6f] ≈ [0.30, 0.90].
inline glm::dvec3 marbleSpline(double t)
{
    constexpr int kSegments = 9 - 3;
    const double ts = t * kSegments;
    const int first = std::clamp(int(std::floor(ts)), 0, kSegments - 1);
    t = ts - first;
    glm::dvec3 out;
    for (int c = 0; c < 3; ++c) {
        const double c0 = detail::kMarbleColors[first][c], c1 = detail::kMarbleColors[first + 1][c];
        const double c2 = detail::kMarbleColors[first + 2][c],
                     c3 = detail::kMarbleColors[first + 3][c];
        // de Casteljau, in pbrt's order.
        double s0 = (1.f - t) * c0 + t * c1;
        double s1 = (1.f - t) * c1 + t * c2;
        const double s2 = (1.f - t) * c2 + t * c3;
        s0 = (1.f - t) * s0 + t * s1;
        s1 = (1.f - t) * s1 + t * s2;
        out[c] = 1.5f * ((1.f - t) * s0 + t * s1);
    }
    return out;
}

/// Marble's spline parameter t = 0.5 + 0.5·sin(scale·y + variation·FBm(scale·p)).
template <typename Real = double>
double marbleParameter(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy,
                       const MarbleParams& params)
{
    const glm::dvec3 ps = p * params.scale;
    const double f =
        double(fbm<Real>(ps, params.scale * dpdx, params.scale * dpdy, params.fractal));
    const double marble = ps.y + params.variation * f;
    if (!std::isfinite(marble)) return 0.5;
    return .5f + .5f * std::sin(marble);
}

/// pbrt's marble texture: RGB at p with footprint differentials dpdx, dpdy.
template <typename Real = double>
glm::dvec3 marble(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy,
                  const MarbleParams& params = {})
{
    return marbleSpline(marbleParameter<Real>(p, dpdx, dpdy, params));
}

/// pbrt's windy waves: |FBm(0.1p, ω 0.5, 3 octaves)| · FBm(p, ω 0.5, 6 octaves).
template <typename Real = double>
Real windy(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy, uint32_t seed = 0,
           Compat compat = Compat::Default)
{
    FractalParams wind{0.5, 3, 0.0, seed, compat};
    FractalParams wave{0.5, 6, 0.0, seed, compat};
    const double tenth = double(.1f);
    const Real windStrength = fbm<Real>(tenth * p, tenth * dpdx, tenth * dpdy, wind);
    const Real waveHeight = fbm<Real>(p, dpdx, dpdy, wave);
    return std::abs(windStrength) * waveHeight;
}

/// pbrt's wrinkled texture: turbulence (default ω 0.5, 8 octaves).
template <typename Real = double>
Real wrinkled(const glm::dvec3& p, const glm::dvec3& dpdx, const glm::dvec3& dpdy,
              const FractalParams& params = {})
{
    return turbulence<Real>(p, dpdx, dpdy, params);
}

/// Result of a polka-dot lookup.
struct DotSample {
    bool hasDot = false;   ///< whether the point's cell holds a dot
    bool inside = false;   ///< whether the point lies inside that dot
    glm::dvec3 center{0};  ///< the dot's centre (z = 0 for 2D); valid when hasDot
};

/// Dot radius and largest centre shift of pbrt's polka dots, in cell units.
inline constexpr double kDotRadius = double(.35f);
inline constexpr double kDotMaxShift = 0.5 - kDotRadius;

/// pbrt's 2D polka dots at (s, t): cell = floor(st + 0.5); the cell has a dot when
/// N(cell + 0.5, 0.5) > 0; its centre is shifted by 0.15·N at two other offsets; inside when the
/// squared distance is below 0.35². Double precision (the test is a comparison of noise signs).
template <typename Real = double>
DotSample polkaDots2D(double s, double t)
{
    DotSample out;
    if (!(std::isfinite(s) && std::isfinite(t))) return out;
    const double sc = std::floor(s + .5f), tc = std::floor(t + .5f);
    // pbrt adds the float literals to the int cell in float ((float)sCell + 1.5f); beyond
    // 1e6 that rounding would merge lookups, so larger cells add in double.
    const bool smallCell = std::fabs(sc) < 1.0e6 && std::fabs(tc) < 1.0e6;
    const auto off = [smallCell](double cell, float o) {
        return smallCell ? double(float(cell) + o) : cell + double(o);
    };
    const auto noise = [](double x, double y) {
        return double(perlin<Real>(glm::dvec3(x, y, double(.5f))));
    };
    if (!(noise(off(sc, .5f), off(tc, .5f)) > 0)) return out;
    out.hasDot = true;
    out.center.x = sc + kDotMaxShift * noise(off(sc, 1.5f), off(tc, 2.8f));
    out.center.y = tc + kDotMaxShift * noise(off(sc, 4.5f), off(tc, 9.8f));
    const double dx = s - out.center.x, dy = t - out.center.y;
    out.inside = dx * dx + dy * dy < kDotRadius * kDotRadius;
    return out;
}

/// 3D polka dots: spheres of radius 0.35 in unit cells centred on integer points; a cell holds a
/// sphere when N(cell + 0.5) > 0, its centre shifted by 0.15·N at three other offsets.
template <typename Real = double>
DotSample polkaDots3D(const glm::dvec3& p)
{
    DotSample out;
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) return out;
    const glm::dvec3 cell(std::floor(p.x + 0.5), std::floor(p.y + 0.5), std::floor(p.z + 0.5));
    const auto noise = [&](double ox, double oy, double oz) {
        return double(perlin<Real>(cell + glm::dvec3(ox, oy, oz)));
    };
    if (!(noise(0.5, 0.5, 0.5) > 0)) return out;
    out.hasDot = true;
    out.center = cell + kDotMaxShift * glm::dvec3(noise(1.5, 2.8, 0.5), noise(4.5, 9.8, 0.5),
                                                  noise(7.5, 0.5, 3.3));
    const glm::dvec3 d = p - out.center;
    out.inside = d.x * d.x + d.y * d.y + d.z * d.z < kDotRadius * kDotRadius;
    return out;
}

}  // namespace vdbnoise
