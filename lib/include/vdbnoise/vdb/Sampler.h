#pragma once

/// @file Sampler.h
/// @brief Samples a Field into a sparse OpenVDB FloatGrid, top-down: boxes whose bound is at or
///        below the cutoff stay background and are never allocated, boxes whose bound is one
///        value become tiles, and the rest descends to 8³ leaves evaluated in batch straight
///        into their buffers (docs/NOISE.md, Sampling into sparse grids). Threaded with TBB;
///        identical for any thread count.
///
/// @code
/// vdbnoise::SamplerSettings settings;               // default: 128³ voxels over [0, 1]³
/// settings.voxelSize = 1.0 / 64;                    // here 64³
/// settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(63));
/// vdbnoise::SamplerStats stats;
/// openvdb::FloatGrid::Ptr grid = vdbnoise::sampleField(*density, settings, &stats);
/// grid->setName("density");
/// grid->setGridClass(openvdb::GRID_FOG_VOLUME);
/// // stats.leavesSkipped leaf regions were never allocated: their bound was <= settings.cutoff.
/// @endcode

#include "vdbnoise/field/Field.h"
#include "vdbnoise/vdb/Settings.h"

#include <openvdb/openvdb.h>
#include <openvdb/util/NullInterrupter.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vdbnoise {

/// Smallest voxel size: OpenVDB refuses a linear map whose determinant is below 3e-15 (three times
/// its double tolerance; math/Maps.h), i.e. voxels under ∛3e-15 ≈ 1.442e-5 on a side; 1.5e-5
/// leaves a margin and still admits the unit cube at 65536 voxels per axis (1/65536 ≈ 1.53e-5).
inline constexpr double kMinVoxelSize = 1.5e-5;

/// Where and how a field is sampled.
struct SamplerSettings {
    /// Edge length of a voxel in world units.
    double voxelSize = 1.0 / 128;
    /// World position of the lower corner of voxel (0, 0, 0); voxel ijk has its centre at
    /// origin + (ijk + 0.5)·voxelSize.
    glm::dvec3 origin{0.0};
    /// Voxels to sample, in index space (inclusive bounds).
    openvdb::CoordBBox domain{openvdb::Coord(0), openvdb::Coord(127)};
    /// Values at or below this stay inactive background (0).
    float cutoff = 1e-4f;
    /// Use TBB threads (the result does not depend on it).
    bool threaded = true;
    /// Refuse with a ValueError when the memory estimate exceeds this many bytes
    /// (0: 80% of physical memory).
    uint64_t maxMemoryBytes = 0;
    /// Progress and cancellation (nullptr: none). Cancelling throws vdbnoise::Cancelled.
    openvdb::util::NullInterrupter* interrupter = nullptr;
    /// Sample only these 128³ blocks (origins, multiples of 128; unset: the whole domain; empty:
    /// nothing), e.g. a brick (Bricks.h). The tree is walked as for the whole domain, so every voxel inside the
    /// blocks equals the whole grid's, bit for bit; a tile larger than a block is written as
    /// 128³ tiles of the blocks, which merging and pruning join again.
    std::optional<std::vector<openvdb::Coord>> blocks;
};

/// 80% of this machine's physical memory, the default limit.
uint64_t defaultMemoryLimit();

/// Throws ValueError when estimate (bytes) exceeds the settings' limit (maxMemoryBytes, or
/// defaultMemoryLimit() when 0), naming both; for any allocation driven by the settings.
void checkMemoryEstimate(uint64_t estimate, const SamplerSettings& settings);

/// The linear transform of a grid sampled with these settings.
openvdb::math::Transform::Ptr samplerTransform(const SamplerSettings& settings);

/// Samples field into a new FloatGrid (background 0, active where the value exceeds the cutoff,
/// non-finite values written as 0). Throws ValueError for bad settings or when the memory
/// estimate exceeds the limit, Cancelled when the interrupter asks.
openvdb::FloatGrid::Ptr sampleField(const Field& field, const SamplerSettings& settings,
                                    SamplerStats* stats = nullptr);

/// Samples a vector field at the active voxels of topology (same transform), e.g. marble's
/// `color` over its `density` grid, or noise into a user's own grid.
openvdb::Vec3SGrid::Ptr sampleVectorField(const VectorField& field,
                                          const openvdb::FloatGrid& topology,
                                          const SamplerSettings& settings);

/// Samples a scalar field at the active voxels of any float grid (the user's topology);
/// values replace the grid's, inactive voxels are untouched.
void sampleIntoTopology(const Field& field, openvdb::FloatGrid& grid,
                        const SamplerSettings& settings);

}  // namespace vdbnoise
