#pragma once

// Values at the centres of the sampler's leaves, a block at a time (private to lib/src/field).
//
// The sampler classifies the 16³ leaves of a 128³ node one after another, and a node's bound at
// a leaf may be its value at the leaf's centre plus a reach (Worley FBm's octaves). The centres of
// the 8³ leaves of a 64³-voxel block are a leaf-shaped lattice, which a leaf kernel evaluates at
// once for far less than 512 point searches; the values are the point search's bits (the kernel
// equals its point path), so no bound changes. (The same for the Perlin kernels' centre values
// was measured and dropped: no gain on the default cloud.)

#include "vdbnoise/field/Field.h"

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace vdbnoise::fieldmath {

/// A box that is exactly one leaf of its lattice (Box::lattice): the index of its first voxel
/// per axis, a multiple of the leaf size.
struct LatticeLeaf {
    const VoxelLattice* lattice = nullptr;
    int64_t first[3] = {0, 0, 0};

    /// The leaf's box as the sampler computes it.
    Box box() const
    {
        Box b;
        for (int a = 0; a < 3; ++a) {
            b.min[a] = lattice->centre(first[a], a);
            b.max[a] = lattice->centre(first[a] + kLeafDim - 1, a);
        }
        b.lattice = lattice;
        return b;
    }
};

/// The leaf of the lattice box names whose first voxel is nearest box.min, when that voxel is a
/// leaf's first (false without a lattice, or far off it). Whether the box is that leaf, or near
/// enough to it, is the caller's to check.
inline bool nearestLatticeLeaf(const Box& box, LatticeLeaf& leaf)
{
    const VoxelLattice* l = box.lattice;
    if (!l || !(l->voxelSize > 0)) return false;
    for (int a = 0; a < 3; ++a) {
        const double i = std::nearbyint((box.min[a] - l->origin[a]) / l->voxelSize - 0.5);
        if (!(std::fabs(i) < 0x1p52)) return false;
        leaf.first[a] = int64_t(i);
        if ((leaf.first[a] & (kLeafDim - 1)) != 0) return false;
    }
    leaf.lattice = l;
    return true;
}

/// The value of (field, tag) at a lattice leaf's centre from the calling thread's blocks:
/// fill(block, values) computes all 512 of the leaves of the 64³-voxel block whose first leaf is
/// `block` (indices of its first voxel), values[64·x + 8·y + z] for the leaf at block + 8·(x, y,
/// z), when the thread does not hold them. Direct-mapped by field, tag (below 16) and the block's
/// place among the 2³ blocks of a 128³ node: a node's blocks never evict one another.
template <typename Fill>
double leafCentreValue(uint64_t field, int tag, const LatticeLeaf& leaf, Fill&& fill)
{
    constexpr int64_t kBlock = kLeafDim * kLeafDim;  // voxels per block side
    int64_t block[3];
    int t[3];
    for (int a = 0; a < 3; ++a) {
        const int64_t f = leaf.first[a];
        const int64_t b = f >= 0 ? f / kBlock : -((-f + kBlock - 1) / kBlock);
        block[a] = b * kBlock;
        t[a] = int((f - block[a]) / kLeafDim);
    }
    struct Entry {
        uint64_t field = 0;
        int tag = -1;
        glm::dvec3 origin{0.0};
        double voxelSize = 0;
        int64_t block[3] = {0, 0, 0};
        double value[kLeafVoxels];
    };
    constexpr int kFields = 4, kTags = 16;
    thread_local std::vector<std::unique_ptr<Entry>> cache(kFields * kTags * 8);
    const size_t slot = (size_t(field % kFields) * kTags + size_t(tag % kTags)) * 8 +
                        size_t(((block[0] / kBlock) & 1) * 4 + ((block[1] / kBlock) & 1) * 2 +
                               ((block[2] / kBlock) & 1));
    if (!cache[slot]) cache[slot] = std::make_unique<Entry>();
    Entry& e = *cache[slot];
    const VoxelLattice& l = *leaf.lattice;
    if (!(e.field == field && e.tag == tag && e.origin == l.origin && e.voxelSize == l.voxelSize &&
          e.block[0] == block[0] && e.block[1] == block[1] && e.block[2] == block[2])) {
        e.field = 0;  // holds nothing until it is filled
        fill(block, e.value);
        e.field = field;
        e.tag = tag;
        e.origin = l.origin;
        e.voxelSize = l.voxelSize;
        for (int a = 0; a < 3; ++a) e.block[a] = block[a];
    }
    return e.value[kLeafDim * kLeafDim * t[0] + kLeafDim * t[1] + t[2]];
}

/// The lattice leaves (u, u, u), u = 0..7, of the block whose first voxel is block: their boxes
/// give every per-axis coordinate of the block's 512 leaves (the arithmetic is axis by axis).
inline Box diagonalLeafBox(const VoxelLattice& lattice, const int64_t block[3], int u)
{
    LatticeLeaf leaf{&lattice, {}};
    for (int a = 0; a < 3; ++a) leaf.first[a] = block[a] + int64_t(u) * kLeafDim;
    return leaf.box();
}

}  // namespace vdbnoise::fieldmath
