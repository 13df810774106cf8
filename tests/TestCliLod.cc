// `--lod A-B` and `-o FILE.nvdb` end to end (issue #14): level names, voxel sizes, per-level
// octaves and sparsity of a cloud's pyramid, colour and velocity levels, scenes with "lod", the
// levels equal to the library's sampleLod; NanoVDB files of a cloud, marble and curl noise checked
// by Debian's nanovdb_validate and round-tripped by nanovdb_convert to the same voxels; `info`
// and `slice` of a .nvdb as of a .vdb.

#include "TestUtil.h"

#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Lod.h"
#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <openvdb/openvdb.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>

using vdbnoise::test::fileBytes;
using vdbnoise::test::runCli;
using vdbnoise::test::runShell;

namespace {

class CliLod : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_lod_cli_XXXXXX";
        mDir = mkdtemp(tmpl);
    }

    void TearDown() override { runShell("rm -rf '" + mDir + "'"); }

    std::string path(const std::string& name) const { return mDir + "/" + name; }

    /// Runs the CLI with --quiet, expecting success.
    void cli(const std::string& args) const
    {
        const auto r = runCli(args + " --quiet");
        ASSERT_EQ(r.exitCode, 0) << args << ": " << r.err;
    }

    std::string mDir;
};

openvdb::GridBase::Ptr gridNamed(const openvdb::GridPtrVecPtr& grids, const std::string& name)
{
    for (const auto& g : *grids)
        if (g->getName() == name) return g;
    return nullptr;
}

std::vector<std::string> namesOf(const openvdb::GridPtrVecPtr& grids)
{
    std::vector<std::string> names;
    for (const auto& g : *grids) names.push_back(g->getName());
    return names;
}

/// Same topology and the same bits at every active voxel.
template <typename GridT>
void expectSameVoxels(const openvdb::GridBase& a, const openvdb::GridBase& b,
                      const std::string& what)
{
    const auto* ga = dynamic_cast<const GridT*>(&a);
    const auto* gb = dynamic_cast<const GridT*>(&b);
    ASSERT_TRUE(ga && gb) << what << ": not both " << GridT::gridType();
    EXPECT_TRUE(ga->tree().hasSameTopology(gb->tree())) << what;
    auto acc = gb->getConstAccessor();
    size_t differ = 0;
    for (auto it = ga->cbeginValueOn(); it; ++it) {
        const auto va = *it, vb = acc.getValue(it.getCoord());
        if (std::memcmp(&va, &vb, sizeof(va)) != 0) ++differ;
    }
    EXPECT_EQ(differ, 0u) << what << ": voxels with other bits";
    EXPECT_TRUE(ga->transform() == gb->transform()) << what;
}

void expectSameGrids(const openvdb::GridPtrVecPtr& a, const openvdb::GridPtrVecPtr& b,
                     const std::string& what)
{
    ASSERT_EQ(namesOf(a), namesOf(b)) << what;
    for (size_t i = 0; i < a->size(); ++i) {
        const std::string name = what + " " + (*a)[i]->getName();
        if ((*a)[i]->isType<openvdb::FloatGrid>())
            expectSameVoxels<openvdb::FloatGrid>(*(*a)[i], *(*b)[i], name);
        else
            expectSameVoxels<openvdb::Vec3SGrid>(*(*a)[i], *(*b)[i], name);
    }
}

TEST_F(CliLod, CloudLevelsAreNamedScaledSparseAndCarryTheirOctaves)
{
    cli("cloud --res 64 --lod 0-3 -o '" + path("lod.vdb") + "'");
    cli("cloud --res 64 -o '" + path("plain.vdb") + "'");
    const auto grids = vdbnoise::readVdb(path("lod.vdb"));
    ASSERT_EQ(namesOf(grids), (std::vector<std::string>{"density_level_0", "density_level_1",
                                                        "density_level_2", "density_level_3"}));
    double previousOctaves = 1e9;
    double fraction0 = 0;
    // The cloud's world size (30 m by default) scales every level alike.
    const double h = (*grids)[0]->voxelSize()[0];
    EXPECT_DOUBLE_EQ(h, 30.0 / 64);
    for (int k = 0; k <= 3; ++k) {
        const auto g = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[size_t(k)]);
        ASSERT_TRUE(g);
        EXPECT_DOUBLE_EQ(g->voxelSize()[0], std::ldexp(h, k)) << "level " << k;
        EXPECT_EQ(g->metaValue<int64_t>(vdbnoise::meta::kLodLevel), k);
        EXPECT_DOUBLE_EQ(g->metaValue<double>(vdbnoise::meta::kVoxelSize), std::ldexp(h, k));
        // Each level has its own octave count: one fewer per halving of the resolution while the
        // octave bias applies in full (levels 1 and 2 here), fewer still below one octave.
        const double octaves = g->metaValue<double>(vdbnoise::meta::kOctaves);
        EXPECT_LT(octaves, previousOctaves) << "level " << k;
        if (k == 1 || k == 2) {
            EXPECT_NEAR(previousOctaves - octaves, 1.0, 1e-9) << "level " << k;
        }
        previousOctaves = octaves;
        const auto stats = nlohmann::json::parse(g->metaValue<std::string>(vdbnoise::meta::kStats));
        EXPECT_DOUBLE_EQ(stats["octaves"].get<double>(), octaves);
        // Sparse at every level: the cloud fills about the same fraction of each level's box.
        const double cells = std::pow(64.0 / double(1 << k), 3);
        const double fraction = double(g->activeVoxelCount()) / cells;
        std::printf("level %d: %llu active voxels (%.1f%% of the box), %llu leaves, %.3f octaves\n",
                    k, (unsigned long long)g->activeVoxelCount(), 100 * fraction,
                    (unsigned long long)g->tree().leafCount(), octaves);
        if (k == 0) fraction0 = fraction;
        EXPECT_GT(fraction, 0.0) << "level " << k;
        EXPECT_LT(fraction, 0.5) << "level " << k << " is not sparse";
        EXPECT_NEAR(fraction, fraction0, 0.5 * fraction0) << "level " << k;
    }
    // Level 0 is the grid `cloud` writes without --lod, bit for bit.
    const auto plain = vdbnoise::readVdb(path("plain.vdb"));
    ASSERT_EQ(namesOf(plain), std::vector<std::string>{"density"});
    expectSameVoxels<openvdb::FloatGrid>(*(*grids)[0], *(*plain)[0], "level 0 vs plain");
}

TEST_F(CliLod, LevelsAreTheLibrarysDirectlySampledLevels)
{
    cli("cloud --res 32 --size 1 --lod 1-2 -o '" + path("lod.vdb") + "'");
    const auto grids = vdbnoise::readVdb(path("lod.vdb"));
    ASSERT_EQ(namesOf(grids), (std::vector<std::string>{"density_level_1", "density_level_2"}));
    vdbnoise::SamplerSettings level0;
    level0.voxelSize = 1.0 / 32;
    level0.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31));
    const vdbnoise::FieldPtr field = vdbnoise::makeCloudField(vdbnoise::CloudParams{});
    const auto levels = vdbnoise::sampleLod(*field, level0, {1, 2});
    ASSERT_EQ(levels.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        expectSameVoxels<openvdb::FloatGrid>(*levels[i].grid, *(*grids)[i],
                                             levels[i].grid->getName());
        EXPECT_DOUBLE_EQ((*grids)[i]->metaValue<double>(vdbnoise::meta::kOctaves),
                         levels[i].grid->metaValue<double>(vdbnoise::meta::kOctaves));
    }
}

TEST_F(CliLod, MarbleAndCurlLevelsHaveColourAndVelocityOnEachLevelsDensity)
{
    cli("marble --res 32 --size 1 --lod 0-2 -o '" + path("marble.vdb") + "'");
    // Curl at res 32: level 2 (footprint 1/2) has no octave, so no velocity to speak of.
    cli("field --noise curl --res 32 --lod 1 -o '" + path("curl.vdb") + "'");
    const auto marble = vdbnoise::readVdb(path("marble.vdb"));
    const auto curl = vdbnoise::readVdb(path("curl.vdb"));
    const std::pair<openvdb::GridPtrVecPtr, std::string> volumes[] = {{marble, "color"},
                                                                      {curl, "velocity"}};
    for (const auto& [grids, vector] : volumes) {
        const int first = vector == "color" ? 0 : 1, last = vector == "color" ? 2 : 1;
        EXPECT_EQ(grids->size(), size_t(2 * (last - first + 1))) << vector;
        for (int k = first; k <= last; ++k) {
            const auto d = gridNamed(grids, vdbnoise::lodGridName("density", k));
            const auto v = gridNamed(grids, vdbnoise::lodGridName(vector, k));
            ASSERT_TRUE(d && v) << vector << " level " << k;
            EXPECT_TRUE(v->isType<openvdb::Vec3SGrid>());
            EXPECT_DOUBLE_EQ(v->voxelSize()[0], std::ldexp(1.0 / 32, k));
            EXPECT_TRUE(v->transform() == d->transform());
            EXPECT_EQ(v->metaValue<int64_t>(vdbnoise::meta::kLodLevel), k);
            EXPECT_GT(d->activeVoxelCount(), 0u);
            if (vector == "color") {
                const auto& dt = openvdb::gridPtrCast<openvdb::FloatGrid>(d)->tree();
                EXPECT_TRUE(
                    openvdb::gridPtrCast<openvdb::Vec3SGrid>(v)->tree().hasSameTopology(dt));
            }
        }
    }
}

TEST_F(CliLod, ScenesTakeLodAsAPairAndStoreIt)
{
    cli("cloud --res 32 --lod 0-1 -o '" + path("cli.vdb") + "'");
    const auto grids = vdbnoise::readVdb(path("cli.vdb"));
    const std::string stored = (*grids)[0]->metaValue<std::string>(vdbnoise::meta::kParameters);
    EXPECT_EQ(nlohmann::json::parse(stored)["lod"], nlohmann::json::array({0, 1})) << stored;
    // Without --lod the scene has no "lod" key (its JSON is as before).
    cli("cloud --res 8 -o '" + path("plain.vdb") + "'");
    const auto plain = vdbnoise::readVdb(path("plain.vdb"));
    EXPECT_FALSE(
        nlohmann::json::parse((*plain)[0]->metaValue<std::string>(vdbnoise::meta::kParameters))
            .contains("lod"));
    // The stored scene, run again, gives the same grids.
    std::ofstream(path("scene.json")) << stored;
    cli("run '" + path("scene.json") + "' -o '" + path("run.vdb") + "'");
    expectSameGrids(grids, vdbnoise::readVdb(path("run.vdb")), "run");
    // A hand-written scene.
    std::ofstream(path("hand.json")) << R"({"command": "cloud", "res": 32, "lod": [0, 1]})";
    cli("run '" + path("hand.json") + "' -o '" + path("hand.vdb") + "'");
    expectSameGrids(grids, vdbnoise::readVdb(path("hand.vdb")), "hand-written scene");
}

TEST_F(CliLod, NvdbOfCloudMarbleAndCurlIsValidAndConvertsBackToTheSameVoxels)
{
    const std::pair<std::string, std::string> commands[] = {
        {"cloud", "cloud --res 32 --lod 0-2"},
        {"marble", "marble --res 24"},
        {"curl", "field --noise curl --res 24 --lod 0-1"},
    };
    for (const auto& [name, command] : commands) {
        cli(command + " -o '" + path(name + ".vdb") + "'");
        cli(command + " -o '" + path(name + ".nvdb") + "'");
        const auto validate = runShell("nanovdb_validate -v '" + path(name + ".nvdb") + "'");
        EXPECT_EQ(validate.exitCode, 0) << name << ": " << validate.out << validate.err;
        EXPECT_EQ(validate.out.find("fail"), std::string::npos) << validate.out;
        const auto convert = runShell("nanovdb_convert -f '" + path(name + ".nvdb") + "' '" +
                                      path(name + "_back.vdb") + "'");
        ASSERT_EQ(convert.exitCode, 0) << name << ": " << convert.out << convert.err;
        const auto vdb = vdbnoise::readVdb(path(name + ".vdb"));
        expectSameGrids(vdb, vdbnoise::readVdb(path(name + "_back.vdb")),
                        name + " via nanovdb_convert");
        expectSameGrids(vdb, vdbnoise::readNvdb(path(name + ".nvdb")), name + " via readNvdb");
    }
    // Quantised types are valid files too (their accuracy is TestNano's).
    for (const char* type : {"fp16", "fp8", "fp4", "fpn"}) {
        const std::string file = path(std::string("cloud_") + type + ".nvdb");
        cli(std::string("cloud --res 32 --lod 0-1 --nano-type ") + type + " -o '" + file + "'");
        const auto validate = runShell("nanovdb_validate '" + file + "'");
        EXPECT_EQ(validate.exitCode, 0) << type << ": " << validate.out << validate.err;
        const auto info = vdbnoise::readNvdbInfo(file);
        ASSERT_EQ(info.size(), 2u);
        EXPECT_EQ(info[1].name, "density_level_1");
        EXPECT_EQ(info[0].valueType, type);
    }
}

TEST_F(CliLod, SceneNanoTypeIsCheckedAgainstTheOutputItRunsWith)
{
    // The scene's own output (none, or a .vdb) is replaced by -o before the nano type is checked.
    std::ofstream(path("none.json")) << R"({"command": "cloud", "res": 32, "lod": [0, 1],
                                            "nano_type": "fp16"})";
    std::ofstream(path("vdb.json")) << R"({"command": "cloud", "res": 32, "output": "x.vdb",
                                           "nano_type": "fp8"})";
    cli("run '" + path("none.json") + "' -o '" + path("none.nvdb") + "'");
    cli("run '" + path("vdb.json") + "' -o '" + path("vdb.nvdb") + "'");
    const auto none = vdbnoise::readNvdbInfo(path("none.nvdb"));
    ASSERT_EQ(none.size(), 2u);
    EXPECT_EQ(none[1].name, "density_level_1");
    EXPECT_EQ(none[0].valueType, "fp16");
    const auto vdb = vdbnoise::readNvdbInfo(path("vdb.nvdb"));
    ASSERT_EQ(vdb.size(), 1u);
    EXPECT_EQ(vdb[0].valueType, "fp8");
    // Run as written, the .vdb output and the nano type still disagree.
    const auto r = runCli("run '" + path("vdb.json") + "' --quiet");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.err.find("nano type applies to .nvdb outputs only, not 'x.vdb'"), std::string::npos)
        << r.err;
}

/// The output of a command with the given paths replaced by FILE.
std::string withoutPaths(std::string text, const std::vector<std::string>& paths)
{
    for (const std::string& p : paths) {
        for (size_t at = text.find(p); at != std::string::npos; at = text.find(p))
            text.replace(at, p.size(), "FILE");
    }
    return text;
}

TEST_F(CliLod, InfoAndSliceReadNvdbLikeVdb)
{
    cli("marble --res 24 --lod 0-1 -o '" + path("m.vdb") + "'");
    cli("marble --res 24 --lod 0-1 -o '" + path("m.nvdb") + "'");
    const auto vdbJson = runCli("info --json '" + path("m.vdb") + "'");
    const auto nanoJson = runCli("info --json '" + path("m.nvdb") + "'");
    ASSERT_EQ(vdbJson.exitCode, 0) << vdbJson.err;
    ASSERT_EQ(nanoJson.exitCode, 0) << nanoJson.err;
    const auto a = nlohmann::json::parse(vdbJson.out), b = nlohmann::json::parse(nanoJson.out);
    ASSERT_EQ(a["grids"].size(), 4u);
    ASSERT_EQ(b["grids"].size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        const auto& ga = a["grids"][i];
        const auto& gb = b["grids"][i];
        EXPECT_EQ(ga["name"], gb["name"]);
        EXPECT_EQ(ga["active_voxel_count"], gb["active_voxel_count"]) << ga.dump();
        EXPECT_EQ(ga["voxel_size"], gb["voxel_size"]);
        EXPECT_EQ(ga["index_bbox"], gb["index_bbox"]);
        EXPECT_EQ(ga["min"], gb["min"]);
        EXPECT_EQ(ga["max"], gb["max"]);
        // The same keys, less the metadata a .nvdb cannot hold.
        for (auto it = gb.begin(); it != gb.end(); ++it)
            EXPECT_TRUE(ga.contains(it.key())) << it.key();
    }
    EXPECT_EQ(b["grids"][0]["type"], "float");
    EXPECT_EQ(b["grids"][1]["type"], "vec3f");

    const auto text = runCli("info '" + path("m.nvdb") + "'");
    ASSERT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("density_level_1"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("color_level_0"), std::string::npos) << text.out;

    for (const char* grid : {"density_level_0", "color_level_1", "all"}) {
        const std::string args = std::string(" --grid ") + grid + " -o '";
        const auto sv = runCli("slice '" + path("m.vdb") + "'" + args + path("v.exr") + "'");
        const auto sn = runCli("slice '" + path("m.nvdb") + "'" + args + path("n.exr") + "'");
        if (std::string(grid) == "all") {
            // The two levels have different transforms: refused alike.
            EXPECT_NE(sv.exitCode, 0);
            EXPECT_NE(sn.exitCode, 0);
            EXPECT_EQ(withoutPaths(sv.err, {path("m.vdb")}),
                      withoutPaths(sn.err, {path("m.nvdb")}));
            continue;
        }
        ASSERT_EQ(sv.exitCode, 0) << sv.err;
        ASSERT_EQ(sn.exitCode, 0) << sn.err;
        EXPECT_EQ(withoutPaths(sv.out, {path("v.exr")}), withoutPaths(sn.out, {path("n.exr")}))
            << grid;
    }
}

}  // namespace

/// The stored scene (vdbnoise_parameters) of a .vdb's first grid.
nlohmann::json storedScene(const std::string& path)
{
    const auto grids = vdbnoise::readVdb(path);
    return nlohmann::json::parse((*grids)[0]->metaValue<std::string>(vdbnoise::meta::kParameters));
}

TEST_F(CliLod, BricksOfANanoSceneMergeIntoItsNvdbAndMergedScenesMakeTheirFile)
{
    // A scene meant for an fp16 pyramid, made as two .vdb bricks: they keep its nano type, and
    // merge makes the file the scene makes in one process.
    std::ofstream(path("sky.json")) << R"({"command": "cloud", "res": 64, "lod": [0, 1],
                                           "nano_type": "fp16", "output": "sky.nvdb"})";
    cli("run '" + path("sky.json") + "' -o '" + path("whole.nvdb") + "'");
    for (int k = 0; k < 2; ++k) {
        cli("run '" + path("sky.json") + "' --brick " + std::to_string(k) + "/2 -o '" +
            path("p" + std::to_string(k) + ".vdb") + "'");
    }
    const std::string parts = "'" + path("p0.vdb") + "' '" + path("p1.vdb") + "'";
    const auto merge = runCli("merge " + parts + " -o '" + path("merged.nvdb") + "'");
    ASSERT_EQ(merge.exitCode, 0) << merge.err;
    EXPECT_TRUE(fileBytes(path("merged.nvdb")) == fileBytes(path("whole.nvdb")));
    EXPECT_EQ(vdbnoise::readNvdbInfo(path("merged.nvdb"))[0].valueType, "fp16");

    // Merged into a .vdb with --half and no compression: the stored scene says so (and no
    // longer names a nano type), and run makes the same file again.
    const auto mergeVdb =
        runCli("merge " + parts + " -o '" + path("merged.vdb") + "' --half --compression none");
    ASSERT_EQ(mergeVdb.exitCode, 0) << mergeVdb.err;
    const nlohmann::json scene = storedScene(path("merged.vdb"));
    EXPECT_EQ(scene["half"], true) << scene.dump();
    EXPECT_EQ(scene["compression"], "none");
    EXPECT_FALSE(scene.contains("nano_type"));
    std::ofstream(path("merged.json")) << scene.dump();
    cli("run '" + path("merged.json") + "' -o '" + path("again.vdb") + "'");
    const nlohmann::json again = storedScene(path("again.vdb"));
    EXPECT_EQ(again["half"], true);
    EXPECT_EQ(again["compression"], "none");
    expectSameGrids(vdbnoise::readVdb(path("merged.vdb")), vdbnoise::readVdb(path("again.vdb")),
                    "merged vs run");

    // Half-float bricks make no .nvdb, as a half-float run makes none.
    for (int k = 0; k < 2; ++k) {
        cli("cloud --res 64 --half --brick " + std::to_string(k) + "/2 -o '" +
            path("h" + std::to_string(k) + ".vdb") + "'");
    }
    const auto half = runCli("merge '" + path("h0.vdb") + "' '" + path("h1.vdb") + "' -o '" +
                             path("h.nvdb") + "'");
    EXPECT_NE(half.exitCode, 0);
    EXPECT_NE(half.err.find("half floats"), std::string::npos) << half.err;
    EXPECT_FALSE(std::ifstream(path("h.nvdb")).good());
}

TEST_F(CliLod, InfoShowsEachLevelsMetadataAndReadsFilesByTheirContent)
{
    cli("field --noise curl --res 32 --lod 0-1 -o '" + path("curl.vdb") + "'");
    const auto json = runCli("info --json '" + path("curl.vdb") + "'");
    ASSERT_EQ(json.exitCode, 0) << json.err;
    const auto grids = nlohmann::json::parse(json.out)["grids"];
    for (const auto& g : grids) {
        const auto& ours = g["vdbnoise"];
        const int level = g["name"].get<std::string>().back() - '0';
        EXPECT_EQ(ours["lod_level"], level) << ours.dump();
        EXPECT_DOUBLE_EQ(ours["voxel_size"].get<double>(), std::ldexp(1.0 / 32, level));
    }
    EXPECT_TRUE(grids[0]["vdbnoise"].contains("max_speed")) << grids[0].dump();
    const auto text = runCli("info '" + path("curl.vdb") + "'");
    EXPECT_NE(text.out.find("lod level 1, max speed "), std::string::npos) << text.out;

    // ".NVDB" writes NanoVDB too; a NanoVDB file named .vdb and a VDB file named .nvdb read by
    // what they hold.
    cli("cloud --res 16 -o '" + path("up.NVDB") + "'");
    EXPECT_TRUE(vdbnoise::isNvdbFile(path("up.NVDB")));
    runShell("cp '" + path("up.NVDB") + "' '" + path("nano.vdb") + "'");
    cli("cloud --res 16 -o '" + path("plain.vdb") + "'");
    runShell("cp '" + path("plain.vdb") + "' '" + path("plain.nvdb") + "'");
    for (const char* name : {"nano.vdb", "plain.nvdb"}) {
        const auto r = runCli(std::string("info '") + path(name) + "'");
        EXPECT_EQ(r.exitCode, 0) << name << ": " << r.err;
        EXPECT_NE(r.out.find("active voxels"), std::string::npos) << r.out;
    }

    // nanovdb_convert's files carry a partial checksum by default, or none: both read.
    for (const char* mode : {"partial", "none"}) {
        const std::string file = path(std::string("conv_") + mode + ".nvdb");
        const auto convert = runShell("nanovdb_convert -f -c " + std::string(mode) + " '" +
                                      path("plain.vdb") + "' '" + file + "'");
        ASSERT_EQ(convert.exitCode, 0) << convert.out << convert.err;
        const auto r = runCli("info '" + file + "'");
        EXPECT_EQ(r.exitCode, 0) << mode << ": " << r.err;
        expectSameGrids(vdbnoise::readVdb(path("plain.vdb")), vdbnoise::readNvdb(file), mode);
    }

    // More threads than cores: the same file, without TBB's warning.
    const auto many = runCli("cloud --res 16 --threads 64 --quiet -o '" + path("t.vdb") + "'");
    EXPECT_EQ(many.exitCode, 0);
    EXPECT_EQ(many.err, "");
    expectSameGrids(vdbnoise::readVdb(path("plain.vdb")), vdbnoise::readVdb(path("t.vdb")),
                    "64 threads");
}
