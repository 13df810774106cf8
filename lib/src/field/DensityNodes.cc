// The density-shaping nodes: clamp, erosion and the per-leaf cache (field/Field.h).

#include "vdbnoise/field/Field.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"

#include "field/FieldMath.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vdbnoise {

namespace {

using namespace fieldmath;

/// Erosion of a density: v for v ≤ 0 (as 0) and v ≥ 1, max(0, (v − a)/(1 − a)) in between (0 for
/// a ≥ 1). Continuous in v at 1, non-decreasing in v and non-increasing in a.
class ErodeField final : public Field {
public:
    ErodeField(FieldPtr v, FieldPtr a) : mV(std::move(v)), mA(std::move(a))
    {
        if (!mV || !mA) throw ValueError("erode has a missing input");
    }

    /// Whether v needs the erosion amount at all.
    static bool partial(double v) { return v > 0.0 && v < 1.0; }

    static double erode(double v, double a)
    {
        if (!partial(v)) return v >= 1.0 ? v : 0.0;
        if (!(a < 1.0)) return 0.0;
        return std::max(0.0, (v - a) / (1.0 - a));
    }

    double evaluate(const glm::dvec3& p, double h) const override
    {
        const double v = mV->evaluate(p, h);
        return erode(v, partial(v) ? mA->evaluate(p, h) : 0.0);
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mV->evaluateLeaf(leaf, out);
        finish(leaf, LeafMask::all(), out);
    }

    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        mV->evaluateLeafMasked(leaf, mask, out);
        finish(leaf, mask, out);
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // For a ≥ 0, erode(v, a) ≤ max(v, 0): a value above threshold ≥ 0 needs v above it, and
        // a v at or below threshold erodes to at most threshold. So v is only needed above
        // threshold (the amount's bound over all space says whether a can be negative: cheap,
        // as noises bound a box that large by their range without evaluating).
        if (!(threshold >= 0.0) || !(mA->bound(kEverywhere, leaf.voxelSize).lo >= 0.0)) {
            evaluateLeaf(leaf, out);
            return;
        }
        mV->evaluateLeafAbove(leaf, threshold, out);
        finish(leaf, LeafMask::all(), out, threshold);
    }

    double cost() const override { return mV->cost() + mA->cost() + 1.0; }

    Interval bound(const Box& box, double h) const override { return boundIn(box, h, unbounded()); }

    /// Erosion only lowers a density (for amounts ≥ 0; else care is not passed on): below a
    /// care.lo ≥ 0 the density's bound need not be any tighter.
    Interval boundIn(const Box& box, double h, const Interval& care) const override
    {
        const bool lowers =
            care.lo >= 0.0 && !caresAll(care) && mA->bound(kEverywhere, h).lo >= 0.0;
        const Interval v = mV->boundIn(box, h, lowers ? Interval{care.lo, kInf} : unbounded());
        if (!partial(v.lo) && !partial(v.hi) && (v.hi <= 0.0 || v.lo >= 1.0)) {
            return {erode(v.lo, 0.0), erode(v.hi, 0.0)};
        }
        const Interval a = mA->bound(box, h);
        return {erode(v.lo, a.hi), erode(v.hi, a.lo)};
    }

    double octavesUsed(double h) const override
    {
        return std::max(mV->octavesUsed(h), mA->octavesUsed(h));
    }

private:
    /// out = erode(v, a) for the values v in out at the voxels of mask, a evaluated only at those
    /// whose v is partial (the others do not read it) and above threshold (a caller keeping only
    /// values above it: a v at or below it erodes to at most it, as max(v, 0) does): erode(v, 0)
    /// = max(v, 0) (NaN as 0) over the leaf, branch-free, then erode(v, a) at the voxels that
    /// read a; erode's bits everywhere else.
    void finish(const LeafPoints& leaf, const LeafMask& mask, double* out,
                double threshold = -kInf) const
    {
        LeafMask need;
        detail::leafKernels().partialMask(out, need.words);  // partial(v)
        for (int w = 0; w < kLeafVoxels / 64; ++w) {
            need.words[w] &= mask.words[w];
            if (threshold > 0.0) {
                for (uint64_t bits = need.words[w]; bits != 0; bits &= bits - 1) {
                    const int b = __builtin_ctzll(bits);
                    if (!(out[64 * w + b] > threshold)) need.words[w] &= ~(uint64_t(1) << b);
                }
            }
        }
        const bool any = !need.none();
        double a[kLeafVoxels];
        if (any) mA->evaluateLeafMasked(leaf, need, a);
        for (int n = 0; n < kLeafVoxels; ++n) out[n] = 0.0 < out[n] ? out[n] : 0.0;
        if (!any) return;
        for (int w = 0; w < kLeafVoxels / 64; ++w) {
            for (uint64_t bits = need.words[w]; bits != 0; bits &= bits - 1) {
                const int n = 64 * w + __builtin_ctzll(bits);
                out[n] = erode(out[n], a[n]);
            }
        }
    }

    FieldPtr mV, mA;
};

class ClampField final : public Field {
public:
    ClampField(FieldPtr v, double lo, double hi) : mV(std::move(v)), mLo(lo), mHi(hi)
    {
        if (!mV) throw ValueError("clamp has a missing input");
        if (!(lo <= hi)) throw ValueError("clamp needs lo <= hi");
    }
    double evaluate(const glm::dvec3& p, double h) const override
    {
        return apply(mV->evaluate(p, h));
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }
    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        mV->evaluateLeafMasked(leaf, mask, out);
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
        // Non-decreasing: above threshold exactly where the input is, and every input at or
        // above hi clamps to hi: the input's band is (threshold, hi). An input that would read
        // only its lower end gets the threshold alone, without the band's 512 pairs.
        if (!mV->usesBands()) {
            mV->evaluateLeafAbove(leaf, threshold, out);
            detail::leafKernels().clampValues(out, mLo, mHi);
            return;
        }
        within(leaf, LeafBand::uniform(threshold, above(mHi)), out);
    }
    void evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const override
    {
        if (mHi < threshold) {
            evaluateLeaf(leaf, out);  // every value is below threshold
            return;
        }
        if (mLo >= threshold) {
            std::fill(out, out + kLeafVoxels, mLo);  // no value is below threshold
            return;
        }
        // Below threshold exactly where the input is; an input at or above it clamps to at least
        // min(threshold, hi) = threshold. (A band (lo, threshold) would also settle inputs below
        // lo, but an input without bands of its own would read only the band's lower end, which
        // tells it nothing.)
        mV->evaluateLeafBelow(leaf, threshold, out);
        detail::leafKernels().clampValues(out, mLo, mHi);
    }
    /// The input's band is the node's within [lo, hi]: values past lo or hi clamp to it (the
    /// ends a step beyond lo and hi, so that an input of −0 at a lo of +0 keeps its sign). Where
    /// that leaves nothing between (the whole band beyond lo or hi), the clamped value lies
    /// beyond the band's end whatever the input, and the input is asked for [lo, hi].
    void evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band,
                            double* out) const override
    {
        const double lo0 = below(mLo), hi0 = above(mHi);
        LeafBand inner;
        for (int n = 0; n < kLeafVoxels; ++n) {
            const double lo = band.lo[n] < lo0 ? lo0 : band.lo[n];
            const double hi = band.hi[n] > hi0 ? hi0 : band.hi[n];
            const bool empty = lo >= hi;
            inner.lo[n] = empty ? lo0 : lo;
            inner.hi[n] = empty ? hi0 : hi;
        }
        within(leaf, inner, out);
    }
    double cost() const override { return mV->cost() + 1.0; }
    bool usesBands() const override { return mV->usesBands(); }
    Interval bound(const Box& box, double h) const override { return boundIn(box, h, unbounded()); }
    /// Values past lo or hi all clamp to it: the input's care is care within [lo, hi].
    Interval boundIn(const Box& box, double h, const Interval& care) const override
    {
        const Interval inputCare =
            caresAll(care) ? care : Interval{std::max(mLo, care.lo), std::min(mHi, care.hi)};
        const Interval v = mV->boundIn(box, h, inputCare);
        return {apply(v.lo), apply(v.hi)};
    }
    double octavesUsed(double h) const override { return mV->octavesUsed(h); }

private:
    double apply(double v) const { return v < mLo ? mLo : v > mHi ? mHi : std::isnan(v) ? mLo : v; }

    /// The next double below and above x (x itself at −inf and +inf).
    static double below(double x) { return std::nextafter(x, -kInf); }
    static double above(double x) { return std::nextafter(x, kInf); }

    void within(const LeafPoints& leaf, const LeafBand& band, double* out) const
    {
        mV->evaluateLeafWithin(leaf, band, out);
        detail::leafKernels().clampValues(out, mLo, mHi);
    }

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
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }
    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        // One slot per thread, shared by every cached field: the readers of a leaf ask for it one
        // after another. The input is evaluated into out first and the slot filled after, so a
        // cached field inside this one (which takes the slot over) cannot mix its values in. The
        // slot holds the voxels it was filled for: a reader asking for those or fewer (the
        // erosion's two reads of its detail, over the same partial voxels) shares them.
        struct Slot {
            uint64_t id = 0;
            glm::dvec3 origin{0.0};
            double voxelSize = 0;
            LeafMask mask;
            double values[kLeafVoxels];
        };
        thread_local Slot slot;
        if (slot.id == mId && slot.origin == leaf.origin && slot.voxelSize == leaf.voxelSize &&
            slot.mask.contains(mask)) {
            std::copy(slot.values, slot.values + kLeafVoxels, out);
            return;
        }
        slot.id = 0;  // invalid until filled (the input may throw)
        mF->evaluateLeafMasked(leaf, mask, out);
        std::copy(out, out + kLeafVoxels, slot.values);
        slot.id = mId;
        slot.origin = leaf.origin;
        slot.voxelSize = leaf.voxelSize;
        slot.mask = mask;
    }
    Interval bound(const Box& box, double h) const override { return mF->bound(box, h); }
    Interval boundIn(const Box& box, double h, const Interval& care) const override
    {
        return mF->boundIn(box, h, care);
    }
    double octavesUsed(double h) const override { return mF->octavesUsed(h); }
    double cost() const override { return mF->cost(); }

private:
    FieldPtr mF;
    uint64_t mId = nextFieldId();
};

}  // namespace

FieldPtr erodeField(FieldPtr v, FieldPtr a)
{
    return std::make_shared<ErodeField>(v, a);
}

FieldPtr clampField(FieldPtr v, double lo, double hi)
{
    return std::make_shared<ClampField>(v, lo, hi);
}

FieldPtr cachedField(FieldPtr field)
{
    return std::make_shared<CachedField>(std::move(field));
}

}  // namespace vdbnoise
