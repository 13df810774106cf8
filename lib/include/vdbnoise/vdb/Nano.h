#pragma once

/// @file Nano.h
/// @brief NanoVDB (.nvdb) files for GPU renderers: writing every grid of a volume, and reading
///        them back safely. Only lib/src/vdb/Nano.cc includes NanoVDB's headers, so a change of
///        NanoVDB's API (OpenVDB 11 renamed OpenToNanoVDB.h to CreateNanoGrid.h) changes one file.

#include <openvdb/Grid.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vdbnoise {

/// Value encoding of the float grids of a .nvdb file. Vector grids are always written as Vec3f.
///  - Float: 32-bit floats, equal to the OpenVDB grid's values bit for bit.
///  - Fp16, Fp8, Fp4: each leaf quantised to 16, 8 or 4 bits between its smallest and largest
///    value (all 512 voxels, active or not); the error of a voxel is at most half a step,
///    (max − min) / (2 · (2^bits − 1)) ≤ (max − min) / 2^bits.
///  - FpN: each leaf takes the fewest bits (1, 2, 4, 8 or 16) whose error stays within an
///    absolute tolerance (NanoOptions::tolerance); 16 bits when even that cannot.
enum class NanoType { Float, Fp16, Fp8, Fp4, FpN };

/// "float", "fp16", "fp8", "fp4" or "fpn" to the type; throws ValueError naming the bad value
/// and listing the valid ones.
NanoType parseNanoType(const std::string& name);

/// The name parseNanoType reads.
const char* nanoTypeName(NanoType type);

/// Default absolute tolerance of NanoType::FpN (NanoVDB's own default for fog volumes).
inline constexpr float kDefaultFpnTolerance = 0.01f;

/// How writeNvdb encodes the grids.
struct NanoOptions {
    /// Encoding of float grids.
    NanoType type = NanoType::Float;
    /// Absolute error bound of NanoType::FpN (finite, > 0); ignored by the other types.
    float tolerance = kDefaultFpnTolerance;
};

/// Writes grids (FloatGrid and Vec3SGrid; any other type is a ValueError naming the grid) to a
/// .nvdb file, one NanoVDB grid each, in order, with names, transforms, statistics and a full
/// checksum (every node). Atomic like writeVdb: a temporary file in the same directory renamed
/// over path when complete, removed on any failure, so no partial file is ever visible. Throws
/// openvdb::IoError naming the cause when the file cannot be written. An FpN grid without leaf
/// nodes (only tiles) is written as Float: there is nothing to quantise.
/// OpenVDB metadata (vdbnoise_seed, ...) has no place in a NanoVDB grid and is not written.
void writeNvdb(const std::string& path, const openvdb::GridCPtrVec& grids,
               const NanoOptions& options = {});

/// What `vdbnoise info` reports about one grid of a .nvdb file, from the validated file.
struct NanoGridInfo {
    /// The grid's name.
    std::string name;
    /// Value encoding: "float", "fp16", "fp8", "fp4", "fpn" or "vec3f".
    std::string valueType;
    /// NanoVDB's grid class name ("FOG", "LS", "?", ...).
    std::string gridClass;
    /// Voxel size in world units per axis.
    openvdb::Vec3d voxelSize{0.0};
    /// Number of active voxels (tiles counted by the voxels they cover).
    uint64_t activeVoxelCount = 0;
    /// Number of leaf nodes.
    uint64_t leafCount = 0;
    /// Bounding box of the active values in index space.
    openvdb::CoordBBox indexBBox;
    /// World-space bounding box of the active values, as NanoVDB records it.
    openvdb::BBoxd worldBBox;
    /// Size of the grid's buffer in bytes (in memory and in the uncompressed file).
    uint64_t bytes = 0;
    /// The stored (and verified) 64-bit checksum.
    uint64_t checksum = 0;
};

/// True when path's file starts with the NanoVDB magic number (false when it cannot be read).
bool isNvdbFile(const std::string& path);

/// Whether a reader takes path as NanoVDB: its file starts with NanoVDB's magic number, or its
/// name ends in .nvdb (isNvdbPath) and the file does not start with OpenVDB's. A .vdb renamed
/// .nvdb reads as a .vdb and the other way round; a file that is neither gets the error of the
/// reader its name asks for.
bool readsAsNvdb(const std::string& path);

/// Validates path completely and describes its grids, in file order. Throws openvdb::IoError
/// with a one-line message unless the file is an uncompressed .nvdb of float, fp4/8/16/N or
/// vec3f grids whose structure is consistent (every node inside its buffer, node counts as
/// recorded), whose checksums match in the mode they were written (full, as writeNvdb writes
/// them; partial, nanovdb_convert's default; or none), and whose file headers agree with the
/// grids; so a truncated or corrupt file is an error, never a crash. Damage to the values a
/// partial or absent checksum leaves out cannot be seen, and neither can damage to an FpN
/// leaf's variable-length codes: NanoVDB's full checksum (32.4) hashes its fixed header only.
std::vector<NanoGridInfo> readNvdbInfo(const std::string& path);

/// Validates path like readNvdbInfo and converts each grid to OpenVDB: float and quantised grids
/// to FloatGrid (quantised values decoded), vec3f grids to Vec3SGrid, with their names, grid
/// classes and transforms; so code written for .vdb grids (slices, statistics) works unchanged.
/// Each grid carries the string metadata "nanovdb_type" (NanoGridInfo::valueType).
openvdb::GridPtrVecPtr readNvdb(const std::string& path);

}  // namespace vdbnoise
