// Shape masks: sphere, ellipsoid, box and the height gradient (lib/include/vdbnoise/field/Field.h).

#include "vdbnoise/field/Field.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"

#include "field/FieldMath.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vdbnoise {

namespace {

using namespace fieldmath;

/// A profile that depends on a per-axis-monotone distance d(p) through a non-increasing g(d).
class RadialShape : public Field {
public:
    RadialShape(const glm::dvec3& c, const glm::dvec3& scale) : mCenter(c), mScale(scale) {}

    double evaluate(const glm::dvec3& p, double) const override
    {
        return profile(glm::abs(p - mCenter) / mScale);
    }

    Interval bound(const Box& box, double) const override
    {
        glm::dvec3 nearest, farthest;
        axisDistanceRange(box, mCenter, mScale, nearest, farthest);
        return {profile(farthest), profile(nearest)};
    }

protected:
    /// Value for per-axis distances |Δ|/scale; non-increasing in each component.
    virtual double profile(const glm::dvec3& d) const = 0;

    /// evaluate() over a leaf: the per-axis distances are tables of 8, the profile runs per voxel.
    template <typename Profile>
    void leafProfile(const LeafPoints& leaf, double* out, Profile&& profileOf) const
    {
        double d[3][kLeafDim];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < kLeafDim; ++t)
                d[a][t] = std::fabs(leafCoordinate(leaf, a, t) - mCenter[a]) / mScale[a];
        for (int n = 0; n < kLeafVoxels; ++n)
            out[n] = profileOf(glm::dvec3(d[0][n >> 6], d[1][(n >> 3) & 7], d[2][n & 7]));
    }

    glm::dvec3 mCenter, mScale;
};

class SphereField final : public RadialShape {
public:
    SphereField(const glm::dvec3& c, double r, double edge)
        : RadialShape(c, glm::dvec3(1.0)), mRadius(r), mEdge(edge)
    {}

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        leafProfile(leaf, out, [this](const glm::dvec3& d) { return SphereField::profile(d); });
    }

protected:
    double profile(const glm::dvec3& d) const override
    {
        return 1.0 - ramp(mRadius - mEdge, mRadius, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
    }

private:
    double mRadius, mEdge;
};

class EllipsoidField final : public RadialShape {
public:
    EllipsoidField(const glm::dvec3& c, const glm::dvec3& radii, double edge)
        : RadialShape(c, radii), mEdge(edge)
    {}

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        leafProfile(leaf, out, [this](const glm::dvec3& d) { return EllipsoidField::profile(d); });
    }

protected:
    double profile(const glm::dvec3& d) const override
    {
        return 1.0 - ramp(1.0 - mEdge, 1.0, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
    }

private:
    double mEdge;
};

class BoxField final : public RadialShape {
public:
    BoxField(const glm::dvec3& lo, const glm::dvec3& hi, double edge)
        : RadialShape(0.5 * (lo + hi), glm::dvec3(1.0)), mHalf(0.5 * (hi - lo)), mEdge(edge)
    {}

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        leafProfile(leaf, out, [this](const glm::dvec3& d) { return BoxField::profile(d); });
    }

protected:
    double profile(const glm::dvec3& d) const override
    {
        // Signed distance to the box (Quilez), negative inside.
        const glm::dvec3 q = d - mHalf;
        const glm::dvec3 out = glm::max(q, glm::dvec3(0.0));
        const double sdf = std::sqrt(out.x * out.x + out.y * out.y + out.z * out.z) +
                           std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
        return 1.0 - ramp(-mEdge, 0.0, sdf);
    }

private:
    glm::dvec3 mHalf;
    double mEdge;
};

/// |p − c| − r with the exact range over a box (nearest and farthest point per axis).
class SphereDistanceField final : public Field {
public:
    SphereDistanceField(const glm::dvec3& c, double r) : mCenter(c), mRadius(r) {}

    double evaluate(const glm::dvec3& p, double) const override
    {
        const glm::dvec3 d = p - mCenter;
        return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) - mRadius;
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        double d2[3][kLeafDim];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < kLeafDim; ++t) {
                const double d = leafCoordinate(leaf, a, t) - mCenter[a];
                d2[a][t] = d * d;
            }
        // The same sum, in the same order, as evaluate() at the voxel's centre; the square roots
        // (correctly rounded on every path) in the widest instruction set.
        for (int i = 0; i < kLeafDim; ++i)
            for (int j = 0; j < kLeafDim; ++j) {
                const double xy = d2[0][i] + d2[1][j];
                for (int k = 0; k < kLeafDim; ++k) out[64 * i + 8 * j + k] = xy + d2[2][k];
            }
        detail::leafKernels().sqrtArray(out, kLeafVoxels, out);
        for (int n = 0; n < kLeafVoxels; ++n) out[n] -= mRadius;
    }

    Interval bound(const Box& box, double) const override
    {
        glm::dvec3 nearest, farthest;
        axisDistanceRange(box, mCenter, glm::dvec3(1.0), nearest, farthest);
        return {glm::length(nearest) - mRadius, glm::length(farthest) - mRadius};
    }

private:
    glm::dvec3 mCenter;
    double mRadius;
};

class HeightGradientField final : public Field {
public:
    HeightGradientField(double z0, double z1, double rise, double fall)
        : mZ0(z0), mZ1(z1), mRise(rise), mFall(fall)
    {
        if (!(z1 > z0) || !(rise >= 0 && rise <= fall && fall <= 1)) {
            throw ValueError("height gradient needs z0 < z1 and 0 <= rise <= fall <= 1");
        }
    }
    double evaluate(const glm::dvec3& p, double) const override { return profile(height(p.z)); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        double v[kLeafDim];
        for (int t = 0; t < kLeafDim; ++t) v[t] = profile(height(leafCoordinate(leaf, 2, t)));
        for (int n = 0; n < kLeafVoxels; ++n) out[n] = v[n & 7];
    }

    Interval bound(const Box& box, double) const override
    {
        // Unimodal in h: rises on [0, rise], 1 on [rise, fall], falls on [fall, 1].
        const double h0 = height(box.min.z), h1 = height(box.max.z);
        const double top = (h0 <= mFall && h1 >= mRise) ? 1.0
                           : h1 < mRise                 ? profile(h1)
                                                        : profile(h0);
        return {std::min(profile(h0), profile(h1)), top};
    }

private:
    double height(double z) const { return (z - mZ0) / (mZ1 - mZ0); }
    double profile(double h) const
    {
        if (h <= 0.0 || h >= 1.0) return 0.0;
        return ramp(0.0, mRise, h) * (1.0 - ramp(mFall, 1.0, h));
    }

    double mZ0, mZ1, mRise, mFall;
};

}  // namespace

FieldPtr sphereField(const glm::dvec3& center, double radius, double edge)
{
    if (!(radius > 0) || !(edge >= 0 && edge <= radius)) {
        throw ValueError("sphere needs radius > 0 and 0 <= edge <= radius");
    }
    return std::make_shared<SphereField>(center, radius, edge);
}

FieldPtr ellipsoidField(const glm::dvec3& center, const glm::dvec3& radii, double edge)
{
    if (!(radii.x > 0 && radii.y > 0 && radii.z > 0) || !(edge >= 0 && edge <= 1)) {
        throw ValueError("ellipsoid needs radii > 0 and 0 <= edge <= 1");
    }
    return std::make_shared<EllipsoidField>(center, radii, edge);
}

FieldPtr boxField(const glm::dvec3& min, const glm::dvec3& max, double edge)
{
    if (!(min.x < max.x && min.y < max.y && min.z < max.z) || !(edge >= 0)) {
        throw ValueError("box needs min < max and edge >= 0");
    }
    return std::make_shared<BoxField>(min, max, edge);
}

FieldPtr heightGradientField(double z0, double z1, double rise, double fall)
{
    return std::make_shared<HeightGradientField>(z0, z1, rise, fall);
}

FieldPtr sphereDistanceField(const glm::dvec3& center, double radius)
{
    if (!(radius >= 0) || !std::isfinite(radius) || !std::isfinite(center.x) ||
        !std::isfinite(center.y) || !std::isfinite(center.z)) {
        throw ValueError("sphere distance needs a finite centre and a radius >= 0");
    }
    return std::make_shared<SphereDistanceField>(center, radius);
}

}  // namespace vdbnoise
