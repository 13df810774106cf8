#pragma once

// Test fields for bricks and merge (TestBricks), a brick writer
// with the metadata mergeBricks expects, and a digest of a grid's topology and bits (the same
// hash as tests/tools/vdb_digest).

#include "vdbnoise/field/Field.h"
#include "vdbnoise/vdb/Bricks.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <string>

namespace vdbnoise::test {

/// A field, where to sample it, and a name that stands for its scene.
struct BrickCase {
    std::string name;
    FieldPtr field;
    SamplerSettings settings;
};

inline FieldPtr fbm(double frequency)
{
    NoiseSpec spec;
    spec.type = NoiseType::FBm;
    spec.fractal.maxOctaves = 5;
    return noiseField(spec, frequency);
}

/// FBm masked by a sphere in a domain that is mostly empty and not aligned to 128 (60 blocks,
/// negative coordinates included).
inline BrickCase sparseCase()
{
    BrickCase c{"sparse sphere-masked fbm", nullptr, {}};
    c.settings.voxelSize = 1.0 / 256;
    c.settings.domain =
        openvdb::CoordBBox(openvdb::Coord(-70, -40, -20), openvdb::Coord(440, 330, 250));
    c.field = mulField(sphereField(glm::dvec3(0.9, 0.6, 0.45), 0.3, 0.1),
                       affineField(fbm(6.0), 0.5, 0.5));
    return c;
}

/// A field above the cutoff everywhere: a slab of 50 blocks, every voxel active.
inline BrickCase denseCase()
{
    BrickCase c{"dense fbm", nullptr, {}};
    c.settings.voxelSize = 1.0 / 128;
    c.settings.domain =
        openvdb::CoordBBox(openvdb::Coord(-60, -20, -3), openvdb::Coord(400, 450, 12));
    c.field = affineField(fbm(3.0), 0.2, 0.5);
    return c;
}

/// A sphere whose saturated interior is 128³ tiles and leaf tiles.
inline BrickCase sphereCase()
{
    BrickCase c{"sphere", nullptr, {}};
    c.settings.voxelSize = 1.0 / 384;
    c.settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(383));
    c.field = sphereField(glm::dvec3(0.5), 0.45, 0.01);
    return c;
}

/// A constant over a whole 4096³ node (one tile of the root) and one more layer of blocks.
inline BrickCase constantCase()
{
    BrickCase c{"constant", nullptr, {}};
    c.settings.voxelSize = 1.0 / 4096;
    c.settings.domain =
        openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(4096 + 127, 4095, 4095));
    c.field = constantField(0.5);
    return c;
}

/// Writes grid as brick `brick` of scene `scene` (the metadata vdbnoise's commands write).
inline void writeBrick(const std::string& path, openvdb::FloatGrid::Ptr grid,
                       const std::string& scene, const Brick& brick)
{
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->insertMeta(meta::kGenerator, openvdb::StringMetadata("vdbnoise test"));
    grid->insertMeta(meta::kParameters, openvdb::StringMetadata(scene));
    grid->insertMeta(meta::kBrick, openvdb::StringMetadata(brickName(brick)));
    writeVdb(path, {grid});
}

/// FNV-1a over the background, every leaf's origin, mask and buffer, then every active tile's
/// box and value, in the tree's order (tests/tools/vdb_digest).
inline uint64_t gridDigest(const openvdb::FloatGrid& grid)
{
    uint64_t h = 1469598103934665603ull;
    const auto add = [&h](const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    };
    const float background = grid.background();
    add(&background, sizeof(float));
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        add(&leaf->origin(), sizeof(openvdb::Coord));
        add(&leaf->getValueMask(), sizeof(leaf->getValueMask()));
        add(leaf->buffer().data(), leaf->SIZE * sizeof(float));
    }
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        if (!it.isTileValue()) continue;
        const openvdb::CoordBBox b = it.getBoundingBox();
        add(&b, sizeof(b));
        const float v = *it;
        add(&v, sizeof(float));
    }
    return h;
}

}  // namespace vdbnoise::test
