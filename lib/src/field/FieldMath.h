#pragma once

// Interval arithmetic and small helpers shared by the field nodes (private to lib/src/field).

#include "vdbnoise/field/Field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

namespace vdbnoise::fieldmath {
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Nodes this cheap (a few arithmetic nodes over coordinates and constants) are evaluated
/// exactly for a band (Field::evaluateLeafWithin): mapping it through them would cost more than
/// they do.
inline constexpr double kExactCost = 8.0;

// ---------------------------------------------------------------------------------------------
// Interval arithmetic (conservative; 0·∞ counts as 0, an unknown result is (−∞, ∞)).

inline Interval unbounded()
{
    return {-kInf, kInf};
}

inline double mulBound(double a, double b)
{
    return (a == 0.0 || b == 0.0) ? 0.0 : a * b;
}

inline Interval sanitize(Interval r)
{
    if (std::isnan(r.lo) || std::isnan(r.hi)) return unbounded();
    return r;
}

inline Interval operator+(Interval a, Interval b)
{
    return sanitize({a.lo + b.lo, a.hi + b.hi});
}
inline Interval operator-(Interval a, Interval b)
{
    return sanitize({a.lo - b.hi, a.hi - b.lo});
}

inline Interval operator*(Interval a, Interval b)
{
    const double p[4] = {mulBound(a.lo, b.lo), mulBound(a.lo, b.hi), mulBound(a.hi, b.lo),
                         mulBound(a.hi, b.hi)};
    return sanitize({*std::min_element(p, p + 4), *std::max_element(p, p + 4)});
}

inline Interval operator/(Interval a, Interval b)
{
    if (b.lo <= 0.0 && b.hi >= 0.0) return unbounded();
    return a * Interval{1.0 / b.hi, 1.0 / b.lo};
}

/// Hermite ramp from 0 at e0 to 1 at e1 (e0 < e1).
inline double ramp(double e0, double e1, double x)
{
    if (!(e1 > e0)) return x < e0 ? 0.0 : 1.0;
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

/// Nearest and farthest |p − c| per axis over a box, for functions that grow with each |Δ|.
inline void axisDistanceRange(const Box& box, const glm::dvec3& c, const glm::dvec3& scale,
                              glm::dvec3& nearest, glm::dvec3& farthest)
{
    for (int a = 0; a < 3; ++a) {
        const double lo = box.min[a] - c[a], hi = box.max[a] - c[a];
        nearest[a] = (lo <= 0.0 && hi >= 0.0) ? 0.0 : std::min(std::fabs(lo), std::fabs(hi));
        farthest[a] = std::max(std::fabs(lo), std::fabs(hi));
        nearest[a] /= scale[a];
        farthest[a] /= scale[a];
    }
}

/// The world coordinate of voxel t of a leaf on axis a, as LeafPoints::point computes it.
inline double leafCoordinate(const LeafPoints& leaf, int a, int t)
{
    return leaf.origin[a] + leaf.voxelSize * double(t);
}

/// The noise-space coordinates of a leaf's voxel planes along each axis: q[a][t] =
/// leafCoordinate(leaf, a, t)·frequency + offset[a] (the leaf kernels' separable input).
inline void leafNoiseCoordinates(const LeafPoints& leaf, double frequency, const glm::dvec3& offset,
                                 double (&q)[3][kLeafDim])
{
    for (int a = 0; a < 3; ++a)
        for (int t = 0; t < kLeafDim; ++t)
            q[a][t] = leafCoordinate(leaf, a, t) * frequency + offset[a];
}

/// For y(v) monotone in v: the first v from guess, stepping towards +∞ (up) or −∞, at which
/// accept(y(v)) holds, or NaN when none is found quickly. A child may then return anything on
/// the far side of that v (inverseThreshold and the sums' and remaps' mirror cases).
template <typename F, typename A>
inline double seekThreshold(F&& y, double guess, A&& accept, bool up)
{
    if (!std::isfinite(guess)) return std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < 64; ++i) {
        if (accept(y(guess))) return guess;
        guess = std::nextafter(guess, up ? kInf : -kInf);
    }
    return std::numeric_limits<double>::quiet_NaN();
}

/// For y(v) non-decreasing in v: the largest v found (down from guess) with y(v) ≤ threshold,
/// or NaN when none is found quickly. Inputs at or below it map to at most threshold, so a child
/// may return anything not above it there.
template <typename F>
inline double inverseThreshold(F&& y, double guess, double threshold)
{
    return seekThreshold(
        y, guess, [threshold](double v) { return v <= threshold; }, /*up=*/false);
}

// ---------------------------------------------------------------------------------------------
// Care intervals (Field::boundIn)

/// Whether every value of v lies at or below care.lo or at or above care.hi.
inline bool outside(const Interval& v, const Interval& care)
{
    return v.hi <= care.lo || v.lo >= care.hi;
}

/// Whether care tells every value apart (bound() itself).
inline bool caresAll(const Interval& care)
{
    return care.lo == -kInf && care.hi == kInf;
}

/// The care of x in x + y for y in other: x outside it puts x + y outside care (up to rounding,
/// which only makes a bound wider than it need be).
inline Interval shiftCare(const Interval& care, const Interval& other)
{
    return sanitize({care.lo - other.hi, care.hi - other.lo});
}

/// A box holding every point a grid can have, for bounds over all space.
inline constexpr Box kEverywhere{glm::dvec3(-1e300), glm::dvec3(1e300)};

/// The box of a leaf's voxel centres (with the leaf's lattice hint).
inline Box leafBox(const LeafPoints& leaf)
{
    return Box{leaf.origin, leaf.origin + double(kLeafDim - 1) * leaf.voxelSize, leaf.lattice};
}

/// When field's bound over the leaf puts every value at or past threshold on the side its
/// caller drops (above: at or below it; else at or above it), fills out with that bound's edge
/// (a value on the dropped side) and returns true: the leaf need not be evaluated.
inline bool boundDropsLeaf(const Field& field, const LeafPoints& leaf, double threshold, bool above,
                           double* out)
{
    const Interval b = field.bound(leafBox(leaf), leaf.voxelSize);
    if (above ? !(b.hi <= threshold) : !(b.lo >= threshold)) return false;
    std::fill(out, out + kLeafVoxels, above ? b.hi : b.lo);
    return true;
}

/// A number no other field instance has (for per-thread caches keyed by field: ids are never
/// reused, unlike addresses).
inline uint64_t nextFieldId()
{
    static std::atomic<uint64_t> counter{0};
    return ++counter;
}

}  // namespace vdbnoise::fieldmath
