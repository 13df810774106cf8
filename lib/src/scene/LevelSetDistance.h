#pragma once

// The signed distance of a level set in a cloud's unit coordinates (private to lib/src/scene):
// the cumulus recipe displaces it like a built-in shape's distance.

#include "vdbnoise/field/Field.h"

#include <openvdb/openvdb.h>

namespace vdbnoise::recipe {

/// sdf(origin + size·p) / size: the level set's trilinear signed distance (tools::BoxSampler) at
/// the world point of unit point p, in unit lengths. Beyond the narrow band the stored values are
/// ±background, so the field is the distance clamped to ±background / size (the recipe must not
/// need it deeper). bound() is conservative: the value at the box centre ± the box's reach in
/// index space (a trilinear interpolant of Lipschitz-1 samples changes by at most one voxel per
/// voxel along each index axis: |Δ| ≤ √3·|Δp|, whatever the transform's rotation) plus one voxel
/// diagonal of margin for samples that are not exact distances, clipped to ±background / size.
/// The grid must have uniform voxels.
FieldPtr levelSetDistanceField(openvdb::FloatGrid::ConstPtr levelSet, const glm::dvec3& origin,
                               double size);

}  // namespace vdbnoise::recipe
