// The Field and VectorField defaults: the batch evaluations by the point one, the one-sided
// and banded evaluations by the exact one or the loosest threshold (field/Field.h).

#include "vdbnoise/field/Field.h"

#include "vdbnoise/detail/LeafKernels.h"

#include "field/FieldMath.h"

#include <algorithm>
#include <cmath>

namespace vdbnoise {

using namespace fieldmath;

void Field::evaluateLeaf(const LeafPoints& leaf, double* out) const
{
    for (int i = 0; i < kLeafVoxels; ++i) out[i] = evaluate(leaf.point(i), leaf.voxelSize);
}

int Field::evaluateLeafPacked(const LeafPoints& leaf, float cutoff, float* buffer,
                              uint64_t* mask) const
{
    double values[kLeafVoxels];
    evaluateLeafAbove(leaf, double(cutoff), values);
    return detail::leafKernels().packLeaf(values, cutoff, buffer, mask);
}

void Field::evaluateLeafMasked(const LeafPoints& leaf, const LeafMask&, double* out) const
{
    evaluateLeaf(leaf, out);
}

Interval Field::boundIn(const Box& box, double voxelSize, const Interval&) const
{
    return bound(box, voxelSize);
}

void Field::evaluateLeafAbove(const LeafPoints& leaf, double, double* out) const
{
    evaluateLeaf(leaf, out);
}

void Field::evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const
{
    if (!boundDropsLeaf(*this, leaf, threshold, /*above=*/false, out)) evaluateLeaf(leaf, out);
}

void Field::evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band, double* out) const
{
    if (cost() <= kExactCost) {
        evaluateLeaf(leaf, out);
        return;
    }
    // Any value at or below the least lo is at or below every lo; values above it are exact.
    double ends[2];
    bool finite[2];
    detail::leafKernels().bandEnds(band.lo, band.hi, ends, finite);
    if (finite[0]) {
        evaluateLeafAbove(leaf, ends[0], out);
    } else if (finite[1]) {
        evaluateLeafBelow(leaf, ends[1], out);
    } else {
        evaluateLeaf(leaf, out);
    }
}

void VectorField::evaluateLeaf(const LeafPoints& leaf, glm::dvec3* out) const
{
    for (int i = 0; i < kLeafVoxels; ++i) out[i] = evaluate(leaf.point(i), leaf.voxelSize);
}

}  // namespace vdbnoise
