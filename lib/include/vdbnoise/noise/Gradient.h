#pragma once

/// @file Gradient.h
/// @brief Perlin noise and FBm together with their analytic gradients, for simulation code that
///        needs ∇N (advection, curl noise, normals) without finite differences.
///
/// The value is computed with the same operations in the same order as perlin<Real> and
/// fbmOctaves<Real>, so it is bit-identical to them; the gradient is the exact derivative of that
/// evaluation: the product rule through pbrt's trilinear interpolation of the corner gradient dot
/// products (Perlin 2002; pbrt-v4 book, section 10.6.1), with the quintic fade's derivative
/// 30t⁴ − 60t³ + 30t², and the chain rule through the octave scaling 1.99ⁱ of FBm (pbrt-v4 book,
/// section 10.6.2). Perlin noise is C² (the fade has zero first and second derivatives at 0 and
/// 1), so the gradient is continuous across cell faces.

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Perlin.h"

#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

namespace vdbnoise {

/// A scalar field's value and its gradient at one point.
template <typename Real>
struct ValueGradient {
    /// The field's value.
    Real value = 0;
    /// (∂/∂x, ∂/∂y, ∂/∂z) of the field with respect to the point's coordinates.
    glm::vec<3, Real> gradient = glm::vec<3, Real>(0);
};

namespace detail {

/// Derivative of Perlin's fade, 30t⁴ − 60t³ + 30t², evaluated as 30·(t(1 − t))².
template <typename Real>
inline Real fadeDerivative(Real t)
{
    const Real s = t * (1 - t);
    return 30 * s * s;
}

/// pbrt's corner dot product (as detail::gradient, same operations) and its gradient with
/// respect to (dx, dy, dz): the hashed gradient vector itself.
template <typename Real>
inline ValueGradient<Real> cornerWithGradient(int x, int y, int z, Real dx, Real dy, Real dz)
{
    int h = kPerlinPerm[kPerlinPerm[kPerlinPerm[x] + y] + z];
    h &= 15;
    const bool uIsX = h < 8 || h == 12 || h == 13;
    const bool vIsY = h < 4 || h == 12 || h == 13;
    const Real u = uIsX ? dx : dy;
    const Real v = vIsY ? dy : dz;
    ValueGradient<Real> r;
    r.value = ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
    // u and v never select the same axis (u is y only for h ≥ 8 outside {12, 13}, where v is z).
    r.gradient[uIsX ? 0 : 1] += (h & 1) ? Real(-1) : Real(1);
    r.gradient[vIsY ? 1 : 2] += (h & 2) ? Real(-1) : Real(1);
    return r;
}

/// pbrt's Lerp(t, a, b) of two values with gradients, where t = fade(d) depends only on the
/// coordinate `axis` with derivative dt.
template <typename Real>
inline ValueGradient<Real> lerpWithGradient(Real t, Real dt, int axis, const ValueGradient<Real>& a,
                                            const ValueGradient<Real>& b)
{
    ValueGradient<Real> r;
    r.value = lerp(t, a.value, b.value);
    r.gradient = (1 - t) * a.gradient + t * b.gradient;
    r.gradient[axis] += dt * (b.value - a.value);
    return r;
}

/// detail::perlinInCell with its gradient: same corner weights and the same x, y, z lerp order.
template <typename Real>
inline ValueGradient<Real> perlinInCellWithGradient(int ix, int iy, int iz, Real dx, Real dy,
                                                    Real dz)
{
    // Gradient weights at the eight cell corners.
    const auto w000 = cornerWithGradient<Real>(ix, iy, iz, dx, dy, dz);
    const auto w100 = cornerWithGradient<Real>(ix + 1, iy, iz, dx - 1, dy, dz);
    const auto w010 = cornerWithGradient<Real>(ix, iy + 1, iz, dx, dy - 1, dz);
    const auto w110 = cornerWithGradient<Real>(ix + 1, iy + 1, iz, dx - 1, dy - 1, dz);
    const auto w001 = cornerWithGradient<Real>(ix, iy, iz + 1, dx, dy, dz - 1);
    const auto w101 = cornerWithGradient<Real>(ix + 1, iy, iz + 1, dx - 1, dy, dz - 1);
    const auto w011 = cornerWithGradient<Real>(ix, iy + 1, iz + 1, dx, dy - 1, dz - 1);
    const auto w111 = cornerWithGradient<Real>(ix + 1, iy + 1, iz + 1, dx - 1, dy - 1, dz - 1);

    // Faded weights and their derivatives.
    const Real wx = fade(dx), wy = fade(dy), wz = fade(dz);
    const Real dwx = fadeDerivative(dx), dwy = fadeDerivative(dy), dwz = fadeDerivative(dz);

    // Trilinear interpolation, product rule at each lerp: x, then y, then z.
    const auto x00 = lerpWithGradient(wx, dwx, 0, w000, w100);
    const auto x10 = lerpWithGradient(wx, dwx, 0, w010, w110);
    const auto x01 = lerpWithGradient(wx, dwx, 0, w001, w101);
    const auto x11 = lerpWithGradient(wx, dwx, 0, w011, w111);
    const auto y0 = lerpWithGradient(wy, dwy, 1, x00, x10);
    const auto y1 = lerpWithGradient(wy, dwy, 1, x01, x11);
    return lerpWithGradient(wz, dwz, 2, y0, y1);
}

}  // namespace detail

/// Perlin noise at p and its analytic gradient; the value is bit-identical to
/// perlin<Real>(p, latticeOffset), and non-finite input gives value 0 and gradient 0.
template <typename Real = double>
inline ValueGradient<Real> perlinWithGradient(const glm::dvec3& p,
                                              const glm::ivec3& latticeOffset = glm::ivec3(0))
{
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
        return ValueGradient<Real>{};
    }
    const detail::LatticeSplit sx = detail::splitCoordinate(p.x);
    const detail::LatticeSplit sy = detail::splitCoordinate(p.y);
    const detail::LatticeSplit sz = detail::splitCoordinate(p.z);
    constexpr int kMask = kPerlinPeriod - 1;
    return detail::perlinInCellWithGradient<Real>(
        (sx.cell + latticeOffset.x) & kMask, (sy.cell + latticeOffset.y) & kMask,
        (sz.cell + latticeOffset.z) & kMask, Real(sx.frac), Real(sy.frac), Real(sz.frac));
}

/// FBm with continuous octave count n and its analytic gradient Σ ωⁱ·1.99ⁱ·∇N(1.99ⁱ p) (the
/// partial octave's smoothstep weight is constant in p); the value is bit-identical to
/// fbmOctaves<Real>(p, n, params).
template <typename Real = double>
ValueGradient<Real> fbmWithGradient(const glm::dvec3& p, double n, const FractalParams& params)
{
    ValueGradient<Real> sum;
    octaveSchedule(n, params).forEachFbmOctave([&](const Octave& o) {
        const auto octave =
            perlinWithGradient<Real>(o.frequency * p, detail::seedOffset(params.seed, o.index));
        const double weight = o.weight * o.blend;
        sum.value += Real(weight) * octave.value;
        sum.gradient += Real(weight * o.frequency) * octave.gradient;
    });
    return sum;
}

}  // namespace vdbnoise
