#pragma once

/// @file VdbFile.h
/// @brief Reading .vdb files safely and describing their grids. Every bad input (missing file,
///        directory, empty or truncated file, not a VDB, corrupt compressed data) becomes an
///        openvdb::IoError with a one-line message, never a crash: the file is first read in a
///        forked child process, so a crash inside OpenVDB or Blosc only kills the child.
///
/// Limitation of the fork: the child has only the calling thread, so do not call these functions
/// while other threads of the process are inside OpenVDB I/O or grid creation (a lock they hold
/// at the moment of the fork would never be released in the child).
///
/// @code
/// openvdb::initialize();
/// openvdb::FloatGrid::Ptr density =
///     openvdb::gridPtrCast<openvdb::FloatGrid>(vdbnoise::readVdbGrid("noise.vdb", "density"));
/// std::vector<vdbnoise::GridInfo> info = vdbnoise::inspectVdb("noise.vdb");
/// std::cout << vdbnoise::gridInfoText("noise.vdb", info);  // what `vdbnoise info` prints
/// @endcode

#include <openvdb/openvdb.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace vdbnoise {

/// Checks path the way readVdb does, without returning the grids: throws openvdb::IoError with a
/// one-line message unless the file is a VDB whose grids all read completely, and, when gridName
/// is not empty, holds a grid of that name (else the message lists the grids present). Throws
/// Cancelled when the checking child is stopped by SIGINT, SIGTERM or SIGHUP.
void validateVdb(const std::string& path, const std::string& gridName = "");

/// Reads every grid of a .vdb file, fully (no delayed loading), after validateVdb(path).
/// Throws openvdb::IoError with a one-line message on any bad input.
openvdb::GridPtrVecPtr readVdb(const std::string& path);

/// Reads one grid by name, after validateVdb(path, gridName); throws openvdb::IoError when the
/// file is bad or has no grid of that name (the message lists the grids present).
openvdb::GridBase::Ptr readVdbGrid(const std::string& path, const std::string& gridName);

/// What `vdbnoise info` reports about one grid.
struct GridInfo {
    /// The grid's name.
    std::string name;
    /// OpenVDB's value type name ("float", "vec3s", ...).
    std::string valueType;
    /// The grid class ("fog volume", "level set", "unknown", ...).
    std::string gridClass;
    /// True for Vec3 grids, whose min/max/mean are of the vector magnitude.
    bool isVector = false;
    /// Voxel size in world units per axis.
    openvdb::Vec3d voxelSize{0.0};
    /// Number of active voxels (tiles counted by the voxels they cover).
    openvdb::Index64 activeVoxelCount = 0;
    /// Number of allocated leaf nodes.
    openvdb::Index64 leafCount = 0;
    /// Number of active tiles.
    openvdb::Index64 activeTileCount = 0;
    /// Bounding box of the active voxels in index space (empty when there are none).
    openvdb::CoordBBox indexBBox;
    /// World-space box covered by those voxels (their extents, not their centres).
    openvdb::BBoxd worldBBox;
    /// Smallest active value (magnitude for vectors); unset when there are no active voxels.
    std::optional<double> minValue;
    /// Largest active value (magnitude for vectors); unset when there are no active voxels.
    std::optional<double> maxValue;
    /// Mean of the active values over voxels (magnitude for vectors); unset when empty.
    std::optional<double> meanValue;
    /// In-memory size of the grid in bytes, as GridBase::memUsage() reports it.
    openvdb::Index64 memoryBytes = 0;
    /// Metadata meta::kGenerator, when present.
    std::optional<std::string> generator;
    /// Metadata meta::kSeed, when present.
    std::optional<int64_t> seed;
    /// Metadata meta::kParameters (a JSON string), when present.
    std::optional<std::string> parametersJson;
    /// Metadata meta::kOctaves, when present.
    std::optional<double> octaves;
    /// Metadata meta::kStats (a JSON string), when present.
    std::optional<std::string> statsJson;
    /// The grid's other metadata named "vdbnoise_…" (the LOD level and voxel size, curl's
    /// maximum speed, a brick), by name without the prefix, in name order: integers, reals, and
    /// the text of any other type.
    std::vector<std::pair<std::string, std::variant<int64_t, double, std::string>>> otherMeta;
};

/// Describes one grid (statistics over its active values, serially; the grid is not modified).
GridInfo inspectGrid(const openvdb::GridBase& grid);

/// Reads path with readVdb and describes each of its grids, in file order.
std::vector<GridInfo> inspectVdb(const std::string& path);

/// The description as a JSON document {"file": path, "grids": [...]}; the metadata JSON strings
/// are embedded as JSON values when they parse, as strings otherwise.
std::string gridInfoJson(const std::string& path, const std::vector<GridInfo>& grids,
                         int indent = 2);

/// The description as human-readable text, a few lines per grid.
std::string gridInfoText(const std::string& path, const std::vector<GridInfo>& grids);

}  // namespace vdbnoise
