// NanoVDB output (vdb/Nano.h): round trips, quantisation bounds, the Debian NanoVDB tools on our
// files, and truncated or corrupt files reported as errors.

#include "TestUtil.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <sys/stat.h>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

using vdbnoise::test::fileBytes;

namespace {

using vdbnoise::NanoOptions;
using vdbnoise::NanoType;

/// A hash of ijk in [0, 1).
double hash01(const openvdb::Coord& c)
{
    uint64_t h = uint64_t(uint32_t(c.x())) * 0x9E3779B97F4A7C15ull ^
                 uint64_t(uint32_t(c.y())) * 0xC2B2AE3D27D4EB4Full ^
                 uint64_t(uint32_t(c.z())) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return double(h >> 11) / double(1ull << 53);
}

/// A sparse density: a smooth ball with noise, many partly filled leaves, and an active tile.
openvdb::FloatGrid::Ptr makeDensity()
{
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    auto xform = openvdb::math::Transform::createLinearTransform(0.05);
    xform->postTranslate(openvdb::Vec3d(0.025, -0.975, 0.525));
    grid->setTransform(xform);
    auto acc = grid->getAccessor();
    // Within one upper node (NanoVDB's are 256 KiB each), so the files stay small.
    for (int x = 3; x <= 51; ++x)
        for (int y = 3; y <= 51; ++y)
            for (int z = 3; z <= 51; ++z) {
                const openvdb::Coord c(x, y, z);
                const int dx = x - 27, dy = y - 27, dz = z - 27;
                const double r = std::sqrt(double(dx * dx + dy * dy + dz * dz)) / 24.0;
                const double v = (1.0 - r) * (0.6 + 0.8 * hash01(c));
                if (v > 0.05) acc.setValue(c, float(v));
            }
    grid->tree().addTile(1, openvdb::Coord(256, 0, 0), 0.75f, true);
    return grid;
}

openvdb::Vec3SGrid::Ptr makeColor(const openvdb::FloatGrid& density)
{
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("color");
    grid->setTransform(density.transform().copy());
    auto acc = grid->getAccessor();
    for (auto it = density.tree().cbeginLeaf(); it; ++it) {
        for (auto v = it->cbeginValueOn(); v; ++v) {
            const openvdb::Coord c = v.getCoord();
            acc.setValue(c, openvdb::Vec3s(float(std::sin(0.1 * c.x())), float(hash01(c)),
                                           float(0.01 * c.z())));
        }
    }
    return grid;
}

struct Files {
    std::string dir;
    openvdb::FloatGrid::Ptr density;
    openvdb::Vec3SGrid::Ptr color;

    Files()
    {
        openvdb::initialize();
        char tmpl[] = "/tmp/vdbnoise_nano_XXXXXX";
        dir = ::mkdtemp(tmpl);
        density = makeDensity();
        color = makeColor(*density);
    }
    ~Files() { vdbnoise::test::runShell("rm -rf '" + dir + "'"); }

    std::string write(const std::string& name, NanoOptions options = {}) const
    {
        const std::string path = dir + "/" + name;
        vdbnoise::writeNvdb(path, {density, color}, options);
        return path;
    }
};

const Files& files()
{
    static Files f;
    return f;
}

uint32_t bits(float v)
{
    uint32_t b;
    std::memcpy(&b, &v, sizeof(b));
    return b;
}

void spit(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), std::streamsize(bytes.size()));
}

template <typename GridT>
typename GridT::Ptr gridOf(const openvdb::GridPtrVecPtr& grids, const std::string& name)
{
    for (const auto& g : *grids)
        if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
    return nullptr;
}

/// Same topology, same transform, every active value (tiles too) equal bit for bit.
void expectSameFloat(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b)
{
    EXPECT_TRUE(a.tree().hasSameTopology(b.tree()));
    EXPECT_EQ(a.transform(), b.transform());
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
    size_t differing = 0;
    auto acc = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it) {
        if (bits(*it) != bits(acc.getValue(it.getCoord()))) ++differing;
    }
    EXPECT_EQ(differing, 0u);
}

TEST(NanoType, ParsesNamesAndRejectsUnknownOnesListingTheValid)
{
    for (const NanoType t :
         {NanoType::Float, NanoType::Fp16, NanoType::Fp8, NanoType::Fp4, NanoType::FpN}) {
        EXPECT_EQ(vdbnoise::parseNanoType(vdbnoise::nanoTypeName(t)), t);
    }
    try {
        vdbnoise::parseNanoType("fp12");
        FAIL() << "no error";
    } catch (const vdbnoise::ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("'fp12'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("float, fp16, fp8, fp4, fpn"), std::string::npos)
            << e.what();
    }
}

TEST(NanoWrite, FloatRoundTripIsBitExactForFloatAndVectorGrids)
{
    const Files& f = files();
    const std::string path = f.write("float.nvdb");
    ASSERT_TRUE(vdbnoise::isNvdbFile(path));
    const auto grids = vdbnoise::readNvdb(path);
    ASSERT_EQ(grids->size(), 2u);
    EXPECT_EQ((*grids)[0]->getName(), "density");
    EXPECT_EQ((*grids)[1]->getName(), "color");
    auto density = gridOf<openvdb::FloatGrid>(grids, "density");
    auto color = gridOf<openvdb::Vec3SGrid>(grids, "color");
    ASSERT_TRUE(density && color);
    expectSameFloat(*f.density, *density);
    EXPECT_TRUE(f.color->tree().hasSameTopology(color->tree()));
    size_t differing = 0;
    auto acc = color->getConstAccessor();
    for (auto it = f.color->cbeginValueOn(); it; ++it) {
        const openvdb::Vec3s v = acc.getValue(it.getCoord());
        for (int i = 0; i < 3; ++i) differing += bits(v[i]) != bits((*it)[i]);
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_EQ(density->metaValue<std::string>("nanovdb_type"), "float");
    EXPECT_EQ(color->metaValue<std::string>("nanovdb_type"), "vec3f");

    const auto info = vdbnoise::readNvdbInfo(path);
    ASSERT_EQ(info.size(), 2u);
    EXPECT_EQ(info[0].name, "density");
    EXPECT_EQ(info[0].valueType, "float");
    EXPECT_EQ(info[0].activeVoxelCount, f.density->activeVoxelCount());
    EXPECT_EQ(info[0].leafCount, f.density->tree().leafCount());
    EXPECT_DOUBLE_EQ(info[0].voxelSize[0], 0.05);
    EXPECT_EQ(info[1].valueType, "vec3f");
    EXPECT_NE(info[0].checksum, 0u);
}

/// Largest error of a quantised leaf relative to its bound, over all leaves; fills the worst
/// error found.
double worstRelativeError(const openvdb::FloatGrid& exact, const openvdb::FloatGrid& decoded,
                          int bitsPerValue, double tolerance = 0)
{
    double worst = 0;
    auto acc = decoded.getConstAccessor();
    for (auto leaf = exact.tree().cbeginLeaf(); leaf; ++leaf) {
        float lo = leaf->getValue(0), hi = lo;
        for (openvdb::Index n = 0; n < leaf->SIZE; ++n) {
            lo = std::min(lo, leaf->getValue(n));
            hi = std::max(hi, leaf->getValue(n));
        }
        const double bound = std::max(tolerance, double(hi - lo) / std::ldexp(1.0, bitsPerValue));
        for (auto v = leaf->cbeginValueOn(); v; ++v) {
            const double err = std::abs(double(acc.getValue(v.getCoord())) - double(*v));
            worst = std::max(worst, bound > 0 ? err / bound : (err > 0 ? 1e9 : 0.0));
        }
    }
    return worst;
}

TEST(NanoWrite, FixedQuantisationStaysWithinRangeOverTwoToTheBitsPerLeaf)
{
    const Files& f = files();
    for (const auto& [type, bitCount] : {std::pair{NanoType::Fp16, 16}, std::pair{NanoType::Fp8, 8},
                                         std::pair{NanoType::Fp4, 4}}) {
        const std::string path = f.write(std::string("q_") + vdbnoise::nanoTypeName(type) + ".nvdb",
                                         {type, vdbnoise::kDefaultFpnTolerance});
        const auto grids = vdbnoise::readNvdb(path);
        auto density = gridOf<openvdb::FloatGrid>(grids, "density");
        ASSERT_TRUE(density);
        EXPECT_TRUE(f.density->tree().hasSameTopology(density->tree()));
        EXPECT_EQ(density->metaValue<std::string>("nanovdb_type"), vdbnoise::nanoTypeName(type));
        const double worst = worstRelativeError(*f.density, *density, bitCount);
        EXPECT_LE(worst, 1.0) << vdbnoise::nanoTypeName(type);
        // Rounding to the nearest step: about half the bound, and not exact.
        EXPECT_GT(worst, 0.25) << vdbnoise::nanoTypeName(type);
        // Vector grids stay exact.
        auto color = gridOf<openvdb::Vec3SGrid>(grids, "color");
        ASSERT_TRUE(color);
        EXPECT_EQ(color->tree().getValue(openvdb::Coord(3, 4, 5)),
                  f.color->tree().getValue(openvdb::Coord(3, 4, 5)));
    }
}

TEST(NanoWrite, FpnStaysWithinItsToleranceAndSmallerToleranceCostsMoreBytes)
{
    const Files& f = files();
    uint64_t previousBytes = 0;
    for (const float tol : {0.05f, 0.01f, 0.001f}) {
        const std::string path = f.write("fpn.nvdb", {NanoType::FpN, tol});
        const auto grids = vdbnoise::readNvdb(path);
        auto density = gridOf<openvdb::FloatGrid>(grids, "density");
        ASSERT_TRUE(density);
        // Within tol, or within a 16-bit step where even 16 bits cannot meet it.
        EXPECT_LE(worstRelativeError(*f.density, *density, 16, tol), 1.0) << tol;
        const uint64_t bytes = vdbnoise::readNvdbInfo(path)[0].bytes;
        EXPECT_GT(bytes, previousBytes) << tol;
        previousBytes = bytes;
    }
    EXPECT_THROW(f.write("bad.nvdb", {NanoType::FpN, 0.0f}), vdbnoise::ValueError);
    EXPECT_THROW(f.write("bad.nvdb", {NanoType::FpN, NAN}), vdbnoise::ValueError);
    struct stat st;
    EXPECT_NE(::stat((f.dir + "/bad.nvdb").c_str(), &st), 0);
}

TEST(NanoWrite, GridsWithoutLeavesAndUnsupportedTypes)
{
    const Files& f = files();
    auto empty = openvdb::FloatGrid::create(0.0f);
    empty->setName("empty");
    auto tiles = openvdb::FloatGrid::create(0.0f);
    tiles->setName("tiles");
    tiles->tree().addTile(2, openvdb::Coord(0), 0.5f, true);
    for (const NanoType t : {NanoType::Float, NanoType::Fp8, NanoType::FpN}) {
        const std::string path = f.dir + "/tiles.nvdb";
        vdbnoise::writeNvdb(path, {empty, tiles}, {t, 0.01f});
        const auto grids = vdbnoise::readNvdb(path);
        ASSERT_EQ(grids->size(), 2u);
        EXPECT_EQ((*grids)[0]->activeVoxelCount(), 0u);
        EXPECT_EQ((*grids)[1]->activeVoxelCount(), tiles->activeVoxelCount());
    }
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("ints");
    const std::string path = f.dir + "/ints.nvdb";
    try {
        vdbnoise::writeNvdb(path, {ints});
        FAIL() << "no error";
    } catch (const vdbnoise::ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("'ints'"), std::string::npos) << e.what();
    }
    struct stat st;
    EXPECT_NE(::stat(path.c_str(), &st), 0);
    EXPECT_EQ(vdbnoise::test::runShell("ls -a '" + f.dir + "' | grep -c tmp").out, "0\n");
    EXPECT_THROW(vdbnoise::writeNvdb(f.dir + "/missing/x.nvdb", {f.density}), openvdb::IoError);
}

TEST(NanoTools, NanovdbValidateAcceptsEveryFileAndConvertGivesTheSameVoxels)
{
    const Files& f = files();
    for (const NanoType t :
         {NanoType::Float, NanoType::Fp16, NanoType::Fp8, NanoType::Fp4, NanoType::FpN}) {
        const std::string path =
            f.write(std::string("tool_") + vdbnoise::nanoTypeName(t) + ".nvdb", {t, 0.01f});
        const auto r = vdbnoise::test::runShell("nanovdb_validate -v '" + path + "'");
        EXPECT_EQ(r.exitCode, 0) << vdbnoise::nanoTypeName(t) << ": " << r.out << r.err;
        EXPECT_EQ(r.out.find("fail"), std::string::npos) << r.out;
        EXPECT_EQ(r.err, "") << r.err;
    }
    // nanovdb_validate does report a corrupt file (the check above is not vacuous).
    std::string bytes = fileBytes(f.write("tool_corrupt.nvdb"));
    bytes[bytes.size() - 100] ^= 0x10;
    spit(f.dir + "/tool_corrupt.nvdb", bytes);
    const auto bad = vdbnoise::test::runShell("nanovdb_validate '" + f.dir + "/tool_corrupt.nvdb'");
    EXPECT_TRUE(bad.exitCode != 0 || bad.out.find("fail") != std::string::npos ||
                bad.err.find("fail") != std::string::npos)
        << bad.exitCode << bad.out << bad.err;

    const std::string vdb = f.dir + "/back.vdb";
    const auto conv = vdbnoise::test::runShell("nanovdb_convert -f '" + f.dir +
                                               "/tool_float.nvdb' '" + vdb + "'");
    ASSERT_EQ(conv.exitCode, 0) << conv.out << conv.err;
    const auto grids = vdbnoise::readVdb(vdb);
    auto density = gridOf<openvdb::FloatGrid>(grids, "density");
    ASSERT_TRUE(density);
    expectSameFloat(*f.density, *density);
    auto color = gridOf<openvdb::Vec3SGrid>(grids, "color");
    ASSERT_TRUE(color);
    EXPECT_TRUE(f.color->tree().hasSameTopology(color->tree()));
}

/// readNvdb and readNvdbInfo both refuse the file with an IoError (and do not crash).
::testing::AssertionResult refused(const std::string& path)
{
    for (int pass = 0; pass < 2; ++pass) {
        try {
            if (pass == 0)
                vdbnoise::readNvdb(path);
            else
                vdbnoise::readNvdbInfo(path);
            return ::testing::AssertionFailure() << "accepted";
        } catch (const openvdb::IoError& e) {
            const std::string m = e.what();
            if (m.find('\n') != std::string::npos)
                return ::testing::AssertionFailure() << "multi-line: " << m;
        } catch (const std::exception& e) {
            return ::testing::AssertionFailure() << "not an IoError: " << e.what();
        }
    }
    return ::testing::AssertionSuccess();
}

TEST(NanoRead, MissingEmptyNotNanoAndTruncatedFilesAreErrors)
{
    const Files& f = files();
    EXPECT_TRUE(refused(f.dir + "/missing.nvdb"));
    EXPECT_TRUE(refused(f.dir));
    spit(f.dir + "/empty.nvdb", "");
    EXPECT_TRUE(refused(f.dir + "/empty.nvdb"));
    vdbnoise::writeVdb(f.dir + "/a.vdb", {f.density});
    EXPECT_TRUE(refused(f.dir + "/a.vdb"));
    EXPECT_FALSE(vdbnoise::isNvdbFile(f.dir + "/a.vdb"));
    for (const NanoType t : {NanoType::Float, NanoType::Fp4, NanoType::FpN}) {
        const std::string bytes = fileBytes(f.write("whole.nvdb", {t, 0.01f}));
        const std::string cut = f.dir + "/cut.nvdb";
        size_t tried = 0;
        const size_t step = bytes.size() / 150;
        for (size_t n = 1; n < bytes.size(); n += (n < 2048 ? 7 : step)) {
            spit(cut, bytes.substr(0, n));
            EXPECT_TRUE(refused(cut)) << vdbnoise::nanoTypeName(t) << " cut at " << n;
            ++tried;
        }
        EXPECT_GT(tried, 100u);
    }
}

TEST(NanoRead, EveryBitFlipIsReportedAsCorruptExceptInFpnCodes)
{
    const Files& f = files();
    for (const NanoType t : {NanoType::Float, NanoType::FpN}) {
        const std::string bytes = fileBytes(f.write("flip.nvdb", {t, 0.01f}));
        const std::string path = f.dir + "/flipped.nvdb";
        size_t tried = 0, accepted = 0, valueOnly = 0;
        const size_t step = bytes.size() / 400;
        for (size_t pos = 0; pos < bytes.size(); pos += (pos < 2048 ? 3 : step)) {
            std::string copy = bytes;
            copy[pos] = char(copy[pos] ^ (1 << (pos % 8)));
            spit(path, copy);
            const auto verdict = refused(path);
            if (!verdict && t == NanoType::FpN) {
                // NanoVDB 32.4's full checksum hashes sizeof(LeafNode<FpN>), the leaf's header,
                // not the variable-length codes after it: a flip there changes values only and
                // cannot be seen in the file. Such a file must still read with the same topology.
                const auto grids = vdbnoise::readNvdb(path);
                auto density = gridOf<openvdb::FloatGrid>(grids, "density");
                ASSERT_TRUE(density);
                EXPECT_TRUE(density->tree().hasSameTopology(f.density->tree()))
                    << "flip at " << pos;
                ++valueOnly;
                ++tried;
                continue;
            }
            if (!verdict) {
                ++accepted;
                ADD_FAILURE() << vdbnoise::nanoTypeName(t) << " flip at byte " << pos << ": "
                              << verdict.message();
            }
            ++tried;
        }
        EXPECT_GT(tried, 500u);
        EXPECT_EQ(accepted, 0u);
        std::printf(
            "%s: %zu flips, %zu detected, %zu in FpN leaf codes (not checksummed by NanoVDB)\n",
            vdbnoise::nanoTypeName(t), tried, tried - valueOnly, valueOnly);
    }
}

}  // namespace
