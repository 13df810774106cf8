// Noise nodes: pbrt noises and textures (lib/include/vdbnoise/field/Field.h); Worley and Worley
// FBm are in WorleyFields.cc.

#include "vdbnoise/field/Field.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/noise/Gradient.h"

#include "field/FieldMath.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

namespace vdbnoise {

namespace {

using namespace fieldmath;

/// Throws ValueError unless spec is valid and frequency finite and > 0 (noiseField's checks).
void validateNoiseField(const NoiseSpec& spec, double frequency)
{
    validate(spec);
    if (!(std::isfinite(frequency) && frequency > 0)) {
        throw ValueError("noise frequency must be finite and > 0, got " +
                         std::to_string(frequency));
    }
}

/// The noises of NoiseSpec other than Worley (noiseField gives Worley to WorleyField), with the
/// octave bias resolved for grids.
class NoiseField final : public Field {
public:
    NoiseField(const NoiseSpec& spec, double frequency, const glm::dvec3& offset,
               Precision precision)
        : mSpec(spec), mFrequency(frequency), mOffset(offset), mPrecision(precision)
    {
        validateNoiseField(spec, frequency);
        mSpec.fractal.octaveBias = resolvedOctaveBias(spec, /*inGrid=*/true);
    }

    double evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        if (usesGridKernel()) {
            // The float grid kernel for one voxel (detail/LeafKernels.h): evaluateLeaf's bits.
            return detail::evaluateFractalPlan(plan(voxelSize), p * mFrequency + mOffset);
        }
        const glm::dvec3 q = p * mFrequency + mOffset;
        if (mSpec.type == NoiseType::Marble) {
            // A scalar marble is its spline parameter t (the colour is marbleColorField's).
            const MarbleParams m{mSpec.scale, mSpec.variation, mSpec.fractal};
            return mPrecision == Precision::Double
                       ? marbleParameter<double>(q, footprint(voxelSize), glm::dvec3(0.0), m)
                       : marbleParameter<float>(q, footprint(voxelSize), glm::dvec3(0.0), m);
        }
        double out[3];
        vdbnoise::evaluate(mSpec, q, footprint(voxelSize), glm::dvec3(0.0), mPrecision, out);
        return out[0];
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        if (usesGridKernel()) {
            double q[3][kLeafDim];
            leafNoiseCoordinates(leaf, mFrequency, mOffset, q);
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
        leafNoiseCoordinates(leaf, mFrequency, mOffset, q);
        detail::evaluateFractalPlanLeaf(plan(leaf.voxelSize), q[0], q[1], q[2], out, threshold);
    }

    int evaluateLeafPacked(const LeafPoints& leaf, float cutoff, float* buffer,
                           uint64_t* mask) const override
    {
        // A single noise writes its floats straight into the buffer.
        if (usesGridKernel()) {
            double q[3][kLeafDim];
            leafNoiseCoordinates(leaf, mFrequency, mOffset, q);
            const int kept = detail::evaluateFractalPlanLeafPacked(plan(leaf.voxelSize), q[0], q[1],
                                                                   q[2], cutoff, buffer, mask);
            if (kept >= 0) return kept;
        }
        return Field::evaluateLeafPacked(leaf, cutoff, buffer, mask);
    }

    Interval bound(const Box& box, double voxelSize) const override
    {
        const Interval range = rangeBound(voxelSize);
        return usesGridKernel() ? slopeBound(box, voxelSize, range) : range;
    }

    double octavesUsed(double voxelSize) const override
    {
        if (singleNoise()) return 1.0;
        return octaveCount(footprint(voxelSize), glm::dvec3(0.0), mSpec.fractal);
    }

    /// A few arithmetic nodes per Perlin octave.
    double cost() const override
    {
        return 2.0 + 3.0 * (singleNoise() ? 1.0 : double(mSpec.fractal.maxOctaves));
    }

private:
    /// Perlin and the dots: one noise, no octaves.
    bool singleNoise() const
    {
        return mSpec.type == NoiseType::Perlin || mSpec.type == NoiseType::Dots ||
               mSpec.type == NoiseType::Dots3D;
    }

    /// The noise's range, whatever the box.
    Interval rangeBound(double voxelSize) const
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

    /// Over a small box the grid kernel's coarse terms stay near their values at the centre c:
    /// term i's noise N(λ_i·(q + shift_i)), q = p·frequency + offset, moves from its value at c
    /// by at most λ_i·min(kPerlinAxisSlope·‖h‖₁, Σ_a |∂_a N|·h_a + R·λ_i), h the box's half
    /// extents in q, ∂N at c, and R = (kPerlinAxisCurvature·Σ h_a² + kPerlinCrossCurvature·
    /// Σ_{a≠b} h_a·h_b)/2 Taylor's remainder (and |N| by no more than N). The leading terms
    /// that move by less than kPerlinBound (half their range) are bounded around their values
    /// at the centre, weighted as the sum weights them; every later term by its own range (|N| ≤
    /// kPerlinBound, whatever its value at the centre), the constants exactly. The centre values
    /// are double Perlin's, each within 1e-5 of the float kernel's (the stress tests), and the
    /// float sums round: the margin covers that. The centre is evaluated only when some term is
    /// coarse for the box.
    Interval slopeBound(const Box& box, double voxelSize, const Interval& range) const
    {
        const detail::FractalPlan& p = plan(voxelSize);
        const glm::dvec3 half = 0.5 * (box.max - box.min) * mFrequency;
        if (!std::isfinite(half.x + half.y + half.z)) return range;
        const glm::dvec3 q = 0.5 * (box.min + box.max) * mFrequency + mOffset;
        // The kernel's coordinates are rounded (p·frequency + offset, then + shift and × λ, and
        // the centre's alike): each lies within a few units of 2^-53 of the magnitudes of the
        // box's point, offset and shift, in q, of where exact arithmetic puts it. The extents
        // grow by that (2^-48 of them) for each term.
        const glm::dvec3 magnitude =
            glm::max(glm::abs(box.min), glm::abs(box.max)) * mFrequency + glm::abs(mOffset);
        double v = 0, reach = 0;
        int coarse = 0;
        for (; coarse < p.termCount; ++coarse) {
            const detail::OctaveTerm& t = p.terms[coarse];
            const glm::dvec3 shift(t.shift[0], t.shift[1], t.shift[2]);
            const glm::dvec3 h = half + 0x1p-48 * (magnitude + glm::abs(shift));
            const double l1 = h.x + h.y + h.z, squares = h.x * h.x + h.y * h.y + h.z * h.z;
            const double remainder = 0.5 * (kPerlinAxisCurvature * squares +
                                            kPerlinCrossCurvature * (l1 * l1 - squares));
            const double lipschitz = kPerlinAxisSlope * t.lambda * l1;
            if (!(lipschitz < kPerlinBound) && !(t.lambda * t.lambda * remainder < kPerlinBound))
                break;  // fine whatever its slope at the centre
            const glm::dvec3 at = t.lambda * (q + shift);
            const auto n = perlinWithGradient<double>(
                at, glm::ivec3(t.lattice[0], t.lattice[1], t.lattice[2]));
            const glm::dvec3 g = glm::abs(n.gradient);
            const double taylor =
                t.lambda * (g.x * h.x + g.y * h.y + g.z * h.z) + t.lambda * t.lambda * remainder;
            const double moves = std::min(lipschitz, taylor);
            if (!(moves < kPerlinBound)) break;
            const double w = t.weight;  // 1 for a Store (Perlin alone)
            switch (t.op) {
                case detail::OctaveOp::Store:
                case detail::OctaveOp::Add: v += w * n.value; break;
                case detail::OctaveOp::AddAbs: v += w * std::fabs(n.value); break;
                case detail::OctaveOp::AddLerpAbs:
                    v += w * (double(t.c) + double(t.t) * std::fabs(n.value));
                    break;
            }
            reach += detail::termScale(t) * moves;
        }
        // The fine terms' ranges and the constants, added to the coarse terms' interval.
        double fineLo = 0, fineHi = 0;
        for (int i = coarse; i < p.termCount; ++i) {
            double lo = 0, hi = 0;
            detail::termRange(p.terms[i], lo, hi);
            fineLo += lo;
            fineHi += hi;
        }
        for (int i = 0; i < p.constantCount; ++i) {
            fineLo += double(p.constants[i]);
            fineHi += double(p.constants[i]);
        }
        const double margin = reach + 1e-4 * (p.amplitude + 1.0);
        return {std::max(range.lo, v - margin + fineLo), std::min(range.hi, v + margin + fineHi)};
    }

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
    uint64_t mId = nextFieldId();
};

class MarbleColorField final : public VectorField {
public:
    MarbleColorField(const MarbleParams& params, double frequency, Precision precision)
        : mParams(params), mFrequency(frequency), mPrecision(precision)
    {}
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

FieldPtr noiseField(const NoiseSpec& spec, double frequency, const glm::dvec3& offset,
                    Precision precision)
{
    if (spec.type == NoiseType::Worley) {
        // The leaf-coherent search, worley() at every voxel (exact in double at any precision).
        validateNoiseField(spec, frequency);
        return worleyField(spec.worley, frequency, offset);
    }
    return std::make_shared<NoiseField>(spec, frequency, offset, precision);
}

VectorFieldPtr marbleColorField(const MarbleParams& params, double frequency, Precision precision)
{
    return std::make_shared<MarbleColorField>(params, frequency, precision);
}

}  // namespace vdbnoise
