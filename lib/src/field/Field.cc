// Constants, coordinates and the arithmetic nodes (binary, remap); the base class defaults are in
// FieldBase.cc, clamp, erosion and the cache in DensityNodes.cc.

#include "vdbnoise/field/Field.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"

#include "field/FieldMath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vdbnoise {

namespace {

using namespace fieldmath;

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
    double cost() const override { return 0.0; }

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
        double c[kLeafDim];
        for (int t = 0; t < kLeafDim; ++t) c[t] = leafCoordinate(leaf, mAxis, t);
        // Voxel n = 64i + 8j + k takes c[i], c[j] or c[k]: whole rows of 8 at a time.
        for (int r = 0; r < kLeafVoxels / kLeafDim; ++r)
            for (int k = 0; k < kLeafDim; ++k)
                out[kLeafDim * r + k] = mAxis == 2 ? c[k] : c[mAxis == 0 ? r >> 3 : r & 7];
    }
    Interval bound(const Box& box, double) const override
    {
        return {box.min[mAxis], box.max[mAxis]};
    }

private:
    int mAxis;
};

// ---------------------------------------------------------------------------------------------
// Arithmetic nodes

enum class Op { Add, Sub, Mul, Min, Max };

class BinaryField final : public Field {
public:
    BinaryField(Op op, FieldPtr a, FieldPtr b) : mOp(op), mA(std::move(a)), mB(std::move(b))
    {
        if (!mA || !mB) throw ValueError("field node has a missing input");
        mAFirst = mA->cost() <= mB->cost();
        mCost = mA->cost() + mB->cost() + 1.0;
        mConstA = constantValue(mA);
        mConstB = constantValue(mB);
        // A min or max keeps its operands in order, those of a left-deep chain of the same op
        // (a union of spheres) all at once.
        if (mOp == Op::Min || mOp == Op::Max) {
            const auto* left = dynamic_cast<const BinaryField*>(mA.get());
            mChain = left && left->mOp == mOp ? left->mChain : std::vector<FieldPtr>{mA};
            mChain.push_back(mB);
        }
    }

    double evaluate(const glm::dvec3& p, double h) const override
    {
        return apply(mA->evaluate(p, h), mB->evaluate(p, h));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }

    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        // min and max evaluate only the operands that can be the result (evaluateChainMasked).
        if (!mChain.empty()) {
            evaluateChainMasked(leaf, mask, out);
            return;
        }
        double b[kLeafVoxels];
        mA->evaluateLeafMasked(leaf, mask, out);
        mB->evaluateLeafMasked(leaf, mask, b);
        applyLeaf(out, b);
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // With one constant operand c the node is monotone in the other, v: non-decreasing for
        // v + c, v − c, v·c (c > 0), min and max, so a threshold on the output is one on v.
        const double ca = mConstA, cb = mConstB;
        const bool constB = !std::isnan(cb), constA = !std::isnan(ca) && !constB;
        const double c = constB ? cb : ca;
        const bool monotone = (constA || constB) && std::isfinite(c) &&
                              (mOp == Op::Add || mOp == Op::Min || mOp == Op::Max ||
                               (mOp == Op::Mul && c > 0) || (mOp == Op::Sub && constB));
        if (!monotone) {
            // A sum of two fields: the band (threshold, +inf), mapped through the cheaper one.
            if (mOp == Op::Add && !constA && !constB) {
                evaluateLeafWithin(leaf, LeafBand::uniform(threshold, kInf), out);
            } else {
                evaluateLeaf(leaf, out);
            }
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
        const double guess = mOp == Op::Add   ? threshold - c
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
        applyConstantLeaf(out, c, constB);
    }

    void evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const override
    {
        // A sum maps the band (−inf, threshold) through its cheaper operand; max(a, b) < t
        // exactly where both are, so both get the band.
        if (mOp == Op::Add || mOp == Op::Max) {
            evaluateLeafWithin(leaf, LeafBand::uniform(-kInf, threshold), out);
            return;
        }
        Field::evaluateLeafBelow(leaf, threshold, out);
    }

    /// A sum or a product by a non-negative cheaper operand x gives the dearer one, y, the band
    /// mapped back through x voxel by voxel (bandOfSum, bandOfProduct: an end at which any y at
    /// or beyond it gives, rounded, a node value at or beyond the node's end); min and max pass
    /// the band to both (min and max of values on the same side of an end stay on it).
    void evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band,
                            double* out) const override
    {
        if (cost() <= kExactCost) {
            evaluateLeaf(leaf, out);
            return;
        }
        if (mOp == Op::Min || mOp == Op::Max) {
            double b2[kLeafVoxels];
            mA->evaluateLeafWithin(leaf, band, out);
            mB->evaluateLeafWithin(leaf, band, b2);
            applyLeaf(out, b2);
            return;
        }
        if (mOp != Op::Add && mOp != Op::Mul) {
            Field::evaluateLeafWithin(leaf, band, out);
            return;
        }
        const FieldPtr& x = mAFirst ? mA : mB;
        const FieldPtr& y = mAFirst ? mB : mA;
        double xs[kLeafVoxels];
        x->evaluateLeaf(leaf, xs);
        LeafBand inner;
        const auto map =
            mOp == Op::Add ? detail::leafKernels().bandOfSum : detail::leafKernels().bandOfProduct;
        map(band.lo, band.hi, xs, inner.lo, inner.hi);
        y->evaluateLeafWithin(leaf, inner, out);
        applyLeaf(out, xs);  // IEEE + and × commute: evaluateLeaf's bits wherever y is exact
    }

    double cost() const override { return mCost; }

    /// Min and max hand the band to both operands, a sum and a product to the dearer one.
    bool usesBands() const override
    {
        if (cost() <= kExactCost) return false;
        if (mOp == Op::Min || mOp == Op::Max) return mA->usesBands() || mB->usesBands();
        if (mOp != Op::Add && mOp != Op::Mul) return false;
        return (mAFirst ? mB : mA)->usesBands();
    }

    Interval bound(const Box& box, double h) const override
    {
        return combine(mA->bound(box, h), mB->bound(box, h));
    }

    /// A sum bounds its cheaper operand first against the dearer one's range over all space, and
    /// the dearer one over the box only when that leaves the sum inside care; min and max pass
    /// care to both operands.
    Interval boundIn(const Box& box, double h, const Interval& care) const override
    {
        if (caresAll(care)) return bound(box, h);
        switch (mOp) {
            case Op::Add: {
                const FieldPtr& x = mAFirst ? mA : mB;
                const FieldPtr& y = mAFirst ? mB : mA;
                const Interval range = y->bound(kEverywhere, h);
                const Interval xb = x->boundIn(box, h, shiftCare(care, range));
                const Interval rough = xb + range;
                if (outside(rough, care)) return rough;
                return xb + y->boundIn(box, h, shiftCare(care, xb));
            }
            case Op::Min:
            case Op::Max: return combine(mA->boundIn(box, h, care), mB->boundIn(box, h, care));
            default: return bound(box, h);
        }
    }

    double octavesUsed(double h) const override
    {
        return std::max(mA->octavesUsed(h), mB->octavesUsed(h));
    }

private:
    /// The node's bound from its operands' bounds a and b.
    Interval combine(const Interval& a, const Interval& b) const
    {
        switch (mOp) {
            case Op::Add: return a + b;
            case Op::Sub: return a - b;
            case Op::Mul: return a * b;
            case Op::Min: return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
            case Op::Max: return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
        }
        return unbounded();
    }

    /// The min (max) of the chain's operands over the leaf: an operand whose bound lies strictly
    /// above the least high (below the greatest low) is above (below) that operand at every
    /// voxel, so never the result, and is not evaluated (a union of spheres evaluates the
    /// nearest); the others fold in the chain's order, as the nested nodes do (std::min and
    /// std::max keep the first of equal values, and a dropped operand equals none of them).
    /// Each bound is taken once, not once per nested node.
    void evaluateChainMasked(const LeafPoints& leaf, const LeafMask& mask, double* out) const
    {
        const Box box = leafBox(leaf);
        const bool isMin = mOp == Op::Min;
        Interval few[32];
        std::vector<Interval> many(mChain.size() > 32 ? mChain.size() : 0);
        Interval* bounds = many.empty() ? few : many.data();
        double edge = isMin ? kInf : -kInf;
        bool bounded = true;
        for (size_t i = 0; i < mChain.size(); ++i) {
            bounds[i] = mChain[i]->bound(box, leaf.voxelSize);
            edge = isMin ? std::min(edge, bounds[i].hi) : std::max(edge, bounds[i].lo);
            bounded = bounded && !std::isnan(bounds[i].lo) && !std::isnan(bounds[i].hi);
        }
        // An operand that may be NaN keeps every operand: std::min(NaN, x) is NaN but
        // std::min(x, NaN) is x, so the fold needs the operands before it.
        if (!bounded) edge = isMin ? kInf : -kInf;
        bool first = true;
        double b[kLeafVoxels];
        for (size_t i = 0; i < mChain.size(); ++i) {
            if (isMin ? bounds[i].lo > edge : bounds[i].hi < edge) continue;
            mChain[i]->evaluateLeafMasked(leaf, mask, first ? out : b);
            if (!first) applyLeaf(out, b);
            first = false;
        }
    }

    /// out[i] = apply(out[i], b[i]) for every voxel, the operation chosen once for the leaf (so
    /// that the loop vectorises).
    void applyLeaf(double* __restrict out, const double* __restrict b) const
    {
        switch (mOp) {
            case Op::Add: mapLeaf(out, b, [](double x, double y) { return x + y; }); return;
            case Op::Sub: mapLeaf(out, b, [](double x, double y) { return x - y; }); return;
            case Op::Mul: mapLeaf(out, b, [](double x, double y) { return x * y; }); return;
            case Op::Min:
                mapLeaf(out, b, [](double x, double y) { return std::min(x, y); });
                return;
            case Op::Max:
                mapLeaf(out, b, [](double x, double y) { return std::max(x, y); });
                return;
        }
    }

    /// out[i] = apply(out[i], c) (constB) or apply(c, out[i]), the operation chosen once.
    void applyConstantLeaf(double* out, double c, bool constB) const
    {
        double cs[kLeafVoxels];
        std::fill(cs, cs + kLeafVoxels, c);
        if (constB) {
            applyLeaf(out, cs);
        } else {
            applyLeaf(cs, out);
            std::copy(cs, cs + kLeafVoxels, out);
        }
    }

    template <typename F>
    static void mapLeaf(double* __restrict out, const double* __restrict b, F f)
    {
        for (int i = 0; i < kLeafVoxels; ++i) out[i] = f(out[i], b[i]);
    }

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
    std::vector<FieldPtr> mChain;  ///< min/max: its operands, a left-deep chain's all, in order
    bool mAFirst = true;           ///< a is the cheaper operand (a band's sum evaluates it exactly)
    double mCost;                  ///< cost(), of inputs that never change
    double mConstA, mConstB;       ///< the operands' values when constant fields, else NaN
};

class RemapField final : public Field {
public:
    RemapField(FieldPtr v, FieldPtr a, FieldPtr b, FieldPtr c, FieldPtr d)
        : mIn{std::move(v), std::move(a), std::move(b), std::move(c), std::move(d)}
    {
        for (const auto& f : mIn)
            if (!f) throw ValueError("remap has a missing input");
        for (int i = 0; i < 4; ++i) mConst[i] = constantValue(mIn[i + 1]);
        mCost = 1.0;
        for (const auto& f : mIn) mCost += f->cost();
        mConstant = !std::isnan(mConst[0]) && !std::isnan(mConst[1]) && !std::isnan(mConst[2]) &&
                    !std::isnan(mConst[3]);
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
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }

    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        mIn[0]->evaluateLeafMasked(leaf, mask, out);
        if (mConstant) {  // affineField: the same expression with scalar operands
            detail::leafKernels().remapConstant(out, mConst[0], mConst[1], mConst[2], mConst[3]);
            return;
        }
        double a[kLeafVoxels], b[kLeafVoxels], c[kLeafVoxels], d[kLeafVoxels];
        mIn[1]->evaluateLeafMasked(leaf, mask, a);
        mIn[2]->evaluateLeafMasked(leaf, mask, b);
        mIn[3]->evaluateLeafMasked(leaf, mask, c);
        mIn[4]->evaluateLeafMasked(leaf, mask, d);
        detail::leafKernels().remapArrays(out, a, b, c, d);  // remap() per voxel, vectorised
    }

    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        evaluateBeyond(leaf, threshold, /*above=*/true, out);
    }

    void evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const override
    {
        evaluateBeyond(leaf, threshold, /*above=*/false, out);
    }

    /// An affine map (affineField) gives its input the band mapped back (bandOfRemap, the ends
    /// swapped where the map decreases); any other remap the default.
    void evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band,
                            double* out) const override
    {
        if (cost() <= kExactCost) {
            evaluateLeaf(leaf, out);
            return;
        }
        if (!mapsBands()) {
            Field::evaluateLeafWithin(leaf, band, out);
            return;
        }
        const double a = mConst[0], b = mConst[1], c = mConst[2], d = mConst[3];
        LeafBand inner;
        detail::leafKernels().bandOfRemap(band.lo, band.hi, a, b, c, d, inner.lo, inner.hi);
        mIn[0]->evaluateLeafWithin(leaf, inner, out);
        detail::leafKernels().remapConstant(out, a, b, c, d);
    }

    double cost() const override { return mCost; }

    bool usesBands() const override
    {
        return cost() > kExactCost && mapsBands() && mIn[0]->usesBands();
    }

    /// Only an affine map (a = 0, b = 1: the division by the range is exact) whose scale is far
    /// from the subnormals and from overflow maps a band back within the kernel's slack.
    bool mapsBands() const
    {
        const double a = mConst[0], b = mConst[1], c = mConst[2], d = mConst[3];
        const double scale = std::fabs(d - c);
        return mConstant && a == 0.0 && b == 1.0 && std::isfinite(c) && scale >= 0x1p-500 &&
               scale <= 0x1p500;
    }

    /// Constant a, b, c, d (affineField): y(v) = remap(v, a, b, c, d) is monotone in v, so a
    /// threshold on y is one on v: on the same side when y increases, on the other when it
    /// decreases (−v, a cloud's inside from its distance). t is a v at which y has reached the
    /// threshold's far side, so every v the input may return beyond t maps beyond threshold too.
    void evaluateBeyond(const LeafPoints& leaf, double threshold, bool above, double* out) const
    {
        const double a = mConst[0], b = mConst[1], c = mConst[2], d = mConst[3];
        const bool increasing = d - c > 0 && b - a > 0, decreasing = (d - c) * (b - a) < 0;
        if (!mConstant || !(increasing || decreasing)) {
            evaluateLeaf(leaf, out);
            return;
        }
        const auto y = [&](double v) { return remap(v, a, b, c, d); };
        const double guess = a + (threshold - c) * (b - a) / (d - c);
        // Above: inputs on the input's "not kept" side must map to at most threshold; below: to
        // at least threshold. Increasing y keeps the side; decreasing y swaps it.
        const bool childAbove = above == increasing;
        const auto accept = [&](double v) { return above ? v <= threshold : v >= threshold; };
        const double t = seekThreshold(y, guess, accept, /*up=*/!childAbove);
        if (std::isnan(t)) {
            evaluateLeaf(leaf, out);
            return;
        }
        if (childAbove) {
            mIn[0]->evaluateLeafAbove(leaf, t, out);
        } else {
            mIn[0]->evaluateLeafBelow(leaf, t, out);
        }
        detail::leafKernels().remapConstant(out, a, b, c, d);  // y() per voxel, vectorised
    }

    Interval bound(const Box& box, double h) const override { return boundIn(box, h, unbounded()); }

    /// A constant monotone map passes care on to its input, mapped back (and swapped when it
    /// decreases).
    Interval boundIn(const Box& box, double h, const Interval& care) const override
    {
        Interval in[5];
        Interval inputCare = unbounded();
        const double a = mConst[0], b = mConst[1], c = mConst[2], d = mConst[3];
        if (mConstant && !caresAll(care) && (b - a) * (d - c) != 0.0) {
            const auto back = [&](double y) { return a + (y - c) * (b - a) / (d - c); };
            const double u = back(care.lo), v = back(care.hi);
            inputCare = sanitize({std::min(u, v), std::max(u, v)});
        }
        in[0] = mIn[0]->boundIn(box, h, inputCare);
        for (int i = 1; i < 5; ++i) in[i] = mIn[i]->bound(box, h);
        const Interval range = in[2] - in[1];
        Interval r = in[3] + (in[0] - in[1]) * (in[4] - in[3]) / range;
        // A zero range returns c; include it when the range can vanish.
        if (range.lo <= 0.0 && range.hi >= 0.0)
            r = {std::min(r.lo, in[3].lo), std::max(r.hi, in[3].hi)};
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
    double mConst[4];  ///< a, b, c, d when constant fields, else NaN
    bool mConstant;    ///< all four constant (affineField)
    double mCost;      ///< cost(), of inputs that never change
};

}  // namespace

FieldPtr constantField(double value)
{
    return std::make_shared<ConstantField>(value);
}

FieldPtr coordinateField(int axis)
{
    return std::make_shared<CoordinateField>(axis);
}

FieldPtr addField(FieldPtr a, FieldPtr b)
{
    return std::make_shared<BinaryField>(Op::Add, a, b);
}
FieldPtr subField(FieldPtr a, FieldPtr b)
{
    return std::make_shared<BinaryField>(Op::Sub, a, b);
}
FieldPtr mulField(FieldPtr a, FieldPtr b)
{
    return std::make_shared<BinaryField>(Op::Mul, a, b);
}
FieldPtr minField(FieldPtr a, FieldPtr b)
{
    return std::make_shared<BinaryField>(Op::Min, a, b);
}
FieldPtr maxField(FieldPtr a, FieldPtr b)
{
    return std::make_shared<BinaryField>(Op::Max, a, b);
}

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

FieldPtr affineField(FieldPtr v, double scale, double shift)
{
    return remapField(v, constantField(0.0), constantField(1.0), constantField(shift),
                      constantField(shift + scale));
}

}  // namespace vdbnoise
