#pragma once

/// @file Bricks.h
/// @brief A volume split into N bricks for a farm (docs/FARM.md): each brick is a list of 128³
///        blocks (OpenVDB's lower internal nodes), so no two bricks share a leaf or a tile, and
///        the blocks are shared out by estimated work, not volume. Sampling brick K gives exactly
///        the voxels of the whole grid inside its blocks; Merge.h joins the brick files again.
///
/// The work estimate, per block (clipped to the domain), from the field's interval bounds: 0
/// when the block's bound is at or below the cutoff or one value (a tile), else the voxels of
/// its 32³ sub-boxes (64 per block) whose bound is neither. Blocks are taken in index order (x,
/// then y, then z) and cut into N consecutive runs minimising the largest run's work (exact, by
/// bisection), so bricks are slabs of neighbouring blocks. Bounds are deterministic, so every
/// machine computes the same partition. The estimate costs about 1/64 of the sampler's own
/// classification of the leaves.
///
/// @code
/// vdbnoise::Brick brick = vdbnoise::brickFromEnvironment();    // Slurm array task K of N
/// vdbnoise::BrickPartition part = vdbnoise::partitionBricks(*density, settings, brick.count);
/// vdbnoise::checkMemoryEstimate(part.memoryEstimate(brick.index), settings);
/// openvdb::FloatGrid::Ptr grid =
///     vdbnoise::sampleField(*density, vdbnoise::brickSettings(settings, part, brick.index));
/// grid->insertMeta(vdbnoise::meta::kBrick, openvdb::StringMetadata(vdbnoise::brickName(brick)));
/// @endcode

#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vdbnoise {

namespace meta {
inline constexpr const char* kBrick = "vdbnoise_brick";  ///< "K/N": brick K of N (0 ≤ K < N)
}  // namespace meta

/// Brick index of count (0 ≤ index < count).
struct Brick {
    int index = 0;
    int count = 1;
};

/// Parses "K/N" (decimal integers, 0 ≤ K < N, N ≤ 1000000); throws ValueError naming the input
/// otherwise ("4/4", "0/0", "-1/3", "a/b", "3").
Brick parseBrick(const std::string& text);

/// "K/N".
std::string brickName(const Brick& brick);

/// The brick of a Slurm array task: K = SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN (0 when
/// unset), N = SLURM_ARRAY_TASK_COUNT. Throws ValueError naming the missing or bad variable.
Brick brickFromEnvironment();

/// A partition of a domain's 128³ blocks into bricks.
struct BrickPartition {
    /// Origins of every 128³ block overlapping the domain, in index order (x, y, z).
    std::vector<openvdb::Coord> blockOrigins;
    /// Estimated work of each block (voxels to evaluate).
    std::vector<uint64_t> blockWork;
    /// Estimated memory of each block's nodes and leaves, bytes (an upper bound).
    std::vector<uint64_t> blockMemory;
    /// Brick k has blocks [first[k], first[k + 1]); first.size() == count + 1.
    std::vector<size_t> first;

    /// Number of bricks.
    int count() const { return int(first.size()) - 1; }
    /// Origins of the blocks of brick k.
    std::vector<openvdb::Coord> blocks(int k) const;
    /// Estimated work of brick k.
    uint64_t work(int k) const;
    /// Estimated memory of brick k, bytes (its blocks plus its 4096³ nodes).
    uint64_t memoryEstimate(int k) const;
    /// Largest brick work over the mean (1 is perfect balance; 0 when there is no work).
    double imbalance() const;
};

/// Splits the settings' domain into count bricks by estimated work (see the file comment).
/// Throws ValueError for bad settings or count < 1. Ignores settings.blocks.
BrickPartition partitionBricks(const Field& field, const SamplerSettings& settings, int count);

/// settings restricted to brick k of partition (SamplerSettings::blocks).
SamplerSettings brickSettings(const SamplerSettings& settings, const BrickPartition& partition,
                              int k);

}  // namespace vdbnoise
