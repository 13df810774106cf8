// A level set's signed distance as a Field in unit coordinates (LevelSetDistance.h).

#include "scene/LevelSetDistance.h"

#include "vdbnoise/Errors.h"

#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <cmath>

namespace vdbnoise::recipe {

namespace {

class LevelSetDistanceField final : public Field {
public:
    LevelSetDistanceField(openvdb::FloatGrid::ConstPtr grid, const glm::dvec3& origin, double size)
        : mGrid(std::move(grid)), mOrigin(origin), mSize(size)
    {
        if (!mGrid) throw ValueError("shape distance: no level set");
        if (!mGrid->hasUniformVoxels())
            throw ValueError("shape distance: the level set's voxels must be cubes");
        if (!(size > 0 && std::isfinite(size)))
            throw ValueError("shape distance: size must be > 0");
        mLimit = std::fabs(double(mGrid->background())) / mSize;
        // One voxel diagonal, in unit lengths.
        mMargin = std::sqrt(3.0) * mGrid->voxelSize()[0] / mSize;
    }

    double evaluate(const glm::dvec3& p, double) const override
    {
        auto accessor = mGrid->getConstAccessor();
        return sample(accessor, p);
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        auto accessor = mGrid->getConstAccessor();
        int n = 0;
        for (int i = 0; i < kLeafDim; ++i)
            for (int j = 0; j < kLeafDim; ++j)
                for (int k = 0; k < kLeafDim; ++k, ++n) {
                    out[n] = sample(accessor, leaf.origin + leaf.voxelSize * glm::dvec3(i, j, k));
                }
    }

    Interval bound(const Box& box, double) const override
    {
        const glm::dvec3 c = 0.5 * (box.min + box.max), h = 0.5 * (box.max - box.min);
        auto accessor = mGrid->getConstAccessor();
        const double centre = sample(accessor, c);
        const double reach =
            std::sqrt(3.0) * std::sqrt(h.x * h.x + h.y * h.y + h.z * h.z) + mMargin;
        return {std::max(centre - reach, -mLimit), std::min(centre + reach, mLimit)};
    }

private:
    template <typename Accessor>
    double sample(const Accessor& accessor, const glm::dvec3& p) const
    {
        const glm::dvec3 w = mOrigin + mSize * p;
        const openvdb::Vec3d index = mGrid->worldToIndex(openvdb::Vec3d(w.x, w.y, w.z));
        return double(openvdb::tools::BoxSampler::sample(accessor, index)) / mSize;
    }

    openvdb::FloatGrid::ConstPtr mGrid;
    glm::dvec3 mOrigin;
    double mSize, mLimit = 0, mMargin = 0;
};

}  // namespace

FieldPtr levelSetDistanceField(openvdb::FloatGrid::ConstPtr levelSet, const glm::dvec3& origin,
                               double size)
{
    return std::make_shared<LevelSetDistanceField>(std::move(levelSet), origin, size);
}

}  // namespace vdbnoise::recipe
