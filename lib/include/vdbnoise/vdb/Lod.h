#pragma once

/// @file Lod.h
/// @brief Level-of-detail pyramids sampled directly: level K of a field is sampled at voxel size
///        2^K·h with the octaves that voxel can hold and its own interval bounds (so coarse
///        levels of a sparse field stay sparse), instead of filtering level 0 down as OpenVDB's
///        vdb_lod does. Grids, names, transforms and metadata follow vdb_lod (MultiResGrid), so
///        a renderer lines the levels up the same way.

#include "vdbnoise/field/Field.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <memory>
#include <string>
#include <vector>

namespace vdbnoise {

namespace meta {
inline constexpr const char* kLodLevel = "vdbnoise_lod_level";    ///< int64 level K
inline constexpr const char* kVoxelSize = "vdbnoise_voxel_size";  ///< double 2^K·h
}  // namespace meta

/// Levels first..last (inclusive) of a pyramid; level 0 is the finest.
struct LodRange {
    int first = 0;
    int last = 0;
};

/// Deepest level accepted (2^K·h must stay a double and the index range an int).
inline constexpr int kMaxLodLevel = 24;

/// Reads "A-B" or "A" (non-negative integers). Throws ValueError naming the text when it is not
/// of that form (fractional, negative, empty) or when B < A.
LodRange parseLodRange(const std::string& text);

/// Throws ValueError naming the value unless 0 ≤ first ≤ last ≤ kMaxLodLevel and level `last`
/// still has at least one voxel across the domain of level0 (2^last ≤ the domain's largest
/// extent in voxels), and its voxel size is finite.
void checkLodRange(const LodRange& range, const SamplerSettings& level0);

/// "NAME_level_K", vdb_lod's name of level K of a grid called name.
std::string lodGridName(const std::string& name, int level);

/// The sampler settings of level K: voxel size 2^K·h, the centre of voxel 0 at the centre of
/// level 0's voxel 0 (vdb_lod's transform: level 0's scaled by 2^K before its translation, so
/// coarse voxel i is centred on fine voxel 2^K·i), and the index range rounded outward so its
/// voxels cover level 0's box. Everything else (cutoff, threads, limits) as level0.
SamplerSettings lodLevelSettings(const SamplerSettings& level0, int level);

/// One sampled level.
struct LodLevel {
    int level = 0;
    openvdb::FloatGrid::Ptr grid;
    SamplerStats stats;
};

/// The progress of a pyramid's levels as one: level(k) forwards level k's percent to whole,
/// mapped into its share of the pyramid (each level a quarter of the one before, as a sparse
/// volume's work), with one start (at the first level) and one end (at the last).
class LodProgress {
public:
    LodProgress(openvdb::util::NullInterrupter* whole, const LodRange& range);
    ~LodProgress();

    /// The interrupter for level k of the range (nullptr when whole is); lives as long as this.
    openvdb::util::NullInterrupter* level(int k) const;

private:
    std::vector<std::unique_ptr<openvdb::util::NullInterrupter>> mLevels;
    int mFirst = 0;
};

/// Samples levels range.first..range.last of field directly, each with lodLevelSettings, named
/// lodGridName(name, K), with metadata kOctaves (the field's octavesUsed at the level's voxel
/// size), kLodLevel and kVoxelSize. (Not vdb_lod's "MultiResGrid_Level": vdb_lod refuses to
/// process a grid that carries it with another type.) Throws ValueError for a bad range (checked
/// before any sampling) or bad settings, Cancelled when the interrupter asks.
std::vector<LodLevel> sampleLod(const Field& field, const SamplerSettings& level0,
                                const LodRange& range, const std::string& name = "density");

}  // namespace vdbnoise
