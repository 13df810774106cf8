#pragma once

/// @file Settings.h
/// @brief Light settings and result types shared by the VDB layer and its users (the CLI, scenes)
///        without pulling in OpenVDB's headers: file compression, write options, sampler
///        statistics, and a forward declaration of OpenVDB's interrupter.

#include <openvdb/version.h>

#include <cstdint>
#include <string>

namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
namespace util {
struct NullInterrupter;
}
}  // namespace OPENVDB_VERSION_NAME
}  // namespace openvdb

namespace vdbnoise {

/// Compression of the voxel data in a written file.
enum class Compression { None, Blosc, Zip };

/// Parses "none", "blosc" or "zip"; throws ValueError otherwise.
Compression parseCompression(const std::string& name);

/// The name used on the command line for a compression.
const char* compressionName(Compression compression);

/// How grids are written.
struct WriteOptions {
    /// Codec for the voxel buffers (Blosc is what Houdini and Blender write by default).
    Compression compression = Compression::Blosc;
    /// Store float grids as 16-bit half floats (values are rounded; half the size).
    bool halfFloat = false;
};

/// What the sampler did, for --stats and metadata.
struct SamplerStats {
    uint64_t voxelsInDomain = 0;   ///< voxels of the domain box
    uint64_t voxelsEvaluated = 0;  ///< voxels whose field value was computed
    uint64_t voxelsActive = 0;     ///< active voxels in the grid (tiles counted by volume)
    uint64_t leavesEvaluated = 0;  ///< leaves evaluated in batch
    uint64_t leavesSkipped = 0;    ///< leaf-sized regions left empty because of bounds
    uint64_t leavesUniform = 0;    ///< leaves evaluated, all active with one value: tiles
    uint64_t tiles = 0;            ///< constant regions written as tiles by their bounds
    uint64_t memoryEstimate = 0;   ///< bytes estimated before allocation
    double octaves = -1;           ///< largest octave count used (−1: no fractal)
    double seconds = 0;            ///< wall time of sampling

    /// The statistics as a JSON object (for metadata and --stats).
    std::string toJson() const;
};

/// True when path names a NanoVDB output (it ends in ".nvdb", in any case: ".NVDB" too).
bool isNvdbPath(const std::string& path);

}  // namespace vdbnoise
