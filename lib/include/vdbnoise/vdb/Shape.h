#pragma once

/// @file Shape.h
/// @brief Shapes from files: a mesh (.obj, .ply, .stl, .gltf/.glb, ...) or a .vdb level set or
///        fog volume becomes a narrow-band level set, and a level set becomes a shape mask Field
///        with interval bounds, so a cloud can fill an artist's own shape.
///
/// **Axis convention.** World coordinates are the file's own coordinates with Z up: a torus
/// modelled at (2, 0, 1) gives a shape at (2, 0, 1). Files exported Y-up (glTF always, most .obj
/// exporters by default) are turned Z-up with UpAxis::Y: (x, y, z)_file → (x, −z, y), a rotation
/// by +90° about x (no mirroring). A .vdb grid keeps its transform (it already places the grid in
/// the world); with UpAxis::Y the same rotation is appended to it.
///
/// **Inside and outside** of a mesh come from OpenVDB's meshToSignedDistanceField, whose sign is
/// a flood fill of the outside through the narrow band: everything the mesh encloses is inside,
/// so overlapping or self-intersecting closed parts give their union. A mesh with holes (an edge
/// used by an odd number of triangles after welding equal positions) is refused, as is one that
/// encloses no volume: never a silently empty or full shape.
///
/// Assimp is used only inside Shape.cc (a private dependency).

#include "vdbnoise/field/Field.h"

#include <openvdb/openvdb.h>

#include <string>

namespace vdbnoise {

/// Which file axis points up; the world is Z-up.
enum class UpAxis {
    Z,  ///< the file is Z-up: world = file coordinates
    Y,  ///< the file is Y-up: world (x, y, z) = file (x, −z, y)
};

/// How a shape file becomes a level set.
struct ShapeOptions {
    /// Voxels along the longest side of the shape's bounding box (meshes and fog volumes; a .vdb
    /// level set keeps its own voxels). In [1, 16384].
    int resolution = 128;
    /// Up axis of the file (see the file comment).
    UpAxis up = UpAxis::Z;
    /// Half-width of the narrow band on each side of the surface, in voxels, in [1, 1000].
    double bandWidth = 3.0;
    /// Least half-width of the band in world units (0: none). A mask with a soft edge needs the
    /// band deeper than edge + 4 voxels; pass that here to save levelSetShapeField a rebuild.
    double interiorWidth = 0.0;
    /// .vdb files: the grid to use. Empty: the first level set, else a float grid named
    /// "density", else the first float fog volume.
    std::string gridName;
};

/// A shape ready for the sampler.
struct Shape {
    /// Signed distance in world units (negative inside), a narrow-band level set.
    openvdb::FloatGrid::Ptr levelSet;
    /// World box of the shape's interior: the mesh's bounding box, or the box of the voxels
    /// inside the surface. The sampler's domain covers it (`--res` along its longest side).
    openvdb::BBoxd worldBox;
    /// What was read, for messages and metadata ("mesh: 1200 triangles", "level set 'ls'").
    std::string description;
};

/// Reads a shape file (see the file comment). Throws openvdb::IoError for a file that is missing,
/// empty, unreadable or of an unsupported format, and ValueError, naming the problem, for bad
/// options, a mesh without faces, with holes or enclosing no volume, a .vdb without a level set
/// or fog grid, a grid name not present, or a grid of another type.
Shape loadShape(const std::string& path, const ShapeOptions& options = {});

/// loadShape(path, options).levelSet.
openvdb::FloatGrid::Ptr loadShapeLevelSet(const std::string& path,
                                          const ShapeOptions& options = {});

/// World box of the voxels at or inside the surface of a level set (their extents); empty when
/// nothing is inside.
openvdb::BBoxd shapeWorldBox(const openvdb::FloatGrid& levelSet);

/// A shape mask from a level set: 1 deeper than edge inside the surface, falling smoothly to 0 at
/// the surface (1 − smoothstep over sdf ∈ [−edge, 0], like sphereField), 0 outside. The SDF is
/// sampled trilinearly (tools::BoxSampler). bound() is conservative: where a box and its
/// trilinear support hold no band voxel, it lies wholly on one side (0 or 1); otherwise
/// |Δsdf| ≤ |Δx| + |Δy| + |Δz| (+ one voxel of margin) from the box centre. When the band is
/// shallower than edge + 4 voxels it is rebuilt deeper (tools::levelSetRebuild), so the
/// interior beyond the band is exactly 1 (the band stays symmetric: stored values are the
/// distance clamped to ±background). The grid must have uniform voxels. edge ≥ 0 (world).
FieldPtr levelSetShapeField(openvdb::FloatGrid::ConstPtr levelSet, double edge);

}  // namespace vdbnoise
