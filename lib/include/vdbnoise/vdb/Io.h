#pragma once

/// @file Io.h
/// @brief Writing .vdb files: atomic writes (temporary file + rename) with the compression and
///        half-float options renderers expect, and the metadata every grid carries. Reading
///        that turns corrupt input into an error is in VdbFile.h.
///
/// @code
/// vdbnoise::WriteOptions options;                   // Blosc, full floats
/// options.compression = vdbnoise::Compression::Zip;
/// vdbnoise::writeVdb("noise.vdb", {grid}, options);  // temporary file, then rename
/// @endcode

#include "vdbnoise/vdb/Settings.h"

#include <openvdb/openvdb.h>

#include <string>

namespace vdbnoise {

/// Metadata names the library writes on every grid it makes.
namespace meta {
inline constexpr const char* kGenerator = "vdbnoise_generator";    ///< "vdbnoise <version>"
inline constexpr const char* kSeed = "vdbnoise_seed";              ///< int64 seed
inline constexpr const char* kParameters = "vdbnoise_parameters";  ///< resolved scene, JSON
inline constexpr const char* kOctaves = "vdbnoise_octaves";        ///< octave count used, double
inline constexpr const char* kStats = "vdbnoise_stats";            ///< sampler statistics, JSON
inline constexpr const char* kMaxSpeed = "vdbnoise_max_speed";     ///< curl: |v| at density 1
}  // namespace meta

/// Throws openvdb::IoError unless a file can be created in path's directory (checked before any
/// long computation, so an unwritable output fails at once).
void checkWritable(const std::string& path);

/// Writes grids to path atomically: into a temporary file in the same directory, renamed over
/// path only when complete, so no partial file is ever visible. Throws openvdb::IoError, naming
/// the cause, when any byte cannot be written (full disk, file size limit); the temporary file is
/// removed. Deterministic: the header's UUID, which OpenVDB draws at random, is replaced by a
/// 128-bit hash of every other byte of the file (a version-8 UUID), so the same grids and options
/// give the same file, byte for byte. A file size limit (ulimit -f) is reported as an error only
/// when the process ignores SIGXFSZ (the CLI does); otherwise the kernel stops the process.
///
/// The grids are never modified: with options.halfFloat, shallow copies (metadata copied, trees
/// and transforms shared) are written with the half-float flag set.
void writeVdb(const std::string& path, const openvdb::GridCPtrVec& grids,
              const WriteOptions& options = {}, const openvdb::MetaMap& fileMetadata = {});

/// Attaches the library's metadata to a grid: meta::kGenerator ("vdbnoise <version>"), kSeed,
/// kOctaves (stats.octaves), kStats (stats.toJson()) and, unless parameters is empty,
/// kParameters (the resolved scene as JSON, see sceneToJson in scene/Scene.h).
void stampMetadata(openvdb::GridBase& grid, int64_t seed, const SamplerStats& stats,
                   const std::string& parameters = {});

}  // namespace vdbnoise
