// Writing .vdb files: the leaf buffers serialised in parallel (vdb/ParallelBuffers.h) are
// OpenVDB's own bytes, leaf for leaf and file for file, for every codec, half floats, value type
// and thread count.

#include "TestUtil.h"

#include "vdb/ParallelBuffers.h"

#include "vdbnoise/vdb/Io.h"

#include <openvdb/io/Compression.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <tbb/task_arena.h>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdint>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace vdbnoise;
using vdbnoise::test::fileBytes;

namespace {

/// A float tree whose leaves take every form writeCompressedValues distinguishes (inactive values
/// all background, all minus background, one other value, two, many; every voxel active; none),
/// smooth (compressible) or noisy (not), over several internal nodes and root entries, negative
/// coordinates included: 6 forms x 2 x 200 leaves, more than one batch.
openvdb::FloatTree::Ptr variedFloatTree()
{
    const float background = 0.25f;
    auto tree = std::make_shared<openvdb::FloatTree>(background);
    std::mt19937 random(7);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    int n = 0;
    for (int form = 0; form < 6; ++form) {
        for (int smooth = 0; smooth < 2; ++smooth) {
            for (int k = 0; k < 200; ++k, ++n) {
                const openvdb::Coord origin(8 * (n % 23) - 4096 * (n % 3), 8 * (n / 23) % 512,
                                            8 * (n % 7) + 4096 * (n % 2));
                auto* leaf = tree->touchLeaf(origin);
                for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i) {
                    const float value = smooth ? 0.001f * float(i % 64) : uniform(random);
                    const bool active = form == 4 || (form != 5 && (i * 7 + n) % 3 != 0);
                    float inactive = background;
                    if (form == 1) inactive = -background;
                    if (form == 2) inactive = 0.5f;
                    if (form == 3) inactive = i % 2 ? 0.5f : background;
                    if (form == 5 || form == 0) inactive = form == 5 ? value : background;
                    leaf->setValueOnly(i, active ? value : inactive);
                    leaf->setActiveState(i, active);
                }
            }
        }
    }
    tree->addTile(1, openvdb::Coord(8192, 0, 0), 1.0f, true);  // a tile: no buffer
    return tree;
}

openvdb::Vec3STree::Ptr variedVectorTree()
{
    auto tree = std::make_shared<openvdb::Vec3STree>(openvdb::Vec3f(0.0f));
    std::mt19937 random(11);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    for (int n = 0; n < 700; ++n) {
        auto* leaf = tree->touchLeaf(openvdb::Coord(8 * (n % 40), 8 * (n / 40), -8 * (n % 5)));
        for (openvdb::Index i = 0; i < openvdb::Vec3STree::LeafNodeType::SIZE; ++i) {
            const bool active = (i + n) % 5 != 0;
            const openvdb::Vec3f value(uniform(random), 0.01f * float(i % 8), 1.0f);
            leaf->setValueOnly(i, active ? value : openvdb::Vec3f(0.0f));
            leaf->setActiveState(i, active);
        }
    }
    return tree;
}

/// What tree.writeBuffers(os, toHalf) writes into a stream with the given compression and the
/// tree's background (as io::Archive prepares it): OpenVDB's writer or the parallel one.
template <typename TreeT>
std::string buffersOf(const TreeT& tree, uint32_t compression, bool toHalf, bool parallel)
{
    std::ostringstream os(std::ios::binary);
    openvdb::io::setDataCompression(os, compression);
    openvdb::io::setGridBackgroundValuePtr(os, &tree.background());
    if (parallel)
        detail::writeTreeBuffersInParallel(os, tree, toHalf);
    else
        tree.writeBuffers(os, toHalf);
    return os.str();
}

constexpr uint32_t kCodecs[] = {
    openvdb::io::COMPRESS_NONE,
    openvdb::io::COMPRESS_ACTIVE_MASK,
    openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_BLOSC,
    openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_ZIP,
    openvdb::io::COMPRESS_BLOSC,
};

template <typename TreeT>
void expectParallelBuffersAsOpenVdbs(const TreeT& tree)
{
    for (const uint32_t codec : kCodecs) {
        for (const bool toHalf : {false, true}) {
            const std::string expected = buffersOf(tree, codec, toHalf, false);
            ASSERT_GT(expected.size(), size_t(1) << 16);
            for (const int threads : {1, 2}) {
                tbb::task_arena arena(threads);
                std::string got;
                arena.execute([&] { got = buffersOf(tree, codec, toHalf, true); });
                ASSERT_EQ(got.size(), expected.size()) << codec << " " << toHalf << " " << threads;
                EXPECT_TRUE(got == expected) << codec << " " << toHalf << " " << threads;
            }
        }
    }
}

}  // namespace

TEST(ParallelBuffers, LeafBuffersAreOpenVdbsBytesForEveryCodecHalfFloatsAndThreadCount)
{
    openvdb::initialize();
    expectParallelBuffersAsOpenVdbs(*variedFloatTree());
    expectParallelBuffersAsOpenVdbs(*variedVectorTree());
}

TEST(ParallelBuffers, FilesAreOpenVdbsOwnButForTheirContentUuid)
{
    openvdb::initialize();
    char tmpl[] = "/tmp/vdbnoise_write_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    const std::string dir = tmpl;
    auto density = openvdb::FloatGrid::create(variedFloatTree());
    density->setName("density");
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    density->setTransform(openvdb::math::Transform::createLinearTransform(1.0 / 300));
    auto color = openvdb::Vec3SGrid::create(variedVectorTree());
    color->setName("color");
    color->setTransform(density->transformPtr());
    const openvdb::GridCPtrVec grids{density, color};
    for (const Compression compression :
         {Compression::Blosc, Compression::Zip, Compression::None}) {
        for (const bool half : {false, true}) {
            WriteOptions options;
            options.compression = compression;
            options.halfFloat = half;
            const std::string ours = dir + "/ours.vdb", theirs = dir + "/theirs.vdb";
            writeVdb(ours, grids, options);
            // OpenVDB's own writer, with the same codec and flag (on copies of the grids).
            uint32_t codec = openvdb::io::COMPRESS_ACTIVE_MASK;
            if (compression == Compression::Blosc) codec |= openvdb::io::COMPRESS_BLOSC;
            if (compression == Compression::Zip) codec |= openvdb::io::COMPRESS_ZIP;
            openvdb::GridCPtrVec copies;
            for (const auto& g : grids) {
                const openvdb::GridBase::Ptr copy =
                    openvdb::ConstPtrCast<openvdb::GridBase>(g->copyGrid());
                if (half) copy->setSaveFloatAsHalf(true);
                copies.push_back(copy);
            }
            openvdb::io::File file(theirs);
            file.setCompression(codec);
            file.write(copies);
            const std::string a = fileBytes(ours), b = fileBytes(theirs);
            ASSERT_EQ(a.size(), b.size()) << compressionName(compression) << " " << half;
            // The header's random UUID (36 characters at byte 21) is ours a content hash.
            EXPECT_TRUE(a.compare(0, 21, b, 0, 21) == 0);
            EXPECT_TRUE(a.compare(57, std::string::npos, b, 57, std::string::npos) == 0)
                << compressionName(compression) << " " << half;
        }
    }
    std::remove((dir + "/ours.vdb").c_str());
    std::remove((dir + "/theirs.vdb").c_str());
    ::rmdir(dir.c_str());
}
