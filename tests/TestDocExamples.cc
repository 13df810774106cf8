// The @code examples of the public headers, compiled and run as written there (only the checks
// are added), so that an example cannot drift from the real signatures or results. One test per
// header; a test that needs a file makes it with the examples before it, in a scratch directory
// that is the working directory while the test runs.

#include "TestUtil.h"

#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Batch.h"
#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Perlin.h"
#include "vdbnoise/noise/Worley.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/vdb/Slice.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <glm/geometric.hpp>

#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

using vdbnoise::test::fileBytes;

namespace {

bool fileExists(const std::string& path)
{
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

/// Runs each test in its own scratch directory, so the examples' relative file names work.
class DocExamples : public ::testing::Test {
protected:
    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_doc_XXXXXX";
        ASSERT_NE(::mkdtemp(tmpl), nullptr);
        mDir = tmpl;
        char cwd[4096];
        ASSERT_NE(::getcwd(cwd, sizeof(cwd)), nullptr);
        mOldDir = cwd;
        ASSERT_EQ(::chdir(mDir.c_str()), 0);
    }

    void TearDown() override
    {
        if (!mOldDir.empty()) {
            EXPECT_EQ(::chdir(mOldDir.c_str()), 0);
        }
        if (!mDir.empty()) {
            EXPECT_EQ(std::system(("rm -rf '" + mDir + "'").c_str()), 0);
        }
    }

private:
    std::string mDir, mOldDir;
};

/// The example of field/Field.h, returning its density field.
vdbnoise::FieldPtr fieldExample(double* value = nullptr, vdbnoise::Interval* bound = nullptr)
{
    using namespace vdbnoise;
    NoiseSpec spec;  // FBm, ω 0.5, at most 8 octaves
    spec.fractal.octaveBias = kGridOctaveBias;
    FieldPtr noise = noiseField(spec, 4.0);                  // noise space = 4 × world
    FieldPtr ball = sphereField(glm::dvec3(0.5), 0.4, 0.1);  // 1 inside, 0.1 soft edge
    FieldPtr density = clampField(mulField(affineField(noise, 0.5, 0.5), ball), 0.0, 1.0);
    double v = density->evaluate(glm::dvec3(0.5), 1.0 / 128);  // octaves of a 128³ grid
    Interval b = density->bound(Box{glm::dvec3(0.9), glm::dvec3(1.0)}, 1.0 / 128);  // [0, 0]
    if (value) *value = v;
    if (bound) *bound = b;
    return density;
}

/// The example of vdb/Sampler.h over the field of fieldExample.
openvdb::FloatGrid::Ptr samplerExample(vdbnoise::SamplerStats* statsOut = nullptr)
{
    const vdbnoise::FieldPtr density = fieldExample();
    vdbnoise::SamplerSettings settings;  // default: 128³ voxels over [0, 1]³
    settings.voxelSize = 1.0 / 64;       // here 64³
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(63));
    vdbnoise::SamplerStats stats;
    openvdb::FloatGrid::Ptr grid = vdbnoise::sampleField(*density, settings, &stats);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    // stats.leavesSkipped leaf regions were never allocated: their bound was <= settings.cutoff.
    if (statsOut) *statsOut = stats;
    return grid;
}

/// The example of vdb/Io.h: writes noise.vdb in the working directory.
openvdb::FloatGrid::Ptr ioExample()
{
    openvdb::FloatGrid::Ptr grid = samplerExample();
    vdbnoise::WriteOptions options;  // Blosc, full floats
    options.compression = vdbnoise::Compression::Zip;
    vdbnoise::writeVdb("noise.vdb", {grid}, options);  // temporary file, then rename
    return grid;
}

}  // namespace

TEST_F(DocExamples, PerlinAtAPoint)
{
    double n = vdbnoise::perlin(3.14, 42, 7);     // 0.13691995878400012, as pbrt and Perlin's Java
    double s = vdbnoise::perlin(3.14, 42, 7, 5);  // seed 5: the lattice shifted by whole cells
    // The float kernel on the exactly split coordinate: within 1e-5 of the double one, even at 1e9.
    double f = vdbnoise::perlin(glm::dvec3(1e9 + 0.25, 42, 7), vdbnoise::Precision::Float);

    EXPECT_EQ(n, 0.13691995878400012);
    EXPECT_NE(s, n);
    EXPECT_LE(std::fabs(s), vdbnoise::kPerlinBound);
    const double d = vdbnoise::perlin(glm::dvec3(1e9 + 0.25, 42, 7), vdbnoise::Precision::Double);
    EXPECT_NEAR(f, d, 1e-5);
    // 1e9 is a multiple of the period 256, so the point is the same as (0.25, 42, 7).
    EXPECT_EQ(d, vdbnoise::perlin(0.25, 42, 7));
}

TEST_F(DocExamples, FbmWithAFootprint)
{
    vdbnoise::FractalParams params;  // ω 0.5, at most 8 octaves, bias 0 (pbrt)
    const glm::dvec3 p(0.5, 1.25, 2.0);
    const glm::dvec3 dpdx(1.0 / 64, 0, 0), dpdy(0, 1.0 / 64, 0);  // a footprint of 1/64
    double n = vdbnoise::octaveCount(dpdx, dpdy, params);         // −1 − log2(1/64) = 5 octaves
    double v = vdbnoise::fbm(p, dpdx, dpdy, params);              // == fbmOctaves(p, n, params)
    double t = vdbnoise::turbulence(p, dpdx, dpdy, params);

    EXPECT_EQ(n, 5.0);
    EXPECT_EQ(v, vdbnoise::fbmOctaves(p, n, params));
    EXPECT_LE(std::fabs(v), vdbnoise::kPerlinBound * vdbnoise::fractalWeightSum(n, params.omega));
    EXPECT_EQ(t, vdbnoise::turbulenceOctaves(p, n, params));
    EXPECT_GE(t, 0.0);
    // A zero footprint is a point sample: all 8 octaves.
    EXPECT_EQ(vdbnoise::octaveCount(glm::dvec3(0), glm::dvec3(0), params), 8.0);
}

TEST_F(DocExamples, WorleyAtAPoint)
{
    vdbnoise::WorleyParams params;  // density 1, Euclidean, F1, seed 0
    params.feature = vdbnoise::WorleyFeature::F2MinusF1;
    const glm::dvec3 p(0.3, 1.7, -2.2);
    double v = vdbnoise::worley(p, params);  // F2 − F1 at p
    vdbnoise::WorleyResult r = vdbnoise::worleyNearest(p, 2, params);
    // v == r.distance[1] − r.distance[0]; r.nearestCube is the cell id of the nearest point.
    std::vector<glm::dvec3> pts = vdbnoise::worleyFeaturePoints(r.nearestCube, 1.0, 0);

    EXPECT_EQ(r.count, 2);
    EXPECT_EQ(v, r.distance[1] - r.distance[0]);
    EXPECT_GE(v, 0.0);
    // The nearest point is one of its cube's points; brute force over the cubes within ±3 finds
    // the same F1 (complete here: any point farther out is at least 2 away, more than F1).
    ASSERT_FALSE(pts.empty());
    double nearestInCube = std::numeric_limits<double>::infinity();
    for (const glm::dvec3& q : pts) nearestInCube = std::min(nearestInCube, glm::length(q - p));
    EXPECT_NEAR(nearestInCube, r.distance[0], 1e-12);
    double brute = std::numeric_limits<double>::infinity();
    const glm::i64vec3 home(0, 1, -3);
    for (int x = -3; x <= 3; ++x)
        for (int y = -3; y <= 3; ++y)
            for (int z = -3; z <= 3; ++z) {
                for (const glm::dvec3& q : vdbnoise::worleyFeaturePoints(
                         home + glm::i64vec3(x, y, z), params.density, params.seed)) {
                    brute = std::min(brute, glm::length(q - p));
                }
            }
    ASSERT_LT(brute, 2.0);
    EXPECT_NEAR(brute, r.distance[0], 1e-12);
}

TEST_F(DocExamples, BatchAtPoints)
{
    vdbnoise::NoiseSpec spec;  // FBm with pbrt's defaults
    const std::vector<glm::dvec3> points = {{0.1, 0.2, 0.3}, {4.5, 6.7, 8.9}};
    std::vector<double> values = vdbnoise::evaluateBatch(spec, points, vdbnoise::Precision::Double);
    // values[i] == vdbnoise::fbm(points[i], glm::dvec3(0), glm::dvec3(0), spec.fractal)

    ASSERT_EQ(values.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
        EXPECT_EQ(values[i], vdbnoise::fbm(points[i], glm::dvec3(0), glm::dvec3(0), spec.fractal));
    }
}

TEST_F(DocExamples, BuildingAField)
{
    double v = -1;
    vdbnoise::Interval b{-1, -1};
    const vdbnoise::FieldPtr density = fieldExample(&v, &b);

    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
    EXPECT_EQ(b.lo, 0.0);
    EXPECT_EQ(b.hi, 0.0);
    // Inside the ball the mask is 1: the value is the remapped FBm, clamped.
    EXPECT_GT(density->bound(vdbnoise::Box{glm::dvec3(0.45), glm::dvec3(0.55)}, 1.0 / 128).hi, 0.0);
}

TEST_F(DocExamples, FillingAGrid)
{
    vdbnoise::SamplerStats stats;
    const openvdb::FloatGrid::Ptr grid = samplerExample(&stats);
    const vdbnoise::FieldPtr density = fieldExample();

    EXPECT_EQ(grid->getName(), "density");
    EXPECT_GT(grid->activeVoxelCount(), 0u);
    EXPECT_GT(stats.leavesSkipped, 0u);  // the corners of the cube lie outside the ball
    EXPECT_EQ(stats.voxelsInDomain, 64u * 64u * 64u);
    // Every active voxel holds the field at its centre (float rounding apart).
    const double h = 1.0 / 64;
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        const glm::dvec3 centre = (glm::dvec3(c.x(), c.y(), c.z()) + 0.5) * h;
        ASSERT_NEAR(*it, density->evaluate(centre, h), 1e-6) << c;
        ASSERT_GT(*it, 1e-4f);
    }
}

TEST_F(DocExamples, WritingAFile)
{
    const openvdb::FloatGrid::Ptr grid = ioExample();

    ASSERT_TRUE(fileExists("noise.vdb"));
    const std::string first = fileBytes("noise.vdb");
    vdbnoise::WriteOptions options;
    options.compression = vdbnoise::Compression::Zip;
    vdbnoise::writeVdb("again.vdb", {grid}, options);
    EXPECT_EQ(fileBytes("again.vdb"), first);  // deterministic: same grids, same bytes
}

TEST_F(DocExamples, ReadingAFile)
{
    const openvdb::FloatGrid::Ptr written = ioExample();

    openvdb::initialize();
    openvdb::FloatGrid::Ptr density =
        openvdb::gridPtrCast<openvdb::FloatGrid>(vdbnoise::readVdbGrid("noise.vdb", "density"));
    std::vector<vdbnoise::GridInfo> info = vdbnoise::inspectVdb("noise.vdb");
    std::cout << vdbnoise::gridInfoText("noise.vdb", info);  // what `vdbnoise info` prints

    ASSERT_TRUE(density);
    EXPECT_EQ(density->activeVoxelCount(), written->activeVoxelCount());
    for (auto it = written->cbeginValueOn(); it; ++it) {
        ASSERT_EQ(density->tree().getValue(it.getCoord()), *it);
    }
    ASSERT_EQ(info.size(), 1u);
    EXPECT_EQ(info[0].name, "density");
    EXPECT_EQ(info[0].activeVoxelCount, written->activeVoxelCount());
}

TEST_F(DocExamples, SlicingAFile)
{
    ioExample();

    vdbnoise::SliceOptions options;  // grid "density", middle of its box
    options.axis = vdbnoise::SliceAxis::Y;
    options.png = true;  // also noise.png
    vdbnoise::SliceResult r = vdbnoise::writeSlice("noise.vdb", "noise.exr", options);
    std::cout << vdbnoise::describeSlice(r) << "\n";  // r.channels == {"density"}

    EXPECT_EQ(r.channels, std::vector<std::string>{"density"});
    EXPECT_EQ(r.axis, vdbnoise::SliceAxis::Y);
    EXPECT_TRUE(fileExists("noise.exr"));
    EXPECT_TRUE(fileExists("noise.png"));
    ASSERT_EQ(r.pngs.size(), 1u);
    EXPECT_EQ(r.pngs[0].path, "noise.png");
}

TEST_F(DocExamples, RunningAScene)
{
    vdbnoise::Scene scene;  // the default cloud (cumulus, 128³)
    scene.volume.output = "cloud.vdb";
    scene.volume.res = 64;
    std::get<vdbnoise::CloudParams>(scene.params).coverage = 0.7;
    vdbnoise::SceneResult r = vdbnoise::runScene(scene);  // as `vdbnoise cloud --res 64
                                                          //    --coverage 0.7 -o cloud.vdb`
    // Scene files: runScene(parseScene(json)) is `vdbnoise run`; sceneToJson(scene) is the JSON
    // stored in the file's vdbnoise_parameters metadata.

    EXPECT_GT(r.density.voxelsActive, 0u);
    ASSERT_TRUE(fileExists("cloud.vdb"));
    const std::vector<vdbnoise::GridInfo> info = vdbnoise::inspectVdb("cloud.vdb");
    ASSERT_EQ(info.size(), 1u);
    ASSERT_TRUE(info[0].parametersJson.has_value());
    vdbnoise::Scene resolved = scene;  // the metadata records the world size used
    resolved.volume.size = vdbnoise::worldSize(scene);
    EXPECT_EQ(*info[0].parametersJson, vdbnoise::sceneToJson(resolved));
    // The stored JSON regenerates the file byte for byte (`vdbnoise run`).
    const std::string first = fileBytes("cloud.vdb");
    ASSERT_EQ(std::remove("cloud.vdb"), 0);
    vdbnoise::runScene(vdbnoise::parseScene(*info[0].parametersJson));
    EXPECT_EQ(fileBytes("cloud.vdb"), first);
}
