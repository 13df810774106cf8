#pragma once

/// @file Merge.h
/// @brief Joins the brick files of one scene (Bricks.h) into one file, voxel for voxel the grid a
///        single process makes: the parts are read one at a time (VdbFile.h, crash-safe) and
///        their trees merged by stealing nodes (no copy), so memory peaks at about the merged
///        volume plus one brick; the result is pruned (tiles a brick had to split join again) and
///        written atomically (Io.h).
///
/// @code
/// vdbnoise::mergeBricks({"part0.vdb", "part1.vdb"}, "cloud.vdb");
/// @endcode

#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/Settings.h"

#include <optional>
#include <string>
#include <vector>

namespace vdbnoise {

/// Merges the bricks at paths (any order) into output. Every part must be vdbnoise output with
/// the same scene (meta::kParameters), generator and grids (names, types, transforms), carry
/// meta::kBrick "K/N" with one N, and together hold each K of 0..N−1 exactly once. The merged
/// grids keep the parts' metadata but meta::kBrick and meta::kStats (per brick). Throws
/// ValueError for parts that do not belong together (naming the files and what differs, or the
/// missing bricks), openvdb::IoError for a file that cannot be read or an output that cannot be
/// written; on any error no output file is left (nor a partial one). An output ending in ".nvdb"
/// is written as NanoVDB (Nano.h, with `nano`, by default the nano type of the parts' scene,
/// float when it has none; `options` then do not apply), like a .nvdb output of the
/// single-process run. The merged .vdb's stored scene records `options` (half, compression).
void mergeBricks(const std::vector<std::string>& paths, const std::string& output,
                 const WriteOptions& options = {},
                 const std::optional<NanoOptions>& nano = std::nullopt);

}  // namespace vdbnoise
