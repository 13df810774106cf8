// `vdbnoise cloud | marble | field | run` end to end: real files read back with OpenVDB and
// vdb_print, and bad input that must fail cleanly without leaving a file.

#include "TestUtil.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Statistics.h>

#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

using vdbnoise::test::runCli;
using vdbnoise::test::runShell;

namespace {

class CliVolume : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_cli_XXXXXX";
        mDir = mkdtemp(tmpl);
    }

    void TearDown() override { runShell("rm -rf '" + mDir + "'"); }

    std::string path(const std::string& name) const { return mDir + "/" + name; }

    std::vector<std::string> files() const
    {
        std::vector<std::string> names;
        if (DIR* d = opendir(mDir.c_str())) {
            while (dirent* e = readdir(d)) {
                const std::string n = e->d_name;
                if (n != "." && n != "..") names.push_back(n);
            }
            closedir(d);
        }
        return names;
    }

    std::string mDir;
};

openvdb::GridPtrVecPtr readAll(const std::string& file)
{
    openvdb::io::File f(file);
    f.open();
    auto grids = f.getGrids();
    f.close();
    return grids;
}

openvdb::GridBase::Ptr findGrid(const openvdb::GridPtrVecPtr& grids, const std::string& name)
{
    for (const auto& g : *grids)
        if (g->getName() == name) return g;
    return nullptr;
}

/// Checks what every density grid we write must be: values in [0, highest] (the volume's density
/// parameter: 1 for clouds and fields, the veins' 8 for marble).
void expectFogDensity(const openvdb::GridBase::Ptr& base, float highest = 1.0f)
{
    ASSERT_TRUE(base);
    EXPECT_EQ(base->getName(), "density");
    EXPECT_EQ(base->getGridClass(), openvdb::GRID_FOG_VOLUME);
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    ASSERT_TRUE(grid) << "density is not a FloatGrid";
    EXPECT_EQ(grid->background(), 0.0f);
    EXPECT_GT(grid->activeVoxelCount(), 0u);
    size_t bad = 0;
    for (auto it = grid->cbeginValueAll(); it; ++it) {
        const float v = *it;
        bad += !(v >= 0.0f && v <= highest);      // also false for NaN
        if (it.isValueOn()) bad += !(v > 1e-4f);  // pruned: tiny values are inactive
    }
    EXPECT_EQ(bad, 0u);
    for (const char* key : {"vdbnoise_generator", "vdbnoise_seed", "vdbnoise_parameters",
                            "vdbnoise_octaves", "vdbnoise_stats"}) {
        EXPECT_TRUE((*grid)[key]) << "missing metadata " << key;
    }
}

void expectVdbPrintReads(const std::string& file)
{
    const auto r = runShell("vdb_print -l '" + file + "'");
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_EQ(r.out.find("ERROR"), std::string::npos) << r.out;
    EXPECT_EQ(r.err.find("ERROR"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("density"), std::string::npos) << r.out;
}

void expectFailure(const vdbnoise::test::RunResult& r, const std::string& mention)
{
    EXPECT_NE(r.exitCode, 0);
    EXPECT_LT(r.exitCode, 128) << "killed by a signal";
    EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
}

}  // namespace

TEST_F(CliVolume, CloudWithDefaultsAndEveryShape)
{
    for (const char* shape : {"", "sphere", "box", "cumulus"}) {
        const std::string out = path(std::string("cloud") + shape + ".vdb");
        std::string args = "cloud --res 64 --quiet --stats -o '" + out + "'";
        if (*shape) args += std::string(" --shape ") + shape;
        const auto r = runCli(args);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_NE(r.out.find("voxels evaluated"), std::string::npos);
        EXPECT_NE(r.out.find("leaves skipped"), std::string::npos);
        auto grids = readAll(out);
        ASSERT_EQ(grids->size(), 1u);
        expectFogDensity((*grids)[0]);
        expectVdbPrintReads(out);
        const std::string params = (*grids)[0]->metaValue<std::string>("vdbnoise_parameters");
        EXPECT_NE(params.find("\"command\":\"cloud\""), std::string::npos) << params;
    }
}

TEST_F(CliVolume, MarbleWritesDensityAndColor)
{
    const std::string out = path("marble.vdb");
    const auto r = runCli("marble --res 48 --quiet -o '" + out + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto grids = readAll(out);
    ASSERT_EQ(grids->size(), 2u);
    expectFogDensity(findGrid(grids, "density"), 8.0f);  // marble --density, default 8
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(findGrid(grids, "density"));
    ASSERT_TRUE(density);
    EXPECT_EQ(density->activeVoxelCount(), 48ull * 48 * 48);  // a solid block
    auto color = openvdb::gridPtrCast<openvdb::Vec3SGrid>(findGrid(grids, "color"));
    ASSERT_TRUE(color);
    EXPECT_EQ(color->getName(), "color");
    EXPECT_EQ(color->activeVoxelCount(), density->activeVoxelCount());
    size_t bad = 0;
    for (auto it = color->cbeginValueOn(); it; ++it) {
        for (int c = 0; c < 3; ++c) bad += !((*it)[c] >= 0.29f && (*it)[c] <= 0.91f);
    }
    EXPECT_EQ(bad, 0u) << "marble colours lie in [0.30, 0.90]";
    // Dense where the colour is dark: the density at each voxel from the colour grid's value
    // there, from the rock's grey (pbrt's control colour (.58, .58, .6), × 1.5) at a quarter of
    // --density to the veins' (.2, .2, .33) at all of it, by the mean of the channels.
    const double rock = 1.5 * (0.58 + 0.58 + 0.6) / 3, vein = 1.5 * (0.2 + 0.2 + 0.33) / 3;
    double worst = 0, sum = 0, veins = 0;
    auto dacc = density->getConstAccessor();
    for (auto it = color->cbeginValueOn(); it; ++it) {
        const double mean = (double((*it)[0]) + (*it)[1] + (*it)[2]) / 3;
        const double dark = std::clamp((rock - mean) / (rock - vein), 0.0, 1.0);
        const double d = dacc.getValue(it.getCoord());
        worst = std::max(worst, std::fabs(d - 8.0 * (0.25 + 0.75 * dark)));
        sum += d;
        veins += dark > 0.5;
    }
    EXPECT_LT(worst, 1e-4) << "the density follows the colour's darkness";
    std::printf("marble: mean density %.3f, %.1f%% of the voxels darker than halfway\n",
                sum / double(color->activeVoxelCount()),
                100 * veins / double(color->activeVoxelCount()));
    EXPECT_GT(veins, 0.0) << "some veins";
    expectVdbPrintReads(out);
}

/// A scalar marble is pbrt's spline parameter t (docs/NOISE.md), which covers [0, 1], not one
/// of its colour's channels (each within [0.30, 0.90]).
TEST_F(CliVolume, FieldMarbleIsItsSplineParameter)
{
    const std::string out = path("marble_t.vdb");
    const auto r = runCli("field --noise marble --res 48 --quiet -o '" + out + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto grids = readAll(out);
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(findGrid(grids, "density"));
    ASSERT_TRUE(grid);
    float lo = 1, hi = 0;
    for (auto it = grid->cbeginValueOn(); it; ++it) lo = std::min(lo, *it), hi = std::max(hi, *it);
    EXPECT_LT(lo, 0.25f);  // below every channel's least, 0.30
    EXPECT_GT(hi, 0.95f);  // above every channel's most, 0.90
}

TEST_F(CliVolume, FieldForEveryNoise)
{
    for (const char* noise :
         {"perlin", "fbm", "turbulence", "windy", "wrinkled", "dots3d", "worley"}) {
        const std::string out = path(std::string(noise) + ".vdb");
        const auto r =
            runCli(std::string("field --noise ") + noise + " --res 32 --quiet -o '" + out + "'");
        ASSERT_EQ(r.exitCode, 0) << noise << ": " << r.err;
        auto grids = readAll(out);
        expectFogDensity((*grids)[0]);
    }
}

TEST_F(CliVolume, RunRegeneratesAFileFromItsOwnMetadata)
{
    const std::string first = path("first.vdb"), second = path("second.vdb");
    ASSERT_EQ(runCli("cloud --res 40 --seed 7 --coverage 0.7 --quiet -o '" + first + "'").exitCode,
              0);
    auto grids = readAll(first);
    const std::string scene = (*grids)[0]->metaValue<std::string>("vdbnoise_parameters");
    std::ofstream(path("scene.json")) << scene;
    const auto r = runCli("run '" + path("scene.json") + "' --quiet -o '" + second + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    auto a = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
    auto b = openvdb::gridPtrCast<openvdb::FloatGrid>((*readAll(second))[0]);
    ASSERT_TRUE(a->tree().hasSameTopology(b->tree()));
    size_t differ = 0;
    for (auto it = a->cbeginValueOn(); it; ++it) differ += b->tree().getValue(it.getCoord()) != *it;
    EXPECT_EQ(differ, 0u);
}

TEST_F(CliVolume, ThreadCountDoesNotChangeTheFile)
{
    const std::string one = path("t1.vdb"), two = path("t2.vdb");
    ASSERT_EQ(runCli("cloud --res 64 --threads 1 --quiet -o '" + one + "'").exitCode, 0);
    ASSERT_EQ(runCli("cloud --res 64 --threads 2 --quiet -o '" + two + "'").exitCode, 0);
    auto a = openvdb::gridPtrCast<openvdb::FloatGrid>((*readAll(one))[0]);
    auto b = openvdb::gridPtrCast<openvdb::FloatGrid>((*readAll(two))[0]);
    ASSERT_TRUE(a->tree().hasSameTopology(b->tree()));
    size_t differ = 0;
    for (auto it = a->cbeginValueOn(); it; ++it) differ += b->tree().getValue(it.getCoord()) != *it;
    EXPECT_EQ(differ, 0u);
}

TEST_F(CliVolume, CompressionAndHalfFloatOptions)
{
    for (const char* c : {"none", "blosc", "zip"}) {
        const std::string out = path(std::string("c_") + c + ".vdb");
        ASSERT_EQ(
            runCli(std::string("cloud --res 32 --quiet --compression ") + c + " -o '" + out + "'")
                .exitCode,
            0);
        expectFogDensity((*readAll(out))[0]);
    }
    const std::string half = path("half.vdb");
    ASSERT_EQ(runCli("cloud --res 32 --quiet --half -o '" + half + "'").exitCode, 0);
    auto grids = readAll(half);
    EXPECT_TRUE((*grids)[0]->saveFloatAsHalf());
    expectFogDensity((*grids)[0]);
}

TEST_F(CliVolume, BadInputFailsCleanlyWithoutAFile)
{
    const std::string out = path("bad.vdb");
    expectFailure(runCli("cloud --shape blob -o '" + out + "'"), "shape");
    expectFailure(runCli("cloud --res 0 -o '" + out + "'"), "res");
    expectFailure(runCli("cloud --res 1000000 -o '" + out + "'"), "res");
    expectFailure(runCli("cloud --res -5 -o '" + out + "'"), "res");
    expectFailure(runCli("cloud --coverage -0.5 -o '" + out + "'"), "coverage");
    expectFailure(runCli("cloud --coverage nan -o '" + out + "'"), "coverage");
    expectFailure(runCli("cloud --res 512 --max-memory 0.001 -o '" + out + "'"), "memory estimate");
    expectFailure(runCli("cloud -o /nonexistent/dir/cloud.vdb"), "cannot write");
    expectFailure(runCli("cloud -o '" + mDir + "/'"), "directory");
    expectFailure(runCli("field --noise nosuch -o '" + out + "'"), "nosuch");
    expectFailure(runCli("marble --scale 0 -o '" + out + "'"), "scale");

    std::ofstream(path("wrongtype.json"))
        << R"({"command": "cloud", "output": ")" << out << R"(", "cloud": {"coverage": "lots"}})";
    expectFailure(runCli("run '" + path("wrongtype.json") + "'"), "cloud.coverage");
    std::ofstream(path("unknown.json"))
        << R"({"command": "cloud", "output": "x.vdb", "colour": 1})";
    expectFailure(runCli("run '" + path("unknown.json") + "'"), "colour");
    std::ofstream(path("notjson.json")) << "this is not json";
    expectFailure(runCli("run '" + path("notjson.json") + "'"), "JSON");
    expectFailure(runCli("run '" + path("missing.json") + "'"), "no such file");

    std::vector<std::string> left = files();
    left.erase(std::remove_if(left.begin(), left.end(),
                              [](const std::string& n) {
                                  return n.size() > 5 && n.substr(n.size() - 5) == ".json";
                              }),
               left.end());
    EXPECT_TRUE(left.empty()) << "left behind: " << (left.empty() ? "" : left[0]);
}

TEST_F(CliVolume, InterruptedRunExits130AndLeavesNoFile)
{
    const std::string out = path("big.vdb");
    // SIGINT a run that takes over a second (res 1024: 1.3–1.7 s on 2 threads, where 512 now
    // takes 0.4 s and could end before the signal); the sampler checks the interrupter per 64
    // leaves. The signal is sent once the CLI catches SIGINT (bit 2
    // of SigCgt in /proc/PID/status), so a slow start on a loaded machine cannot race it.
    const auto r = runShell(
        "'" + std::string(VDBNOISE_CLI) + "' cloud --res 1024 --quiet -o '" + out +
        "' & pid=$!; for i in $(seq 1 400); do m=$(awk '/^SigCgt/{print $2}' /proc/$pid/status "
        "2>/dev/null); if [ -n \"$m\" ] && [ $(( 0x$m & 2 )) -ne 0 ]; then break; fi; sleep 0.05; "
        "done; sleep 0.3; kill -INT $pid; wait $pid");
    EXPECT_EQ(r.exitCode, 130) << r.err;
    EXPECT_TRUE(files().empty()) << "left behind: " << (files().empty() ? "" : files()[0]);
}
