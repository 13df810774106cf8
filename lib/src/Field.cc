#include "vdbnoise/Field.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vdbnoise {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Interval arithmetic (conservative; 0·∞ counts as 0, an unknown result is (−∞, ∞)).

Interval unbounded() { return {-kInf, kInf}; }

double mulBound(double a, double b) { return (a == 0.0 || b == 0.0) ? 0.0 : a * b; }

Interval sanitize(Interval r)
{
    if (std::isnan(r.lo) || std::isnan(r.hi)) return unbounded();
    return r;
}

Interval operator+(Interval a, Interval b) { return sanitize({a.lo + b.lo, a.hi + b.hi}); }
Interval operator-(Interval a, Interval b) { return sanitize({a.lo - b.hi, a.hi - b.lo}); }

Interval operator*(Interval a, Interval b)
{
    const double p[4] = {mulBound(a.lo, b.lo), mulBound(a.lo, b.hi), mulBound(a.hi, b.lo),
                         mulBound(a.hi, b.hi)};
    return sanitize({*std::min_element(p, p + 4), *std::max_element(p, p + 4)});
}

Interval operator/(Interval a, Interval b)
{
    if (b.lo <= 0.0 && b.hi >= 0.0) return unbounded();
    return a * Interval{1.0 / b.hi, 1.0 / b.lo};
}

/// Hermite ramp from 0 at e0 to 1 at e1 (e0 < e1).
double ramp(double e0, double e1, double x)
{
    if (!(e1 > e0)) return x < e0 ? 0.0 : 1.0;
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

/// Nearest and farthest |p − c| per axis over a box, for functions that grow with each |Δ|.
void axisDistanceRange(const Box& box, const glm::dvec3& c, const glm::dvec3& scale,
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

/// For y(v) non-decreasing in v: the largest v found (down from guess) with y(v) ≤ threshold,
/// or NaN when none is found quickly. Inputs at or below it map to at most threshold, so a child
/// may return anything not above it there.
template <typename F>
double inverseThreshold(F&& y, double guess, double threshold)
{
    if (!std::isfinite(guess)) return std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < 64; ++i) {
        if (y(guess) <= threshold) return guess;
        guess = std::nextafter(guess, -kInf);
    }
    return std::numeric_limits<double>::quiet_NaN();
}

// ---------------------------------------------------------------------------------------------
// Leaves

class ConstantField final : public Field {
public:
    explicit ConstantField(double v) : mValue(v) {}
    double evaluate(const glm::dvec3&, double) const override { return mValue; }
    void evaluateLeaf(const LeafPoints&, double* out) const override
    {
        std::fill(out, out + kLeafVoxels, mValue);
    }
    Interval bound(const Box&, double) const override { return {mValue, mValue}; }

    double value() const { return mValue; }

private:
    double mValue;
};

/// The value of a constant field, or NaN for any other field.
double constantValue(const FieldPtr& f)
{
    const auto* c = dynamic_cast<const ConstantField*>(f.get());
    return c ? c->value() : std::numeric_limits<double>::quiet_NaN();
}

class CoordinateField final : public Field {
public:
    explicit CoordinateField(int axis) : mAxis(axis)
    {
        if (axis < 0 || axis > 2) throw ValueError("coordinate axis must be 0, 1 or 2");
    }
    double evaluate(const glm::dvec3& p, double) const override { return p[mAxis]; }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        for (int n = 0; n < kLeafVoxels; ++n) {
            const int t = mAxis == 0 ? n >> 6 : mAxis == 1 ? (n >> 3) & 7 : n & 7;
            out[n] = leafCoordinate(leaf, mAxis, t);
        }
    }
    Interval bound(const Box& box, double) const override { return {box.min[mAxis], box.max[mAxis]}; }

private:
    int mAxis;
};

class NoiseField final : public Field {
public:
    NoiseField(const NoiseSpec& spec, double frequency, const glm::dvec3& offset, Precision precision)
        : mSpec(spec), mFrequency(frequency), mOffset(offset), mPrecision(precision)
    {
        validate(spec);
        if (!(std::isfinite(frequency) && frequency > 0)) {
            throw ValueError("noise frequency must be finite and > 0, got " + std::to_string(frequency));
        }
    }

    double evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        if (usesGridKernel()) {
            // The float grid kernel for one voxel (detail/LeafKernels.h): evaluateLeaf's bits.
            return detail::evaluateFractalPlan(plan(voxelSize), p * mFrequency + mOffset);
        }
        double out[3];
        vdbnoise::evaluate(mSpec, p * mFrequency + mOffset, footprint(voxelSize), glm::dvec3(0.0),
                           mPrecision, out);
        return out[0];
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        if (usesGridKernel()) {
            double q[3][kLeafDim];
            for (int a = 0; a < 3; ++a)
                for (int t = 0; t < kLeafDim; ++t)
                    q[a][t] = (leaf.origin[a] + leaf.voxelSize * double(t)) * mFrequency + mOffset[a];
            detail::evaluateFractalPlanLeaf(plan(leaf.voxelSize), q[0], q[1], q[2], out);
            return;
        }
        const NoiseType t = mSpec.type;
        if (t != NoiseType::FBm && t != NoiseType::Turbulence && t != NoiseType::Wrinkled &&
            t != NoiseType::Perlin) {
            Field::evaluateLeaf(leaf, out);
            return;
        }
        // The octave count is the same for every voxel of a grid: compute it once. This is the
        // same n that evaluate() derives per point, so the values are bit-identical.
        const double n = octaveCount(footprint(leaf.voxelSize), glm::dvec3(0.0), mSpec.fractal);
        const glm::ivec3 lattice = detail::seedOffset(mSpec.fractal.seed, 0);
        for (int i = 0; i < kLeafVoxels; ++i) {
            const glm::dvec3 q = leaf.point(i) * mFrequency + mOffset;
            out[i] = mPrecision == Precision::Double ? evaluateAt<double>(q, n, lattice)
                                                     : evaluateAt<float>(q, n, lattice);
        }
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        if (!usesGridKernel()) {
            evaluateLeaf(leaf, out);
            return;
        }
        // Octaves stop once the partial sums plus every remaining octave's amplitude stay at or
        // below threshold over the whole leaf.
        double q[3][kLeafDim];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < kLeafDim; ++t)
                q[a][t] = (leaf.origin[a] + leaf.voxelSize * double(t)) * mFrequency + mOffset[a];
        detail::evaluateFractalPlanLeaf(plan(leaf.voxelSize), q[0], q[1], q[2], out, threshold);
    }

    Interval bound(const Box&, double voxelSize) const override
    {
        const FractalParams& f = mSpec.fractal;
        const double n = octaveCount(footprint(voxelSize), glm::dvec3(0.0), f);
        switch (mSpec.type) {
        case NoiseType::Perlin: return {-kPerlinBound, kPerlinBound};
        case NoiseType::FBm: {
            const double b = kPerlinBound * fractalWeightSum(n, f.omega);
            return {-b, b};
        }
        case NoiseType::Turbulence:
        case NoiseType::Wrinkled:
            // Every octave, resolved or clamped to its mean, adds at most 1.04·ωⁱ (pbrt's
            // variant one octave more).
            return {0.0, kPerlinBound * fractalWeightSum(f.maxOctaves + 1.0, f.omega)};
        case NoiseType::Windy: {
            const double b = kPerlinBound * kPerlinBound * fractalWeightSum(3, 0.5) *
                             fractalWeightSum(6, 0.5);
            return {-b, b};
        }
        case NoiseType::Dots:
        case NoiseType::Dots3D:
        case NoiseType::Marble: return {0.0, 1.0};
        case NoiseType::Worley: return {0.0, kInf};
        }
        return unbounded();
    }

    double octavesUsed(double voxelSize) const override
    {
        if (mSpec.type == NoiseType::Perlin || mSpec.type == NoiseType::Dots ||
            mSpec.type == NoiseType::Dots3D) {
            return 1.0;
        }
        return octaveCount(footprint(voxelSize), glm::dvec3(0.0), mSpec.fractal);
    }

private:
    glm::dvec3 footprint(double voxelSize) const
    {
        return glm::dvec3(voxelSize * mFrequency, 0.0, 0.0);
    }

    /// Float Perlin and its fractals run on the grid kernel, point and leaf alike.
    bool usesGridKernel() const
    {
        const NoiseType t = mSpec.type;
        return mPrecision == Precision::Float &&
               (t == NoiseType::Perlin || t == NoiseType::FBm || t == NoiseType::Turbulence ||
                t == NoiseType::Wrinkled);
    }

    /// The fractal plan for a voxel size, cached per thread (a leaf costs less than a plan).
    const detail::FractalPlan& plan(double voxelSize) const
    {
        struct Entry {
            uint64_t field = 0;
            double voxelSize = 0;
            detail::FractalPlan plan;
        };
        thread_local Entry cache[4];
        thread_local unsigned next = 0;
        for (const Entry& e : cache)
            if (e.field == mId && e.voxelSize == voxelSize) return e.plan;
        Entry& e = cache[next++ % 4];
        const double n = octaveCount(footprint(voxelSize), glm::dvec3(0.0), mSpec.fractal);
        const NoiseType t = mSpec.type == NoiseType::Wrinkled ? NoiseType::Turbulence : mSpec.type;
        e.plan = detail::makeFractalPlan(t, n, mSpec.fractal);
        e.field = mId;
        e.voxelSize = voxelSize;
        return e.plan;
    }

    /// Unique per field object (ids are never reused, unlike addresses).
    static uint64_t nextId()
    {
        static std::atomic<uint64_t> counter{0};
        return ++counter;
    }

    template <typename Real>
    double evaluateAt(const glm::dvec3& q, double n, const glm::ivec3& lattice) const
    {
        switch (mSpec.type) {
        case NoiseType::Perlin: return perlin<Real>(q, lattice);
        case NoiseType::FBm: return fbmOctaves<Real>(q, n, mSpec.fractal);
        default: return turbulenceOctaves<Real>(q, n, mSpec.fractal);
        }
    }

    NoiseSpec mSpec;
    double mFrequency;
    glm::dvec3 mOffset;
    Precision mPrecision;
    uint64_t mId = nextId();
};

class WorleyField final : public Field {
public:
    WorleyField(const WorleyParams& params, double frequency, const glm::dvec3& offset)
        : mParams(params), mFrequency(frequency), mOffset(offset),
          mProcess((validate(params), params.density), params.seed)
    {
    }
    double evaluate(const glm::dvec3& p, double) const override
    {
        return worley(p * mFrequency + mOffset, mParams);
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        // The leaf-coherent exact search: the same distances as worley() at each voxel.
        double q[3][kLeafDim];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < kLeafDim; ++t)
                q[a][t] = (leaf.origin[a] + leaf.voxelSize * double(t)) * mFrequency + mOffset[a];
        const int k = worleyOrder(mParams.feature);
        double dist[kWorleyMaxOrder * kLeafVoxels];
        detail::worleyLeafNearest(q[0], q[1], q[2], k, mParams.metric, mProcess, dist);
        for (int n = 0; n < kLeafVoxels; ++n) {
            out[n] = mParams.feature == WorleyFeature::F2MinusF1
                         ? dist[kLeafVoxels + n] - dist[n]
                         : dist[(k - 1) * kLeafVoxels + n];
        }
    }
    Interval bound(const Box&, double) const override { return {0.0, kInf}; }

private:
    WorleyParams mParams;
    double mFrequency;
    glm::dvec3 mOffset;
    WorleyPointProcess mProcess;
};

class WorleyFbmField final : public Field {
public:
    WorleyFbmField(const WorleyParams& params, const FractalParams& fractal, double frequency,
                   const glm::dvec3& offset)
        : mParams(params), mFractal(fractal), mFrequency(frequency), mOffset(offset)
    {
        validate(params);
        mParams.feature = WorleyFeature::F1;
        // The mean of clamp(1 − F1) stands in for octaves the voxel cannot hold; measure it once
        // on a fixed point set (deterministic).
        double sum = 0;
        const int n = 16;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k) {
                    const glm::dvec3 q((i + 0.37) * 0.61, (j + 0.71) * 0.59, (k + 0.13) * 0.67);
                    sum += octaveValue(q, 0);
                }
        mMean = sum / (n * n * n);
    }

    double evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        return evaluateAt(p * mFrequency + mOffset, octaves(voxelSize));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        // evaluateAt for all voxels at once, each octave by the leaf-coherent exact search.
        const double n = octaves(leaf.voxelSize);
        double q[3][kLeafDim];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < kLeafDim; ++t)
                q[a][t] = (leaf.origin[a] + leaf.voxelSize * double(t)) * mFrequency + mOffset[a];
        const int maxOct = std::clamp(mFractal.maxOctaves, 0, kMaxOctaveLimit);
        double sum[kLeafVoxels], f1[kLeafVoxels];
        std::fill(sum, sum + kLeafVoxels, 0.0);
        double total = 0, lambda = 1, o = 1;
        for (int i = 0; i < maxOct; ++i) {
            const double w = i < int(std::floor(n)) ? 1.0
                             : i == int(std::floor(n)) ? detail::smoothStep(0.3, 0.7, n - std::floor(n))
                                                        : 0.0;
            if (w > 0) {
                double s[3][kLeafDim];
                for (int a = 0; a < 3; ++a)
                    for (int t = 0; t < kLeafDim; ++t) s[a][t] = q[a][t] * lambda;
                const WorleyPointProcess process(mParams.density, octaveSeed(i));
                detail::worleyLeafNearest(s[0], s[1], s[2], 1, mParams.metric, process, f1);
            }
            for (int v = 0; v < kLeafVoxels; ++v) {
                const double value = w > 0 ? std::clamp(1.0 - f1[v], 0.0, 1.0) : 0.0;
                sum[v] += o * (w * value + (1 - w) * mMean);
            }
            total += o;
            lambda *= 2;
            o *= mFractal.omega;
        }
        for (int v = 0; v < kLeafVoxels; ++v) out[v] = total > 0 ? sum[v] / total : mMean;
    }

    Interval bound(const Box&, double) const override { return {0.0, 1.0}; }

    double octavesUsed(double voxelSize) const override { return octaves(voxelSize); }

private:
    double octaves(double voxelSize) const
    {
        return octaveCount(voxelSize * mFrequency, mFractal.maxOctaves, mFractal.octaveBias);
    }

    uint32_t octaveSeed(int octave) const { return mParams.seed + uint32_t(octave) * 0x9E3779B9u; }

    double octaveValue(const glm::dvec3& q, int octave) const
    {
        WorleyParams p = mParams;
        p.seed = octaveSeed(octave);
        return std::clamp(1.0 - worley(q, p), 0.0, 1.0);
    }

    double evaluateAt(const glm::dvec3& q, double n) const
    {
        const int maxOct = std::clamp(mFractal.maxOctaves, 0, kMaxOctaveLimit);
        double sum = 0, total = 0, lambda = 1, o = 1;
        for (int i = 0; i < maxOct; ++i) {
            // Full octaves below floor(n), a smoothstep-faded one, then the clamped mean.
            const double w = i < int(std::floor(n)) ? 1.0
                             : i == int(std::floor(n)) ? detail::smoothStep(0.3, 0.7, n - std::floor(n))
                                                        : 0.0;
            const double v = w > 0 ? octaveValue(q * lambda, i) : 0.0;
            sum += o * (w * v + (1 - w) * mMean);
            total += o;
            lambda *= 2;
            o *= mFractal.omega;
        }
        return total > 0 ? sum / total : mMean;
    }

    WorleyParams mParams;
    FractalParams mFractal;
    double mFrequency;
    glm::dvec3 mOffset;
    double mMean = 0.5;
};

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
            for (int t = 0; t < kLeafDim; ++t) d[a][t] = std::fabs(leafCoordinate(leaf, a, t) - mCenter[a]) / mScale[a];
        for (int n = 0; n < kLeafVoxels; ++n) out[n] = profileOf(glm::dvec3(d[0][n >> 6], d[1][(n >> 3) & 7], d[2][n & 7]));
    }

    glm::dvec3 mCenter, mScale;
};

class SphereField final : public RadialShape {
public:
    SphereField(const glm::dvec3& c, double r, double edge)
        : RadialShape(c, glm::dvec3(1.0)), mRadius(r), mEdge(edge)
    {
    }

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
    {
    }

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
    {
    }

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
                           : h1 < mRise                  ? profile(h1)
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

// ---------------------------------------------------------------------------------------------
// Arithmetic nodes

enum class Op { Add, Sub, Mul, Min, Max };

class BinaryField final : public Field {
public:
    BinaryField(Op op, FieldPtr a, FieldPtr b) : mOp(op), mA(std::move(a)), mB(std::move(b))
    {
        if (!mA || !mB) throw ValueError("field node has a missing input");
    }

    double evaluate(const glm::dvec3& p, double h) const override
    {
        return apply(mA->evaluate(p, h), mB->evaluate(p, h));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        double b[kLeafVoxels];
        mA->evaluateLeaf(leaf, out);
        mB->evaluateLeaf(leaf, b);
        for (int i = 0; i < kLeafVoxels; ++i) out[i] = apply(out[i], b[i]);
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // With one constant operand c the node is monotone in the other, v: non-decreasing for
        // v + c, v − c, v·c (c > 0), min and max, so a threshold on the output is one on v.
        const double ca = constantValue(mA), cb = constantValue(mB);
        const bool constB = !std::isnan(cb), constA = !std::isnan(ca) && !constB;
        const double c = constB ? cb : ca;
        const bool monotone = (constA || constB) && std::isfinite(c) &&
                              (mOp == Op::Add || mOp == Op::Min || mOp == Op::Max ||
                               (mOp == Op::Mul && c > 0) || (mOp == Op::Sub && constB));
        if (!monotone) {
            evaluateLeaf(leaf, out);
            return;
        }
        const auto y = [&](double v) { return constB ? apply(v, c) : apply(c, v); };
        if (mOp == Op::Min && c <= threshold) {
            std::fill(out, out + kLeafVoxels, c);  // min(v, c) ≤ c: nothing exceeds threshold
            return;
        }
        if (mOp == Op::Max && c > threshold) {
            evaluateLeaf(leaf, out);  // every value is above threshold
            return;
        }
        const double guess = mOp == Op::Add ? threshold - c
                             : mOp == Op::Sub ? threshold + c
                             : mOp == Op::Mul ? threshold / c
                                              : threshold;
        const double t = inverseThreshold(y, guess, threshold);
        if (std::isnan(t)) {
            evaluateLeaf(leaf, out);
            return;
        }
        const FieldPtr& v = constB ? mA : mB;
        v->evaluateLeafAbove(leaf, t, out);
        for (int i = 0; i < kLeafVoxels; ++i) out[i] = y(out[i]);
    }

    Interval bound(const Box& box, double h) const override
    {
        const Interval a = mA->bound(box, h), b = mB->bound(box, h);
        switch (mOp) {
        case Op::Add: return a + b;
        case Op::Sub: return a - b;
        case Op::Mul: return a * b;
        case Op::Min: return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
        case Op::Max: return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
        }
        return unbounded();
    }

    double octavesUsed(double h) const override
    {
        return std::max(mA->octavesUsed(h), mB->octavesUsed(h));
    }

private:
    double apply(double a, double b) const
    {
        switch (mOp) {
        case Op::Add: return a + b;
        case Op::Sub: return a - b;
        case Op::Mul: return a * b;
        case Op::Min: return std::min(a, b);
        case Op::Max: return std::max(a, b);
        }
        return 0.0;
    }

    Op mOp;
    FieldPtr mA, mB;
};

class RemapField final : public Field {
public:
    RemapField(FieldPtr v, FieldPtr a, FieldPtr b, FieldPtr c, FieldPtr d)
        : mIn{std::move(v), std::move(a), std::move(b), std::move(c), std::move(d)}
    {
        for (const auto& f : mIn)
            if (!f) throw ValueError("remap has a missing input");
    }

    static double remap(double v, double a, double b, double c, double d)
    {
        const double range = b - a;
        return range == 0.0 ? c : c + (v - a) * (d - c) / range;
    }

    double evaluate(const glm::dvec3& p, double h) const override
    {
        return remap(mIn[0]->evaluate(p, h), mIn[1]->evaluate(p, h), mIn[2]->evaluate(p, h),
                     mIn[3]->evaluate(p, h), mIn[4]->evaluate(p, h));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        double a[kLeafVoxels], b[kLeafVoxels], c[kLeafVoxels], d[kLeafVoxels];
        mIn[0]->evaluateLeaf(leaf, out);
        mIn[1]->evaluateLeaf(leaf, a);
        mIn[2]->evaluateLeaf(leaf, b);
        mIn[3]->evaluateLeaf(leaf, c);
        mIn[4]->evaluateLeaf(leaf, d);
        detail::leafKernels().remapArrays(out, a, b, c, d);  // remap() per voxel, vectorised
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // Constant a, b, c, d (affineField): non-decreasing in v when (d − c) and (b − a) have
        // the same sign, so the threshold moves to v.
        const double a = constantValue(mIn[1]), b = constantValue(mIn[2]);
        const double c = constantValue(mIn[3]), d = constantValue(mIn[4]);
        const bool constant = !std::isnan(a) && !std::isnan(b) && !std::isnan(c) && !std::isnan(d);
        if (!constant || !((d - c > 0 && b - a > 0) || (d - c < 0 && b - a < 0))) {
            evaluateLeaf(leaf, out);
            return;
        }
        const auto y = [&](double v) { return remap(v, a, b, c, d); };
        const double t = inverseThreshold(y, a + (threshold - c) * (b - a) / (d - c), threshold);
        if (std::isnan(t)) {
            evaluateLeaf(leaf, out);
            return;
        }
        mIn[0]->evaluateLeafAbove(leaf, t, out);
        detail::leafKernels().remapConstant(out, a, b, c, d);  // y() per voxel, vectorised
    }

    Interval bound(const Box& box, double h) const override
    {
        Interval in[5];
        for (int i = 0; i < 5; ++i) in[i] = mIn[i]->bound(box, h);
        const Interval range = in[2] - in[1];
        Interval r = in[3] + (in[0] - in[1]) * (in[4] - in[3]) / range;
        // A zero range returns c; include it when the range can vanish.
        if (range.lo <= 0.0 && range.hi >= 0.0) r = {std::min(r.lo, in[3].lo), std::max(r.hi, in[3].hi)};
        return r;
    }

    double octavesUsed(double h) const override
    {
        double m = -1;
        for (const auto& f : mIn) m = std::max(m, f->octavesUsed(h));
        return m;
    }

private:
    FieldPtr mIn[5];
};

class ClampField final : public Field {
public:
    ClampField(FieldPtr v, double lo, double hi) : mV(std::move(v)), mLo(lo), mHi(hi)
    {
        if (!mV) throw ValueError("clamp has a missing input");
        if (!(lo <= hi)) throw ValueError("clamp needs lo <= hi");
    }
    double evaluate(const glm::dvec3& p, double h) const override { return apply(mV->evaluate(p, h)); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mV->evaluateLeaf(leaf, out);
        detail::leafKernels().clampValues(out, mLo, mHi);  // apply() per voxel, vectorised
    }
    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        if (mLo > threshold) {
            evaluateLeaf(leaf, out);  // every value is above threshold
            return;
        }
        if (mHi <= threshold) {
            std::fill(out, out + kLeafVoxels, mLo);  // no value is above threshold
            return;
        }
        // Non-decreasing: above threshold exactly where the input is.
        mV->evaluateLeafAbove(leaf, threshold, out);
        detail::leafKernels().clampValues(out, mLo, mHi);
    }
    Interval bound(const Box& box, double h) const override
    {
        const Interval v = mV->bound(box, h);
        return {apply(v.lo), apply(v.hi)};
    }
    double octavesUsed(double h) const override { return mV->octavesUsed(h); }

private:
    double apply(double v) const { return v < mLo ? mLo : v > mHi ? mHi : std::isnan(v) ? mLo : v; }

    FieldPtr mV;
    double mLo, mHi;
};

class CachedField final : public Field {
public:
    explicit CachedField(FieldPtr f) : mF(std::move(f))
    {
        if (!mF) throw ValueError("cached field has a missing input");
    }
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        // One slot per thread, shared by every cached field: the readers of a leaf ask for it one
        // after another. The input is evaluated into out first and the slot filled after, so a
        // cached field inside this one (which takes the slot over) cannot mix its values in.
        struct Slot {
            uint64_t id = 0;
            glm::dvec3 origin{0.0};
            double voxelSize = 0;
            double values[kLeafVoxels];
        };
        thread_local Slot slot;
        if (slot.id == mId && slot.origin == leaf.origin && slot.voxelSize == leaf.voxelSize) {
            std::copy(slot.values, slot.values + kLeafVoxels, out);
            return;
        }
        slot.id = 0;  // invalid until filled (the input may throw)
        mF->evaluateLeaf(leaf, out);
        std::copy(out, out + kLeafVoxels, slot.values);
        slot.id = mId;
        slot.origin = leaf.origin;
        slot.voxelSize = leaf.voxelSize;
    }
    Interval bound(const Box& box, double h) const override { return mF->bound(box, h); }
    double octavesUsed(double h) const override { return mF->octavesUsed(h); }

private:
    static uint64_t nextId()
    {
        static std::atomic<uint64_t> counter{0};
        return ++counter;
    }

    FieldPtr mF;
    uint64_t mId = nextId();
};

class MarbleColorField final : public VectorField {
public:
    MarbleColorField(const MarbleParams& params, double frequency, Precision precision)
        : mParams(params), mFrequency(frequency), mPrecision(precision)
    {
    }
    glm::dvec3 evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        const glm::dvec3 q = p * mFrequency, fp(voxelSize * mFrequency, 0.0, 0.0);
        return mPrecision == Precision::Double ? marble<double>(q, fp, glm::dvec3(0.0), mParams)
                                               : marble<float>(q, fp, glm::dvec3(0.0), mParams);
    }

private:
    MarbleParams mParams;
    double mFrequency;
    Precision mPrecision;
};

}  // namespace

void Field::evaluateLeaf(const LeafPoints& leaf, double* out) const
{
    for (int i = 0; i < kLeafVoxels; ++i) out[i] = evaluate(leaf.point(i), leaf.voxelSize);
}

void Field::evaluateLeafAbove(const LeafPoints& leaf, double, double* out) const
{
    evaluateLeaf(leaf, out);
}

void VectorField::evaluateLeaf(const LeafPoints& leaf, glm::dvec3* out) const
{
    for (int i = 0; i < kLeafVoxels; ++i) out[i] = evaluate(leaf.point(i), leaf.voxelSize);
}

FieldPtr constantField(double value) { return std::make_shared<ConstantField>(value); }

FieldPtr coordinateField(int axis) { return std::make_shared<CoordinateField>(axis); }

FieldPtr noiseField(const NoiseSpec& spec, double frequency, const glm::dvec3& offset,
                    Precision precision)
{
    return std::make_shared<NoiseField>(spec, frequency, offset, precision);
}

FieldPtr worleyField(const WorleyParams& params, double frequency, const glm::dvec3& offset)
{
    return std::make_shared<WorleyField>(params, frequency, offset);
}

FieldPtr worleyFbmField(const WorleyParams& params, const FractalParams& fractal, double frequency,
                        const glm::dvec3& offset)
{
    return std::make_shared<WorleyFbmField>(params, fractal, frequency, offset);
}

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

FieldPtr addField(FieldPtr a, FieldPtr b) { return std::make_shared<BinaryField>(Op::Add, a, b); }
FieldPtr subField(FieldPtr a, FieldPtr b) { return std::make_shared<BinaryField>(Op::Sub, a, b); }
FieldPtr mulField(FieldPtr a, FieldPtr b) { return std::make_shared<BinaryField>(Op::Mul, a, b); }
FieldPtr minField(FieldPtr a, FieldPtr b) { return std::make_shared<BinaryField>(Op::Min, a, b); }
FieldPtr maxField(FieldPtr a, FieldPtr b) { return std::make_shared<BinaryField>(Op::Max, a, b); }

FieldPtr unionField(const std::vector<FieldPtr>& fields)
{
    if (fields.empty()) throw ValueError("union of no fields");
    FieldPtr u = fields.front();
    for (size_t i = 1; i < fields.size(); ++i) u = maxField(u, fields[i]);
    return u;
}

FieldPtr remapField(FieldPtr v, FieldPtr a, FieldPtr b, FieldPtr c, FieldPtr d)
{
    return std::make_shared<RemapField>(v, a, b, c, d);
}

FieldPtr clampField(FieldPtr v, double lo, double hi)
{
    return std::make_shared<ClampField>(v, lo, hi);
}

FieldPtr cachedField(FieldPtr field) { return std::make_shared<CachedField>(std::move(field)); }

FieldPtr affineField(FieldPtr v, double scale, double shift)
{
    return remapField(v, constantField(0.0), constantField(1.0), constantField(shift),
                      constantField(shift + scale));
}

VectorFieldPtr marbleColorField(const MarbleParams& params, double frequency, Precision precision)
{
    return std::make_shared<MarbleColorField>(params, frequency, precision);
}

}  // namespace vdbnoise
