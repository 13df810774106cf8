// Scenes: typed parameters and their one table (JSON reader, writer, ranges), scene files of
// the previous format, the thread count kept by runScene, and writeVdb leaving its grids alone.

#include "TestUtil.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/vdb/VdbFile.h"
#include "vdbnoise/version.h"

#include <openvdb/openvdb.h>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

using namespace vdbnoise;

namespace {

class SceneTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        openvdb::initialize();
        char tmpl[] = "/tmp/vdbnoise_scene_XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        mDir = tmpl;
    }
    void TearDown() override { std::system(("rm -rf '" + mDir + "'").c_str()); }
    std::string path(const std::string& name) const { return mDir + "/" + name; }

    std::string mDir;
};

/// Replaces the version in a recorded "generator" by this build's.
std::string withThisVersion(std::string json)
{
    const std::string recorded = "\"generator\":\"vdbnoise 0.1.0\"";
    const size_t at = json.find(recorded);
    if (at != std::string::npos) {
        json.replace(at, recorded.size(),
                     std::string("\"generator\":\"vdbnoise ") + kVersionString + "\"");
    }
    return json;
}

/// Records, from the sampler's worker calls, the arena's concurrency, TBB's process-wide limit
/// and the threads it ran on.
class ThreadRecorder : public openvdb::util::NullInterrupter {
public:
    bool wasInterrupted(int) override
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mConcurrency.insert(tbb::this_task_arena::max_concurrency());
        mLimits.insert(
            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
        mThreads.insert(std::this_thread::get_id());
        return false;
    }
    std::set<int> mConcurrency;
    std::set<size_t> mLimits;
    std::set<std::thread::id> mThreads;
    std::mutex mMutex;
};

/// Changes every number of a parameter struct.
struct Bump {
    void operator()(const ParamInfo&, double& v) const { v = v * 0.5 + 0.125; }
    void operator()(const ParamInfo&, int& v) const { v = v > 1 ? v - 1 : v + 1; }
    void operator()(const ParamInfo&, uint32_t& v) const { v += 7; }
    template <typename T>
    void operator()(const ParamInfo&, T&) const
    {}
};
/// Collects the keys of a parameter struct.
struct Keys {
    std::vector<std::string>* keys;
    template <typename T>
    void operator()(const ParamInfo& info, T&) const
    {
        keys->push_back(info.key);
    }
};
}  // namespace

TEST(SceneFormat, FilesOfThePreviousVersionReadBackToTheSameJson)
{
    // vdbnoise_parameters of files written before scenes were typed (cloud, marble, Worley,
    // curl and pbrt turbulence fields): each parses, and sceneToJson gives the same text.
    const char* const recorded[] = {
        R"({"cloud":{"coverage":0.6,"density":2.0,"detail_frequency":12.0,"erosion":0.45,"frequency":4.0,"octave_bias":1.5,"octaves":8,"omega":0.5,"seed":3,"shape":"box"},"command":"cloud","compression":"blosc","generator":"vdbnoise 0.1.0","half":false,"max_memory_gib":0.0,"output":"cloudbox.vdb","res":24,"voxel_size":0.0})",
        R"({"command":"marble","compression":"blosc","generator":"vdbnoise 0.1.0","half":false,"marble":{"frequency":10.0,"octaves":8,"omega":0.5,"scale":1.0,"seed":0,"variation":0.2},"max_memory_gib":0.0,"output":"marble.vdb","res":24,"voxel_size":0.0})",
        R"({"command":"field","compression":"blosc","field":{"compat":"default","density":2.0,"feature":"F2","frequency":4.0,"high":1.0,"low":0.0,"metric":"manhattan","noise":"worley","octave_bias":1.5,"octaves":8,"omega":0.5,"scale":1.0,"seed":0,"variation":0.2},"generator":"vdbnoise 0.1.0","half":false,"max_memory_gib":0.0,"output":"worley.vdb","res":24,"voxel_size":0.0})",
        R"({"command":"field","compression":"blosc","field":{"amplitude":0.5,"compat":"default","density":1.0,"feature":"F1","frequency":4.0,"metric":"euclidean","noise":"curl","octave_bias":1.5,"octaves":8,"omega":0.4,"scale":1.0,"seed":0,"variation":0.2},"generator":"vdbnoise 0.1.0","half":false,"max_memory_gib":0.0,"output":"curl.vdb","res":24,"voxel_size":0.0})",
        R"({"command":"field","compression":"blosc","field":{"compat":"pbrt","density":1.0,"feature":"F1","frequency":4.0,"high":0.9,"low":0.1,"metric":"euclidean","noise":"turbulence","octave_bias":0.5,"octaves":8,"omega":0.5,"scale":1.0,"seed":0,"variation":0.2},"generator":"vdbnoise 0.1.0","half":false,"max_memory_gib":0.0,"output":"turb.vdb","res":24,"voxel_size":0.0})",
    };
    // Parameters added since (the world size; the cumulus recipe's billows, warp and edge; the
    // marble's vein density) are written with their defaults; every recorded key keeps its value.
    const std::set<std::string> added = {"/size", "/cloud/billow", "/cloud/billow_frequency",
                                         "/cloud/billow_octaves", "/cloud/billow_omega",
                                         "/cloud/edge", "/cloud/warp", "/marble/density",
                                         // shape files and animation (issue 12)
                                         "/cloud/shape_file", "/cloud/shape_grid", "/cloud/up",
                                         "/cloud/time", "/cloud/wind", "/field/time"};
    for (const char* json : recorded) {
        const nlohmann::json was = nlohmann::json::parse(withThisVersion(json));
        const std::string written = sceneToJson(parseScene(json));
        const nlohmann::json now = nlohmann::json::parse(written);
        const nlohmann::json patch = nlohmann::json::diff(was, now);
        for (const auto& op : patch) {
            EXPECT_EQ(op["op"], "add") << op.dump() << " in " << written;
            EXPECT_TRUE(added.count(op["path"].get<std::string>())) << op.dump();
        }
        EXPECT_EQ(sceneToJson(parseScene(written)), written);  // and it reads back to itself
    }
    const Scene cloud = parseScene(recorded[0]);
    ASSERT_EQ(cloud.kind(), VolumeKind::Cloud);
    EXPECT_EQ(std::get<CloudParams>(cloud.params).shape, CloudShape::Box);
    EXPECT_EQ(std::get<CloudParams>(cloud.params).fractal.seed, 3u);
    const Scene curl = parseScene(recorded[3]);
    ASSERT_EQ(curl.kind(), VolumeKind::Field);
    EXPECT_EQ(std::get<CurlNoise>(std::get<FieldVolumeParams>(curl.params).noise).amplitude, 0.5);
}

TEST(SceneFormat, EveryTableEntryIsReadAndWritten)
{
    // Change each number of a cloud through the table; the JSON carries it and reads it back.
    CloudParams cloud;
    cloud.shape = CloudShape::Sphere;
    visitParams(cloud, Bump{});
    const Scene scene{{}, cloud};
    const std::string json = sceneToJson(scene);
    std::vector<std::string> keys;
    visitParams(cloud, Keys{&keys});
    for (const std::string& key : keys)
        EXPECT_NE(json.find("\"" + key + "\":"), std::string::npos) << key;
    EXPECT_EQ(sceneToJson(parseScene(json)), json);
    const CloudParams back = std::get<CloudParams>(parseScene(json).params);
    EXPECT_EQ(back.fractal.maxOctaves, 7);
    EXPECT_EQ(back.fractal.seed, 7u);
    EXPECT_EQ(back.coverage, 0.8 * 0.5 + 0.125);
    EXPECT_EQ(back.shape, CloudShape::Sphere);
    // The thread count is a setting, not a result: never written.
    Scene threaded = scene;
    threaded.volume.threads = 3;
    EXPECT_EQ(sceneToJson(threaded), json);
}

TEST(SceneFormat, RangesComeFromTheTable)
{
    CloudParams cloud;
    cloud.coverage = 2;
    try {
        validate(Scene{{}, cloud});
        FAIL() << "coverage 2 accepted";
    } catch (const ParamError& e) {
        EXPECT_EQ(std::string(e.what()), "coverage must be in [0, 1], got 2");
        EXPECT_EQ(e.key(), "coverage");
        EXPECT_EQ(e.flag(), "--coverage");
    }
    cloud = CloudParams{};
    cloud.detailFrequency = 0;
    EXPECT_THROW(validate(Scene{{}, cloud}), ParamError);
    VolumeSettings volume;
    volume.maxMemoryGiB = -1;
    try {
        validate(Scene{volume, MarbleVolumeParams{}});
        FAIL() << "max memory -1 accepted";
    } catch (const ParamError& e) {
        EXPECT_EQ(e.flag(), "--max-memory");
        EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    }
    // Scene files report the key.
    try {
        parseScene(R"({"command": "cloud", "cloud": {"erosion": 1}})");
        FAIL() << "erosion 1 accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("erosion must be in [0, 1), got 1"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(parseScene(R"({"command": "cloud", "cloud": {"shape": "blob"}})"), ValueError);
}

TEST(SceneFormat, LibraryMessagesNameNoOption)
{
    // Library errors describe the value; the CLI adds its options.
    Scene scene;
    scene.volume.voxelSize = 1e-6;
    try {
        validate(scene);
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    }
    SamplerSettings settings;
    settings.voxelSize = 1.0 / 512;
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(511));
    settings.maxMemoryBytes = 1024;
    try {
        sampleField(*constantField(0.5), settings);
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("memory estimate"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
    }
}

TEST_F(SceneTest, RunSceneKeepsToTheThreadCount)
{
    // More threads than cores (the last count) raise TBB's process-wide limit for the run, or
    // the arena would get no more workers than cores; fewer leave it as it was.
    const size_t limit =
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    const int cores = tbb::info::default_concurrency();
    for (const int threads : {1, 2, 3, cores + 3}) {
        Scene scene;
        scene.volume.output = path("cloud.vdb");
        scene.volume.res = 64;  // 512 leaves: the interrupter is called every 64
        scene.volume.threads = threads;
        ThreadRecorder recorder;
        runScene(scene, &recorder);
        ASSERT_FALSE(recorder.mConcurrency.empty());
        EXPECT_EQ(recorder.mConcurrency, std::set<int>{threads}) << threads;
        EXPECT_EQ(recorder.mLimits, std::set<size_t>{threads > cores ? size_t(threads) : limit})
            << threads;
        EXPECT_EQ(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
                  limit)
            << "restored after " << threads;
        if (threads == 1) {
            EXPECT_EQ(recorder.mThreads, std::set<std::thread::id>{std::this_thread::get_id()});
        }
        EXPECT_LE(recorder.mThreads.size(), size_t(threads));
    }
    // 0: all cores, as the default arena has.
    Scene scene;
    scene.volume.output = path("cloud.vdb");
    scene.volume.res = 64;
    ThreadRecorder recorder;
    runScene(scene, &recorder);
    EXPECT_EQ(recorder.mConcurrency, std::set<int>{tbb::task_arena().max_concurrency()});
}

/// Records the starts, ends and percents an interrupter is told.
class PercentRecorder : public openvdb::util::NullInterrupter {
public:
    void start(const char*) override { ++mStarts; }
    void end() override { ++mEnds; }
    bool wasInterrupted(int percent) override
    {
        std::lock_guard<std::mutex> lock(mMutex);
        if (percent >= 0) mPercents.push_back(percent);
        return false;
    }
    int mStarts = 0, mEnds = 0;
    std::vector<int> mPercents;
    std::mutex mMutex;
};

TEST_F(SceneTest, ALodSceneReportsOneProgressOverAllItsLevels)
{
    // What the CLI's bar and Python's callback see: one run from 0 to 100, not one per level.
    Scene scene;
    scene.volume.output = path("lod.vdb");
    scene.volume.res = 64;
    scene.volume.threads = 1;  // the percents in order
    scene.volume.lod = {true, 0, 2};
    PercentRecorder recorder;
    runScene(scene, &recorder);
    EXPECT_EQ(recorder.mStarts, 1);
    EXPECT_EQ(recorder.mEnds, 1);
    ASSERT_FALSE(recorder.mPercents.empty());
    EXPECT_TRUE(std::is_sorted(recorder.mPercents.begin(), recorder.mPercents.end()));
    EXPECT_EQ(recorder.mPercents.back(), 100);
    EXPECT_EQ(std::count(recorder.mPercents.begin(), recorder.mPercents.end(), 100), 1);
}

TEST_F(SceneTest, WriteVdbLeavesItsGridsUntouched)
{
    SamplerSettings settings;
    settings.voxelSize = 1.0 / 16;
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(15));
    SamplerStats stats;
    openvdb::FloatGrid::Ptr grid = sampleField(*coordinateField(0), settings, &stats);
    grid->setName("density");
    stampMetadata(*grid, 42, stats, "{}");
    const openvdb::FloatGrid::ConstPtr before =
        openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid->deepCopyGrid());
    WriteOptions options;
    options.halfFloat = true;
    writeVdb(path("half.vdb"), {grid}, options);
    EXPECT_FALSE(grid->saveFloatAsHalf());
    EXPECT_EQ(grid->metaCount(), before->metaCount());
    EXPECT_EQ(grid->str(), before->str());
    EXPECT_EQ(grid->transform(), before->transform());
    // The file has the flag, and the metadata stamped.
    openvdb::io::File file(path("half.vdb"));
    file.open();
    const openvdb::GridBase::Ptr read = file.readGrid("density");
    file.close();
    EXPECT_TRUE(read->saveFloatAsHalf());
    EXPECT_EQ(read->metaValue<int64_t>(meta::kSeed), 42);
    EXPECT_EQ(read->metaValue<std::string>(meta::kParameters), "{}");
    EXPECT_EQ(read->metaValue<std::string>(meta::kGenerator),
              std::string("vdbnoise ") + kVersionString);
    EXPECT_EQ(read->metaValue<double>(meta::kOctaves), stats.octaves);
    EXPECT_EQ(read->metaValue<std::string>(meta::kStats), stats.toJson());
    // Without parameters, none are stamped.
    openvdb::FloatGrid::Ptr other = openvdb::FloatGrid::create();
    stampMetadata(*other, 1, stats);
    EXPECT_FALSE(other->getMetadata<openvdb::StringMetadata>(meta::kParameters));
}
