// Bricks and merge (issue 15): partitions are disjoint, cover the domain and balance the work;
// each brick holds exactly the whole grid's voxels in its blocks; merging the brick files gives
// the single-process grid bit for bit, topology included; bad bricks and bad merges are errors
// that leave nothing behind.

#include "TestUtil.h"
#include "slurm/BrickCases.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Bricks.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Merge.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <dirent.h>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <set>

using namespace vdbnoise;
using namespace vdbnoise::test;
using openvdb::Coord;
using openvdb::CoordBBox;

namespace {

/// A scratch directory removed with its files.
class TempDir {
public:
    TempDir()
    {
        char tmpl[] = "/tmp/vdbnoise-bricks-XXXXXX";
        mPath = mkdtemp(tmpl);
    }
    ~TempDir() { std::system(("rm -rf '" + mPath + "'").c_str()); }
    std::string file(const std::string& name) const { return mPath + "/" + name; }
    /// Names of the files in the directory.
    std::vector<std::string> list() const
    {
        std::vector<std::string> names;
        if (DIR* d = opendir(mPath.c_str())) {
            while (dirent* e = readdir(d))
                if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, ".."))
                    names.push_back(e->d_name);
            closedir(d);
        }
        return names;
    }

private:
    std::string mPath;
};

class BricksTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

using LeafT = openvdb::FloatTree::LeafNodeType;

/// Checks brick grid against the whole grid: every leaf and active tile lies in the brick's
/// blocks and equals the whole grid's there.
void expectBrickMatches(const openvdb::FloatGrid& brick, const openvdb::FloatGrid& whole,
                        const std::vector<Coord>& blocks)
{
    const std::set<Coord> inBrick(blocks.begin(), blocks.end());
    const auto acc = whole.getConstAccessor();
    for (auto leaf = brick.tree().cbeginLeaf(); leaf; ++leaf) {
        ASSERT_TRUE(inBrick.count(leaf->origin() & ~127)) << leaf->origin();
        const LeafT* ref = whole.tree().probeConstLeaf(leaf->origin());
        ASSERT_NE(ref, nullptr) << leaf->origin();
        ASSERT_TRUE(ref->getValueMask() == leaf->getValueMask()) << leaf->origin();
        ASSERT_EQ(std::memcmp(ref->buffer().data(), leaf->buffer().data(), LeafT::SIZE * 4), 0);
    }
    for (auto it = brick.cbeginValueOn(); it; ++it) {
        if (!it.isTileValue()) continue;
        const CoordBBox b = it.getBoundingBox();
        // A tile larger than a block only where the brick has all of its blocks.
        for (int x = b.min().x(); x <= b.max().x(); x += 128)
            for (int y = b.min().y(); y <= b.max().y(); y += 128)
                for (int z = b.min().z(); z <= b.max().z(); z += 128)
                    ASSERT_TRUE(inBrick.count(Coord(x, y, z) & ~127)) << b;
        ASSERT_TRUE(acc.isValueOn(b.min()) && acc.getValue(b.min()) == *it) << b;
        ASSERT_GT(acc.getValueDepth(b.min()), -1);
        ASSERT_EQ(whole.tree().probeConstLeaf(b.min()), nullptr) << b;
    }
}

/// Partitions, samples and checks the bricks of one case for N bricks, merges their files and
/// compares the merge with the whole grid.
void checkCase(const BrickCase& c, int n)
{
    SCOPED_TRACE(c.name + " N=" + std::to_string(n));
    const openvdb::FloatGrid::Ptr whole = sampleField(*c.field, c.settings);
    const BrickPartition part = partitionBricks(*c.field, c.settings, n);
    ASSERT_EQ(part.count(), n);

    // Disjoint and covering: the bricks' blocks are every block of the domain, once.
    std::set<Coord> all;
    size_t total = 0;
    for (int k = 0; k < n; ++k) {
        for (const Coord& b : part.blocks(k)) all.insert(b), ++total;
    }
    const Coord lo = c.settings.domain.min() & ~127, hi = c.settings.domain.max() & ~127;
    const size_t expected = size_t((hi.x() - lo.x()) / 128 + 1) *
                            size_t((hi.y() - lo.y()) / 128 + 1) *
                            size_t((hi.z() - lo.z()) / 128 + 1);
    EXPECT_EQ(total, expected);
    EXPECT_EQ(all.size(), expected);
    for (const Coord& b : all)
        EXPECT_TRUE(c.settings.domain.hasOverlap(CoordBBox(b, b.offsetBy(127))));

    uint64_t work = 0, most = 0;
    for (int k = 0; k < n; ++k) work += part.work(k), most = std::max(most, part.work(k));
    std::cout << "[ bricks   ] " << c.name << " N=" << n << ": " << expected
              << " blocks, max/mean work " << part.imbalance() << "\n";
    if (work) {
        EXPECT_DOUBLE_EQ(part.imbalance(), double(most) * n / double(work));
    }

    TempDir dir;
    std::vector<std::string> paths;
    openvdb::Index64 active = 0, leaves = 0;
    for (int k = 0; k < n; ++k) {
        SamplerSettings s = brickSettings(c.settings, part, k);
        checkMemoryEstimate(part.memoryEstimate(k), s);
        SamplerStats stats;
        const openvdb::FloatGrid::Ptr brick = sampleField(*c.field, s, &stats);
        EXPECT_LE(stats.memoryEstimate, part.memoryEstimate(k) + 4 * sizeof(LeafT));
        expectBrickMatches(*brick, *whole, part.blocks(k));
        active += brick->activeVoxelCount();
        leaves += brick->tree().leafCount();
        paths.push_back(dir.file("part" + std::to_string(k) + ".vdb"));
        writeBrick(paths.back(), brick, c.name, {k, n});
    }
    EXPECT_EQ(active, whole->activeVoxelCount());
    EXPECT_EQ(leaves, whole->tree().leafCount());

    // Merged in reverse order: the order of the parts does not matter.
    std::reverse(paths.begin(), paths.end());
    mergeBricks(paths, dir.file("merged.vdb"));
    const openvdb::GridPtrVecPtr merged = readVdb(dir.file("merged.vdb"));
    ASSERT_EQ(merged->size(), 1u);
    const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>((*merged)[0]);
    ASSERT_TRUE(grid);
    EXPECT_EQ(gridDigest(*grid), gridDigest(*whole));
    EXPECT_EQ(grid->activeVoxelCount(), whole->activeVoxelCount());
    EXPECT_EQ(grid->tree().activeTileCount(), whole->tree().activeTileCount());
    EXPECT_EQ(grid->transform(), whole->transform());
    EXPECT_EQ(grid->getName(), "density");
    EXPECT_EQ(grid->metaValue<std::string>(meta::kParameters), c.name);
    EXPECT_FALSE(grid->getMetadata<openvdb::StringMetadata>(meta::kBrick));
}

TEST_F(BricksTest, SparseFbmMergesBitForBit)
{
    const BrickCase c = sparseCase();
    for (int n : {1, 2, 7, 16}) checkCase(c, n);
}

TEST_F(BricksTest, DenseFieldMergesBitForBit)
{
    const BrickCase c = denseCase();
    for (int n : {1, 2, 7, 16}) checkCase(c, n);
}

// Tiles: a sphere's saturated interior (128³ and leaf tiles) and a constant field whose
// 4096³ tile each brick writes as 128³ tiles; the merge joins them into one tile again.
TEST_F(BricksTest, TilesMergeBitForBit)
{
    for (const BrickCase& c : {sphereCase(), constantCase()}) {
        for (int n : {1, 2, 7, 16}) checkCase(c, n);
    }
}

TEST_F(BricksTest, PartitionIsDeterministic)
{
    const BrickCase c = sparseCase();
    SamplerSettings serial = c.settings;
    serial.threaded = false;
    const BrickPartition a = partitionBricks(*c.field, c.settings, 7);
    const BrickPartition b = partitionBricks(*c.field, serial, 7);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.blockWork, b.blockWork);
    EXPECT_EQ(a.blockMemory, b.blockMemory);
    // Balanced by work, up to one block: the largest brick is at most the mean plus the
    // largest block.
    for (int n : {2, 7, 16}) {
        const BrickPartition p = partitionBricks(*c.field, c.settings, n);
        uint64_t total = 0, block = 0, most = 0;
        for (uint64_t w : p.blockWork) total += w, block = std::max(block, w);
        for (int k = 0; k < n; ++k) most = std::max(most, p.work(k));
        EXPECT_LE(most, total / n + block) << n;
    }
    EXPECT_THROW(partitionBricks(*c.field, c.settings, 0), ValueError);
}

TEST_F(BricksTest, EmptyBrickSamplesNothing)
{
    const BrickCase c = denseCase();
    SamplerSettings s = c.settings;
    s.blocks = std::vector<Coord>();
    EXPECT_EQ(sampleField(*c.field, s)->activeVoxelCount(), 0u);
    s.blocks = std::vector<Coord>{Coord(1, 0, 0)};
    EXPECT_THROW(sampleField(*c.field, s), ValueError);
}

TEST(BrickParse, GoodAndBad)
{
    const Brick b = parseBrick("3/8");
    EXPECT_EQ(b.index, 3);
    EXPECT_EQ(b.count, 8);
    EXPECT_EQ(brickName(b), "3/8");
    EXPECT_EQ(parseBrick("0/1").count, 1);
    for (const char* bad : {"4/4", "0/0", "-1/3", "a/b", "3", "", "/", "1/", "/3", "1/3/4", " 1/3",
                            "1.5/3", "1/+3", "0x1/3", "1/99999999999", "1/2000000"}) {
        EXPECT_THROW(parseBrick(bad), ValueError) << bad;
    }
    try {
        parseBrick("4/4");
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("'4/4'"), std::string::npos) << e.what();
    }
}

TEST(BrickParse, FromEnvironment)
{
    unsetenv("SLURM_ARRAY_TASK_ID");
    unsetenv("SLURM_ARRAY_TASK_COUNT");
    unsetenv("SLURM_ARRAY_TASK_MIN");
    try {
        brickFromEnvironment();
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("SLURM_ARRAY_TASK_ID"), std::string::npos);
    }
    setenv("SLURM_ARRAY_TASK_ID", "5", 1);
    try {
        brickFromEnvironment();
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("SLURM_ARRAY_TASK_COUNT"), std::string::npos);
    }
    setenv("SLURM_ARRAY_TASK_COUNT", "8", 1);
    EXPECT_EQ(brickName(brickFromEnvironment()), "5/8");
    setenv("SLURM_ARRAY_TASK_MIN", "1", 1);  // --array=1-8
    EXPECT_EQ(brickName(brickFromEnvironment()), "4/8");
    setenv("SLURM_ARRAY_TASK_ID", "9", 1);
    EXPECT_THROW(brickFromEnvironment(), ValueError);
    setenv("SLURM_ARRAY_TASK_ID", "x", 1);
    EXPECT_THROW(brickFromEnvironment(), ValueError);
    unsetenv("SLURM_ARRAY_TASK_ID");
    unsetenv("SLURM_ARRAY_TASK_COUNT");
    unsetenv("SLURM_ARRAY_TASK_MIN");
}

/// Bricks of a small dense case written to dir as part0.vdb, part1.vdb, ... (scene `scene`).
std::vector<std::string> writeParts(const TempDir& dir, int n, const std::string& scene,
                                    const std::string& prefix = "part")
{
    BrickCase c = denseCase();
    c.settings.domain = CoordBBox(Coord(0), Coord(255, 255, 15));
    const BrickPartition part = partitionBricks(*c.field, c.settings, n);
    std::vector<std::string> paths;
    for (int k = 0; k < n; ++k) {
        paths.push_back(dir.file(prefix + std::to_string(k) + ".vdb"));
        writeBrick(paths.back(), sampleField(*c.field, brickSettings(c.settings, part, k)), scene,
                   {k, n});
    }
    return paths;
}

/// mergeBricks(parts, dir/out.vdb) throws E with a message containing `needle`, and leaves
/// no out.vdb nor any temporary file in dir.
template <typename E>
void expectMergeFails(const TempDir& dir, const std::vector<std::string>& parts,
                      const std::string& needle, const std::string& out = "")
{
    const std::string output = out.empty() ? dir.file("out.vdb") : out;
    const std::vector<std::string> before = dir.list();
    try {
        mergeBricks(parts, output);
        ADD_FAILURE() << "merge succeeded; expected: " << needle;
    } catch (const E& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
    EXPECT_NE(access(output.c_str(), F_OK), 0) << output;
    EXPECT_EQ(dir.list(), before);
}

TEST_F(BricksTest, MergeRefusesBadParts)
{
    TempDir dir;
    const std::vector<std::string> parts = writeParts(dir, 3, "scene A");
    const std::vector<std::string> other = writeParts(dir, 3, "scene B", "other");
    const std::vector<std::string> four = writeParts(dir, 4, "scene A", "four");

    expectMergeFails<ValueError>(dir, {parts[0], other[1], parts[2]}, "another scene");
    expectMergeFails<ValueError>(dir, {parts[0], parts[2]}, "missing bricks of 3: 1");
    expectMergeFails<ValueError>(dir, {parts[0], parts[1], parts[1], parts[2]}, "given twice");
    expectMergeFails<ValueError>(dir, {parts[0], four[1], parts[2]}, "brick counts differ");
    expectMergeFails<ValueError>(dir, {}, "at least one part");

    // Truncated part.
    {
        const std::string bytes = fileBytes(parts[1]);
        std::ofstream(dir.file("truncated.vdb"), std::ios::binary)
            << bytes.substr(0, bytes.size() / 2);
    }
    expectMergeFails<openvdb::IoError>(dir, {parts[0], dir.file("truncated.vdb"), parts[2]},
                                       "truncated.vdb");
    // Not a VDB at all, and a VDB that vdbnoise did not write (no metadata).
    std::ofstream(dir.file("text.vdb")) << "not a vdb\n";
    expectMergeFails<openvdb::IoError>(dir, {parts[0], dir.file("text.vdb")}, "text.vdb");
    {
        auto foreign = openvdb::FloatGrid::create(0.0f);
        foreign->setName("density");
        foreign->tree().setValue(Coord(1), 1.0f);
        writeVdb(dir.file("foreign.vdb"), {foreign});
    }
    expectMergeFails<ValueError>(dir, {dir.file("foreign.vdb"), parts[1]}, "not vdbnoise output");
    // vdbnoise output, but not a brick.
    {
        auto grid = openvdb::FloatGrid::create(0.0f);
        grid->setName("density");
        grid->insertMeta(meta::kGenerator, openvdb::StringMetadata("vdbnoise test"));
        grid->insertMeta(meta::kParameters, openvdb::StringMetadata("scene A"));
        writeVdb(dir.file("whole.vdb"), {grid});
    }
    expectMergeFails<ValueError>(dir, {dir.file("whole.vdb")}, "is not a brick");
    // Unwritable output: a missing directory, and the output one of the parts.
    expectMergeFails<openvdb::IoError>(dir, parts, "", dir.file("no/such/dir/out.vdb"));
    {
        const std::vector<std::string> before = dir.list();
        EXPECT_THROW(mergeBricks(parts, parts[0]), ValueError);
        EXPECT_EQ(dir.list(), before);
    }

    // And the good parts still merge.
    mergeBricks(parts, dir.file("out.vdb"));
    EXPECT_EQ(access(dir.file("out.vdb").c_str(), F_OK), 0);
}

}  // namespace
