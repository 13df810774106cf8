// Cloudscapes (vdbnoise cloudscape): the union field against point evaluation and dense sampling
// of its bounds, clouds inside the area on a common base, coverage (0 is clear sky, more covers
// more), a coverage map from PNG and from EXR deciding where clouds are, empty sky left
// unevaluated, the scene's JSON and metadata, and bad values.

#include "vdbnoise/Errors.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"

#include <OpenEXR/ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <png.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace vdbnoise;

namespace {

/// A small cloudscape: 1000 × 800 × 300 m, clouds of 200 m.
CloudscapeParams smallScape(double coverage = 0.7)
{
    CloudscapeParams p;
    p.extent = glm::dvec3(1000.0, 800.0, 300.0);
    p.cloudSize = 200.0;
    p.coverage = coverage;
    p.base = 60.0;
    return p;
}

std::string tempDir()
{
    static std::string dir;
    if (dir.empty()) {
        char name[] = "/tmp/vdbnoise-cloudscape-XXXXXX";
        dir = mkdtemp(name);
    }
    return dir;
}

/// Runs the cloudscape at res into a file and reads its density grid back.
openvdb::FloatGrid::Ptr runScape(const CloudscapeParams& p, int res, const std::string& name,
                                 SamplerStats* stats = nullptr)
{
    Scene scene{{}, p};
    scene.volume.res = res;
    scene.volume.output = tempDir() + "/" + name;
    const SceneResult r = runScene(scene);
    if (stats) *stats = r.density;
    openvdb::initialize();
    openvdb::io::File file(scene.volume.output);
    file.open();
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    file.close();
    return grid;
}

/// World bounding box of the active voxels (centres).
openvdb::BBoxd activeWorldBox(const openvdb::FloatGrid& grid)
{
    const openvdb::CoordBBox b = grid.evalActiveVoxelBoundingBox();
    return openvdb::BBoxd(grid.indexToWorld(b.min()), grid.indexToWorld(b.max()));
}

/// A width × height map: 0 where x < width/2, 1 elsewhere.
std::vector<float> halfMap(int width, int height)
{
    std::vector<float> v(size_t(width) * height);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i) v[size_t(j) * width + i] = i < width / 2 ? 0.0f : 1.0f;
    return v;
}

void writePng(const std::string& path, const std::vector<float>& v, int width, int height)
{
    std::vector<png_byte> bytes(v.size());
    for (size_t i = 0; i < v.size(); ++i) bytes[i] = png_byte(std::lround(v[i] * 255));
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = png_uint_32(width);
    image.height = png_uint_32(height);
    image.format = PNG_FORMAT_GRAY;
    ASSERT_TRUE(png_image_write_to_file(&image, path.c_str(), 0, bytes.data(), 0, nullptr));
}

void writeExr(const std::string& path, const std::vector<float>& v, int width, int height)
{
    std::vector<Imf::Rgba> pixels(v.size());
    for (size_t i = 0; i < v.size(); ++i) pixels[i] = Imf::Rgba(v[i], v[i], v[i], 1.0f);
    Imf::RgbaOutputFile file(path.c_str(), width, height, Imf::WRITE_RGBA);
    file.setFrameBuffer(pixels.data(), 1, size_t(width));
    file.writePixels(height);
}

}  // namespace

TEST(Cloudscape, LeavesEqualPointsAndBoundsHoldTheValues)
{
    const FieldPtr f = makeCloudscapeField(smallScape());
    const double h = 1.0 / 256;  // domain units: the extent over its longest side
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.8), uz(0.0, 0.3);
    int cloudy = 0, compared = 0;
    double values[kLeafVoxels];
    while (cloudy < 40 && compared < 4000) {
        const LeafPoints leaf{glm::dvec3(ux(rng), uy(rng), uz(rng)), h};
        ++compared;
        f->evaluateLeaf(leaf, values);
        bool any = false;
        for (double v : values) any = any || v > 0;
        if (!any && compared % 10 != 0) continue;  // every tenth empty leaf is checked too
        cloudy += any ? 1 : 0;
        for (int n = 0; n < kLeafVoxels; ++n) {
            const double v = f->evaluate(leaf.point(n), h);
            ASSERT_EQ(std::memcmp(&v, &values[n], sizeof v), 0)
                << "voxel " << n << " of the leaf at " << leaf.origin.x << " " << leaf.origin.y
                << " " << leaf.origin.z << ": " << v << " vs " << values[n];
        }
        double above[kLeafVoxels];
        f->evaluateLeafAbove(leaf, 0.01, above);
        for (int n = 0; n < kLeafVoxels; ++n) {
            if (values[n] > 0.01)
                ASSERT_EQ(above[n], values[n]) << n;
            else
                ASSERT_LE(above[n], 0.01) << n;
        }
    }
    EXPECT_EQ(cloudy, 40) << "leaves tried: " << compared;

    // Bounds over random boxes hold a dense sampling of each.
    std::uniform_real_distribution<double> w(0.002, 0.15);
    int nonzero = 0;
    for (int trial = 0; trial < 300; ++trial) {
        Box box;
        box.min = glm::dvec3(ux(rng), uy(rng), uz(rng));
        box.max = box.min + glm::dvec3(w(rng), w(rng), w(rng));
        const Interval b = f->bound(box, h);
        for (int i = 0; i <= 10; ++i)
            for (int j = 0; j <= 10; ++j)
                for (int k = 0; k <= 10; ++k) {
                    const glm::dvec3 p = box.min + (box.max - box.min) * glm::dvec3(i, j, k) / 10.0;
                    const double v = f->evaluate(p, h);
                    nonzero += v > 0 ? 1 : 0;
                    ASSERT_GE(v, b.lo) << trial;
                    ASSERT_LE(v, b.hi) << trial;
                }
    }
    EXPECT_GT(nonzero, 1000) << "the boxes should meet the clouds";
}

TEST(Cloudscape, CloudsStayInTheAreaOnOneBase)
{
    const CloudscapeParams p = smallScape();
    const openvdb::FloatGrid::Ptr grid = runScape(p, 200, "area.vdb");
    ASSERT_GT(grid->activeVoxelCount(), 1000u);
    const double voxel = grid->voxelSize()[0];
    EXPECT_DOUBLE_EQ(voxel, 1000.0 / 200);  // res voxels along the longest side
    const openvdb::BBoxd box = activeWorldBox(*grid);
    std::printf("active box (%.1f %.1f %.1f)..(%.1f %.1f %.1f) m, voxel %.2f m\n", box.min().x(),
                box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z(), voxel);
    EXPECT_GE(box.min().x(), 0.0);
    EXPECT_GE(box.min().y(), 0.0);
    EXPECT_LE(box.max().x(), p.extent.x);
    EXPECT_LE(box.max().y(), p.extent.y);
    EXPECT_LE(box.max().z(), p.extent.z);
    // Flat bases on the common altitude: nothing below it, and clouds reach down to it.
    EXPECT_GE(box.min().z(), p.base - voxel);
    EXPECT_LE(box.min().z(), p.base + 2 * voxel);
    // Several clouds: the active voxels spread over most of the area.
    EXPECT_GT(box.max().x() - box.min().x(), 0.5 * p.extent.x);
    // No NaN or Inf, values within [0, density].
    for (auto it = grid->cbeginValueOn(); it; ++it) {
        ASSERT_TRUE(std::isfinite(*it));
        ASSERT_GT(*it, 0.0f);
        ASSERT_LE(*it, float(p.cloud.density));
    }
}

TEST(Cloudscape, CoverageZeroIsClearSkyAndMoreCoversMore)
{
    SamplerStats clear;
    EXPECT_EQ(runScape(smallScape(0.0), 160, "clear.vdb", &clear)->activeVoxelCount(), 0u);
    EXPECT_EQ(clear.voxelsEvaluated, 0u) << "clear sky must cost no evaluation";
    uint64_t previous = 0;
    for (double coverage : {0.3, 0.6, 0.9}) {
        const uint64_t n = runScape(smallScape(coverage), 160, "cov.vdb")->activeVoxelCount();
        std::printf("coverage %.1f: %llu active voxels\n", coverage, (unsigned long long)n);
        EXPECT_GT(n, previous) << coverage;
        previous = n;
    }
}

TEST(Cloudscape, EmptySkyIsNotEvaluated)
{
    SamplerStats s;
    const openvdb::FloatGrid::Ptr grid = runScape(smallScape(0.5), 384, "sparse.vdb", &s);
    const double evaluated = double(s.voxelsEvaluated) / double(s.voxelsInDomain);
    const double perActive = double(s.voxelsEvaluated) / double(s.voxelsActive);
    std::printf(
        "evaluated %.1f%% of the domain, %.2f voxels per active voxel, %llu leaves "
        "skipped by bounds\n",
        100 * evaluated, perActive, (unsigned long long)s.leavesSkipped);
    EXPECT_LT(evaluated, 0.15);
    EXPECT_LT(perActive, 6.0);
}

TEST(Cloudscape, CoverageMapDecidesWhereCloudsAre)
{
    CloudscapeParams p = smallScape(1.0);
    const std::string png = tempDir() + "/half.png", exr = tempDir() + "/half.exr";
    writePng(png, halfMap(64, 32), 64, 32);
    writeExr(exr, halfMap(64, 32), 64, 32);
    p.coverageMap = png;
    const openvdb::FloatGrid::Ptr fromPng = runScape(p, 160, "png.vdb");
    p.coverageMap = exr;
    const openvdb::FloatGrid::Ptr fromExr = runScape(p, 160, "exr.vdb");
    ASSERT_GT(fromPng->activeVoxelCount(), 1000u);
    // The map's left half is clear: no cloud centre there, so nothing beyond one cloud's reach
    // (its size at most 1.4 cloud sizes, its centre at least 0.2 cells into the clear half).
    const openvdb::BBoxd box = activeWorldBox(*fromPng);
    std::printf("map: active x %.1f..%.1f of 0..%.0f m\n", box.min().x(), box.max().x(),
                p.extent.x);
    EXPECT_GT(box.min().x(), 0.5 * p.extent.x - 0.7 * kCloudscapeMaxSize * p.cloudSize);
    EXPECT_GT(box.max().x(), 0.75 * p.extent.x);
    // The same values from either format: the same grid.
    EXPECT_EQ(fromExr->activeVoxelCount(), fromPng->activeVoxelCount());
    for (auto it = fromPng->cbeginValueOn(); it; ++it)
        ASSERT_EQ(fromExr->tree().getValue(it.getCoord()), *it);

    p.coverageMap = tempDir() + "/missing.png";
    try {
        makeCloudscapeField(p);
        FAIL() << "a missing map was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
    }
    p.coverageMap = tempDir() + "/map.txt";
    EXPECT_THROW(makeCloudscapeField(p), ValueError);
}

TEST(Cloudscape, SceneJsonAndMetadataGiveTheSameScene)
{
    CloudscapeParams p = smallScape(0.6);
    p.cloud.fractal.seed = 9;
    p.cloud.billow = 0.2;
    const Scene scene{{}, p};
    const std::string json = sceneToJson(scene);
    EXPECT_NE(json.find("\"command\":\"cloudscape\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"extent\":[1000.0,800.0,300.0]"), std::string::npos) << json;
    EXPECT_EQ(sceneToJson(parseScene(json)), json);
    const CloudscapeParams back = std::get<CloudscapeParams>(parseScene(json).params);
    EXPECT_EQ(back.cloud.fractal.seed, 9u);
    EXPECT_EQ(back.cloud.billow, 0.2);
    EXPECT_EQ(back.extent, p.extent);

    // The file's metadata is a scene that makes the same grid again.
    const openvdb::FloatGrid::Ptr first = runScape(p, 128, "meta.vdb");
    const std::string recorded = first->metaValue<std::string>(meta::kParameters);
    Scene again = parseScene(recorded);
    again.volume.output = tempDir() + "/again.vdb";
    runScene(again);
    openvdb::io::File file(again.volume.output);
    file.open();
    auto second = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    file.close();
    ASSERT_EQ(second->activeVoxelCount(), first->activeVoxelCount());
    for (auto it = first->cbeginValueOn(); it; ++it)
        ASSERT_EQ(second->tree().getValue(it.getCoord()), *it);
    EXPECT_EQ(second->transform(), first->transform());
}

TEST(Cloudscape, BadValuesAreRefusedWithTheirName)
{
    const auto message = [](CloudscapeParams p, VolumeSettings v = {}) {
        try {
            validate(Scene{v, p});
        } catch (const ValueError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    CloudscapeParams p = smallScape();
    p.cloudSize = 900;
    EXPECT_NE(message(p).find("cloud size 900 m"), std::string::npos) << message(p);
    p = smallScape();
    p.base = 290;
    EXPECT_NE(message(p).find("base"), std::string::npos) << message(p);
    p = smallScape();
    p.extent.y = -5;
    EXPECT_NE(message(p).find("extent"), std::string::npos) << message(p);
    p = smallScape();
    p.coverage = 1.5;
    EXPECT_NE(message(p).find("coverage"), std::string::npos) << message(p);
    VolumeSettings sized;
    sized.size = 30;
    EXPECT_NE(message(smallScape(), sized).find("extent gives the world size"), std::string::npos);
    EXPECT_EQ(message(smallScape()), "");
}
