// Slices to OpenEXR (+ PNG previews), `vdbnoise info`, and safe reading of bad .vdb files
// (issue 5 parts 1-3). Grids are made here with OpenVDB directly and written with writeVdb;
// EXRs are read back with Imf::InputFile, PNGs with libpng, and `info --json` is checked
// against vdb_print and pyopenvdb.

#include "TestUtil.h"

#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Slice.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>
#include <gtest/gtest.h>
#include <png.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using vdbnoise::test::fileBytes;
using vdbnoise::test::runCli;
using vdbnoise::test::RunResult;
using vdbnoise::test::runShell;

namespace {

constexpr double kVoxel = 0.25;
const char* const kParameters = R"({"noise":"fbm","octaves":3.5,"frequency":2})";
const char* const kStats = R"({"leaves":12,"tiles":1})";

/// Density of the test ellipsoid at voxel (i, j, k); <= 0 outside.
double ellipsoid(int i, int j, int k)
{
    const double x = (i - 1) / 6.5, y = (j - 2) / 5.5, z = (k - 6.5) / 4.6;
    return 1.0 - (x * x + y * y + z * z);
}

/// The leaf-sized active tile of value 0.5 added to the density grid.
const openvdb::Coord kTileOrigin(16, 8, 8);
constexpr float kTileValue = 0.5f;

openvdb::math::Transform::Ptr voxelTransform()
{
    // Voxel centres at world (i + 0.5) h.
    auto xform = openvdb::math::Transform::createLinearTransform(kVoxel);
    xform->postTranslate(openvdb::Vec3d(0.5 * kVoxel));
    return xform;
}

openvdb::FloatGrid::Ptr makeDensity()
{
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->setTransform(voxelTransform());
    auto acc = grid->getAccessor();
    for (int i = -8; i <= 10; ++i)
        for (int j = -6; j <= 10; ++j)
            for (int k = 0; k <= 13; ++k) {
                const double v = ellipsoid(i, j, k);
                if (v > 0.0) acc.setValue(openvdb::Coord(i, j, k), float(v));
            }
    grid->tree().addTile(1, kTileOrigin, kTileValue, true);
    grid->insertMeta(vdbnoise::meta::kGenerator, openvdb::StringMetadata("vdbnoise test"));
    grid->insertMeta(vdbnoise::meta::kSeed, openvdb::Int64Metadata(42));
    grid->insertMeta(vdbnoise::meta::kParameters, openvdb::StringMetadata(kParameters));
    grid->insertMeta(vdbnoise::meta::kOctaves, openvdb::DoubleMetadata(3.5));
    grid->insertMeta(vdbnoise::meta::kStats, openvdb::StringMetadata(kStats));
    return grid;
}

openvdb::Vec3SGrid::Ptr makeColor(const openvdb::FloatGrid& density)
{
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("color");
    grid->setTransform(voxelTransform());
    auto acc = grid->getAccessor();
    for (auto it = density.cbeginValueOn(); it; ++it) {
        if (!it.isVoxelValue()) continue;
        const openvdb::Coord c = it.getCoord();
        acc.setValue(c, openvdb::Vec3s(0.5f + 0.01f * c.x(), 0.3f + 0.02f * c.y(), 0.03f * c.z()));
    }
    // One voxel outside the density's box, so that the union of the boxes is larger.
    acc.setValue(openvdb::Coord(-10, -7, 0), openvdb::Vec3s(1.0f, 0.0f, 0.5f));
    return grid;
}

/// The test files, written once per test process into a temporary directory.
struct Files {
    std::string dir;
    std::string scene;      ///< density + color, Blosc
    std::string sceneZip;   ///< density + color, zip
    std::string sceneNone;  ///< density + color, uncompressed
    std::string gap;        ///< FloatGrid "sdf", background -1, two clusters with a gap in z
    std::string empty;      ///< FloatGrid "density" without active voxels, background 0.25
    openvdb::FloatGrid::Ptr density;
    openvdb::Vec3SGrid::Ptr color;
    openvdb::FloatGrid::Ptr sdf;

    Files()
    {
        openvdb::initialize();
        char tmpl[] = "/tmp/vdbnoise_slice_XXXXXX";
        dir = ::mkdtemp(tmpl);
        density = makeDensity();
        color = makeColor(*density);
        scene = dir + "/scene.vdb";
        sceneZip = dir + "/scene_zip.vdb";
        sceneNone = dir + "/scene_none.vdb";
        vdbnoise::writeVdb(scene, {density, color});
        vdbnoise::writeVdb(sceneZip, {density, color}, {vdbnoise::Compression::Zip, false});
        vdbnoise::writeVdb(sceneNone, {density, color}, {vdbnoise::Compression::None, false});

        sdf = openvdb::FloatGrid::create(-1.0f);
        sdf->setName("sdf");
        sdf->setTransform(voxelTransform());
        for (int i = 0; i <= 3; ++i)
            for (int j = 0; j <= 2; ++j) {
                for (int k : {0, 1, 8, 9})
                    sdf->tree().setValue(openvdb::Coord(i, j, k), float(i + 10 * j + 100 * k));
            }
        gap = dir + "/gap.vdb";
        vdbnoise::writeVdb(gap, {sdf});

        auto none = openvdb::FloatGrid::create(0.25f);
        none->setName("density");
        none->setGridClass(openvdb::GRID_FOG_VOLUME);
        none->setTransform(voxelTransform());
        empty = dir + "/empty.vdb";
        vdbnoise::writeVdb(empty, {none});
    }
    ~Files() { fs::remove_all(dir); }
};

const Files& files()
{
    static Files instance;
    return instance;
}

/// An EXR read back: data window, every channel as floats, and the header.
struct Exr {
    Imf::Header header;
    Imath::Box2i window;
    int width = 0, height = 0;
    std::map<std::string, std::vector<float>> channels;

    float at(const std::string& channel, int px, int py) const
    {
        return channels.at(channel)[size_t(py - window.min.y) * width + (px - window.min.x)];
    }
};

Exr readExr(const std::string& path)
{
    Imf::InputFile file(path.c_str());
    Exr exr;
    exr.header = file.header();
    exr.window = file.header().dataWindow();
    exr.width = exr.window.max.x - exr.window.min.x + 1;
    exr.height = exr.window.max.y - exr.window.min.y + 1;
    Imf::FrameBuffer frameBuffer;
    for (auto it = file.header().channels().begin(); it != file.header().channels().end(); ++it) {
        EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
        auto& data = exr.channels[it.name()];
        data.assign(size_t(exr.width) * exr.height, -12345.0f);
        frameBuffer.insert(it.name(), Imf::Slice::Make(Imf::FLOAT, data.data(), exr.window));
    }
    file.setFrameBuffer(frameBuffer);
    file.readPixels(exr.window.min.y, exr.window.max.y);
    return exr;
}

/// The voxel shown at EXR pixel (px, py), as documented in Slice.h.
openvdb::Coord voxelAt(vdbnoise::SliceAxis axis, int k, int px, int py)
{
    switch (axis) {
        case vdbnoise::SliceAxis::X: return {k, px, -py};
        case vdbnoise::SliceAxis::Y: return {px, k, -py};
        case vdbnoise::SliceAxis::Z: return {px, -py, k};
    }
    return {};
}

/// The expected data window (min x, min y, max x, max y) of a slice of box.
std::array<int, 4> expectedWindow(vdbnoise::SliceAxis axis, const openvdb::CoordBBox& box)
{
    const int u = axis == vdbnoise::SliceAxis::X ? 1 : 0;
    const int v = axis == vdbnoise::SliceAxis::Z ? 1 : 2;
    return {box.min()[u], -box.max()[v], box.max()[u], -box.min()[v]};
}

int axisOf(vdbnoise::SliceAxis axis)
{
    return int(axis);
}

const vdbnoise::SliceAxis kAxes[3] = {vdbnoise::SliceAxis::X, vdbnoise::SliceAxis::Y,
                                      vdbnoise::SliceAxis::Z};

vdbnoise::SliceOptions options(vdbnoise::SliceAxis axis, std::optional<int> index,
                               const std::string& grid, bool png = false)
{
    vdbnoise::SliceOptions o;
    o.axis = axis;
    o.index = index;
    o.grid = grid;
    o.png = png;
    return o;
}

void expectWindow(const Exr& exr, const std::array<int, 4>& w)
{
    EXPECT_EQ(exr.window.min.x, w[0]);
    EXPECT_EQ(exr.window.min.y, w[1]);
    EXPECT_EQ(exr.window.max.x, w[2]);
    EXPECT_EQ(exr.window.max.y, w[3]);
    EXPECT_EQ(exr.header.displayWindow(), exr.window);
}

/// Entries of dir, for checking that nothing (no partial or temporary file) was left behind.
std::vector<std::string> listDir(const std::string& dir)
{
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

// ---- library: slice values, windows, attributes ----------------------------------------------

TEST(SliceExr, ScalarSliceEqualsVoxelsOnEveryAxis)
{
    const Files& f = files();
    const openvdb::CoordBBox box = f.density->evalActiveVoxelBoundingBox();
    const std::string out = f.dir + "/scalar.exr";
    auto acc = f.density->getConstAccessor();
    for (const auto axis : kAxes) {
        const int a = axisOf(axis);
        size_t nonzeroOnAxis = 0;
        // x = 10 lies in the gap between the ellipsoid and the tile: a plane of background.
        for (const int k : {box.min()[a], (box.min()[a] + box.max()[a]) / 2, box.max()[a], 10}) {
            const vdbnoise::SliceResult r =
                vdbnoise::writeSlice(f.scene, out, options(axis, k, "density"));
            const Exr exr = readExr(out);
            expectWindow(exr, expectedWindow(axis, box));
            ASSERT_EQ(exr.channels.size(), 1u);
            ASSERT_TRUE(exr.channels.count("density"));
            EXPECT_EQ(r.index, k);
            size_t pixels = 0, nonzero = 0, mismatches = 0;
            for (int py = exr.window.min.y; py <= exr.window.max.y; ++py)
                for (int px = exr.window.min.x; px <= exr.window.max.x; ++px) {
                    const float expected = acc.getValue(voxelAt(axis, k, px, py));
                    const float got = exr.at("density", px, py);
                    ++pixels;
                    nonzero += got != 0.0f;
                    mismatches += got != expected;
                }
            std::printf(
                "  %s = %d: window [%d, %d]..[%d, %d] (%d x %d), %zu pixels, %zu non-zero, "
                "%zu differ from the grid\n",
                vdbnoise::sliceAxisName(axis), k, exr.window.min.x, exr.window.min.y,
                exr.window.max.x, exr.window.max.y, exr.width, exr.height, pixels, nonzero,
                mismatches);
            EXPECT_EQ(mismatches, 0u);
            nonzeroOnAxis += nonzero;
        }
        EXPECT_GT(nonzeroOnAxis, 0u);
    }
}

TEST(SliceExr, VectorSliceHasRgbChannelsEqualToVoxels)
{
    const Files& f = files();
    const openvdb::CoordBBox box = f.color->evalActiveVoxelBoundingBox();
    const std::string out = f.dir + "/vector.exr";
    auto acc = f.color->getConstAccessor();
    for (const auto axis : kAxes) {
        const int a = axisOf(axis);
        const int k = (box.min()[a] + box.max()[a]) / 2;
        const vdbnoise::SliceResult r =
            vdbnoise::writeSlice(f.scene, out, options(axis, k, "color"));
        EXPECT_EQ(r.channels, (std::vector<std::string>{"color.R", "color.G", "color.B"}));
        const Exr exr = readExr(out);
        expectWindow(exr, expectedWindow(axis, box));
        ASSERT_EQ(exr.channels.size(), 3u);
        size_t mismatches = 0, nonzero = 0;
        for (int py = exr.window.min.y; py <= exr.window.max.y; ++py)
            for (int px = exr.window.min.x; px <= exr.window.max.x; ++px) {
                const openvdb::Vec3s v = acc.getValue(voxelAt(axis, k, px, py));
                const char* names[3] = {"color.R", "color.G", "color.B"};
                for (int c = 0; c < 3; ++c) mismatches += exr.at(names[c], px, py) != v[c];
                nonzero += v != openvdb::Vec3s(0.0f);
            }
        std::printf("  %s = %d: %d x %d pixels, %zu non-zero voxels, %zu channel values differ\n",
                    vdbnoise::sliceAxisName(axis), k, exr.width, exr.height, nonzero, mismatches);
        EXPECT_EQ(mismatches, 0u);
        EXPECT_GT(nonzero, 0u);
    }
}

TEST(SliceExr, AllGridsShareTheUnionWindowAndCarryMetadata)
{
    const Files& f = files();
    openvdb::CoordBBox box = f.density->evalActiveVoxelBoundingBox();
    box.expand(f.color->evalActiveVoxelBoundingBox());
    const std::string out = f.dir + "/all.exr";
    const vdbnoise::SliceResult r =
        vdbnoise::writeSlice(f.scene, out, options(vdbnoise::SliceAxis::Y, 2, "all"));
    EXPECT_EQ(r.grids, (std::vector<std::string>{"density", "color"}));
    const Exr exr = readExr(out);
    expectWindow(exr, expectedWindow(vdbnoise::SliceAxis::Y, box));
    std::printf("  union box [%d %d %d]..[%d %d %d] -> window [%d, %d]..[%d, %d]; %zu channels\n",
                box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(),
                box.max().z(), exr.window.min.x, exr.window.min.y, exr.window.max.x,
                exr.window.max.y, exr.channels.size());
    for (const char* c : {"density", "color.R", "color.G", "color.B"})
        EXPECT_TRUE(exr.channels.count(c)) << c;

    const Imf::Header& h = exr.header;
    const auto* seed = h.findTypedAttribute<Imf::IntAttribute>("density.vdbnoise_seed");
    const auto* params = h.findTypedAttribute<Imf::StringAttribute>("density.vdbnoise_parameters");
    const auto* octaves = h.findTypedAttribute<Imf::DoubleAttribute>("density.vdbnoise_octaves");
    const auto* stats = h.findTypedAttribute<Imf::StringAttribute>("density.vdbnoise_stats");
    const auto* generator =
        h.findTypedAttribute<Imf::StringAttribute>("density.vdbnoise_generator");
    const auto* cls = h.findTypedAttribute<Imf::StringAttribute>("density.class");
    const auto* colorName = h.findTypedAttribute<Imf::StringAttribute>("color.name");
    const auto* axis = h.findTypedAttribute<Imf::StringAttribute>("vdbnoise_slice_axis");
    const auto* index = h.findTypedAttribute<Imf::IntAttribute>("vdbnoise_slice_index");
    const auto* world = h.findTypedAttribute<Imf::DoubleAttribute>("vdbnoise_slice_world");
    const auto* voxel = h.findTypedAttribute<Imf::V3dAttribute>("vdbnoise_voxel_size");
    const auto* gridVoxel = h.findTypedAttribute<Imf::V3dAttribute>("density.voxel_size");
    ASSERT_TRUE(seed && params && octaves && stats && generator && cls && colorName && axis &&
                index && world && voxel && gridVoxel);
    std::printf(
        "  attributes: seed %d, octaves %g, parameters %s, class '%s', axis %s, index %d, "
        "world %g, voxel size %g\n",
        seed->value(), octaves->value(), params->value().c_str(), cls->value().c_str(),
        axis->value().c_str(), index->value(), world->value(), voxel->value().x);
    EXPECT_EQ(seed->value(), 42);
    EXPECT_EQ(params->value(), kParameters);
    EXPECT_EQ(stats->value(), kStats);
    EXPECT_EQ(octaves->value(), 3.5);
    EXPECT_EQ(generator->value(), "vdbnoise test");
    EXPECT_EQ(cls->value(), "fog volume");
    EXPECT_EQ(colorName->value(), "color");
    EXPECT_EQ(axis->value(), "y");
    EXPECT_EQ(index->value(), 2);
    EXPECT_DOUBLE_EQ(world->value(), 2.5 * kVoxel);
    EXPECT_EQ(voxel->value(), Imath::V3d(kVoxel, kVoxel, kVoxel));
    EXPECT_EQ(gridVoxel->value(), Imath::V3d(kVoxel, kVoxel, kVoxel));
}

TEST(SliceExr, WorldCoordinateSelectsTheVoxelContainingIt)
{
    const Files& f = files();
    const std::string out = f.dir + "/world.exr";
    for (const int k : {2, 5, 9}) {
        for (const double frac : {0.01, 0.5, 0.99}) {
            vdbnoise::SliceOptions o = options(vdbnoise::SliceAxis::Z, std::nullopt, "density");
            o.world = (k + frac) * kVoxel;  // voxel k covers world [k h, (k + 1) h]
            const vdbnoise::SliceResult r = vdbnoise::writeSlice(f.scene, out, o);
            std::printf("  world z = %g -> index %d (voxel centre %g)\n", *o.world, r.index,
                        r.world);
            EXPECT_EQ(r.index, k);
            EXPECT_DOUBLE_EQ(r.world, (k + 0.5) * kVoxel);
        }
    }
}

TEST(SliceExr, DefaultIndexIsTheMiddleOfTheActiveBox)
{
    const Files& f = files();
    const openvdb::CoordBBox box = f.density->evalActiveVoxelBoundingBox();
    const vdbnoise::SliceResult r = vdbnoise::writeSlice(
        f.scene, f.dir + "/default.exr", options(vdbnoise::SliceAxis::Z, std::nullopt, "density"));
    const int expected = int(std::floor((box.min().z() + box.max().z()) / 2.0));
    std::printf("  z range [%d, %d] -> default index %d\n", box.min().z(), box.max().z(), r.index);
    EXPECT_EQ(r.index, expected);
}

// ---- library: PNG previews -------------------------------------------------------------------

namespace {

struct Png {
    int width = 0, height = 0, components = 0;
    std::vector<unsigned char> pixels;
};

Png readPng(const std::string& path)
{
    const std::string bytes = fileBytes(path);
    EXPECT_GE(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << "PNG signature";
    png_image image;
    std::memset(&image, 0, sizeof(image));
    image.version = PNG_IMAGE_VERSION;
    Png png;
    if (!png_image_begin_read_from_file(&image, path.c_str())) {
        ADD_FAILURE() << "libpng: " << image.message;
        return png;
    }
    png.components = (image.format & PNG_FORMAT_FLAG_COLOR) ? 3 : 1;
    EXPECT_FALSE(image.format & PNG_FORMAT_FLAG_ALPHA);
    image.format = png.components == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    png.width = int(image.width);
    png.height = int(image.height);
    png.pixels.resize(PNG_IMAGE_SIZE(image));
    EXPECT_TRUE(png_image_finish_read(&image, nullptr, png.pixels.data(), 0, nullptr))
        << image.message;
    return png;
}

int expectedLevel(double v, double low, double high)
{
    if (!(high > low)) return 0;
    return int(std::clamp(std::round((v - low) * 255.0 / (high - low)), 0.0, 255.0));
}

}  // namespace

TEST(SlicePng, GrayscalePreviewMapsTheSliceMinMaxLinearly)
{
    const Files& f = files();
    const std::string out = f.dir + "/preview.exr";
    const vdbnoise::SliceResult r =
        vdbnoise::writeSlice(f.scene, out, options(vdbnoise::SliceAxis::Z, 8, "density", true));
    ASSERT_EQ(r.pngs.size(), 1u);
    EXPECT_EQ(r.pngs[0].path, f.dir + "/preview.png");
    const Exr exr = readExr(out);
    const Png png = readPng(r.pngs[0].path);
    EXPECT_EQ(png.width, exr.width);
    EXPECT_EQ(png.height, exr.height);
    EXPECT_EQ(png.components, 1);
    const auto& values = exr.channels.at("density");
    const double lo = *std::min_element(values.begin(), values.end());
    const double hi = *std::max_element(values.begin(), values.end());
    EXPECT_EQ(r.pngs[0].low, lo);
    EXPECT_EQ(r.pngs[0].high, hi);
    size_t wrong = 0;
    for (size_t i = 0; i < values.size() && i < png.pixels.size(); ++i) {
        wrong += png.pixels[i] != expectedLevel(values[i], lo, hi);
    }
    const std::string line = vdbnoise::describeSlice(r);
    std::printf("  %s\n  %d x %d gray PNG, [%g, %g] -> [0, 255], %zu levels wrong\n", line.c_str(),
                png.width, png.height, lo, hi, wrong);
    EXPECT_EQ(wrong, 0u);
    EXPECT_NE(line.find("[0, 255]"), std::string::npos);
    EXPECT_EQ(line.find('\n'), std::string::npos);
}

TEST(SlicePng, AllGridsWriteOnePreviewEachRgbForVectors)
{
    const Files& f = files();
    const std::string out = f.dir + "/both.exr";
    const vdbnoise::SliceResult r =
        vdbnoise::writeSlice(f.scene, out, options(vdbnoise::SliceAxis::X, 1, "all", true));
    ASSERT_EQ(r.pngs.size(), 2u);
    EXPECT_EQ(r.pngs[0].path, f.dir + "/both.density.png");
    EXPECT_EQ(r.pngs[1].path, f.dir + "/both.color.png");
    const Exr exr = readExr(out);
    const Png rgb = readPng(r.pngs[1].path);
    EXPECT_EQ(rgb.components, 3);
    EXPECT_EQ(rgb.width, exr.width);
    EXPECT_EQ(rgb.height, exr.height);
    const char* names[3] = {"color.R", "color.G", "color.B"};
    double lo = 1e30, hi = -1e30;
    for (const char* n : names)
        for (const float v : exr.channels.at(n))
            lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
    size_t wrong = 0;
    for (size_t i = 0; i < size_t(exr.width) * exr.height; ++i)
        for (int c = 0; c < 3; ++c)
            wrong += rgb.pixels[i * 3 + c] != expectedLevel(exr.channels.at(names[c])[i], lo, hi);
    std::printf("  %s\n  %d x %d RGB PNG, components [%g, %g] -> [0, 255], %zu levels wrong\n",
                vdbnoise::describeSlice(r).c_str(), rgb.width, rgb.height, lo, hi, wrong);
    EXPECT_EQ(r.pngs[1].low, lo);
    EXPECT_EQ(r.pngs[1].high, hi);
    EXPECT_EQ(wrong, 0u);
}

// ---- library: empty regions and empty grids --------------------------------------------------

TEST(SliceEmpty, PlaneWithoutActiveVoxelsIsAValidImageOfBackground)
{
    const Files& f = files();
    const std::string out = f.dir + "/gap.exr";
    for (const int k : {4, 5}) {
        const vdbnoise::SliceResult r =
            vdbnoise::writeSlice(f.gap, out, options(vdbnoise::SliceAxis::Z, k, "sdf"));
        const Exr exr = readExr(out);
        expectWindow(exr,
                     expectedWindow(vdbnoise::SliceAxis::Z, f.sdf->evalActiveVoxelBoundingBox()));
        const auto& v = exr.channels.at("sdf");
        const size_t background = size_t(std::count(v.begin(), v.end(), -1.0f));
        std::printf("  z = %d (gap): %d x %d pixels, %zu equal to the background -1; %s\n", k,
                    exr.width, exr.height, background, vdbnoise::describeSlice(r).c_str());
        EXPECT_EQ(background, v.size());
        EXPECT_FALSE(r.emptyGrids);
    }
    // Beside the gap the same window holds the voxels.
    vdbnoise::writeSlice(f.gap, out, options(vdbnoise::SliceAxis::Z, 8, "sdf"));
    const Exr exr = readExr(out);
    EXPECT_EQ(exr.at("sdf", 3, -2), 3 + 20 + 800);
}

TEST(SliceEmpty, GridWithoutActiveVoxelsIsOnePixelOfBackground)
{
    const Files& f = files();
    const std::string out = f.dir + "/empty.exr";
    for (const auto axis : kAxes) {
        const vdbnoise::SliceResult r =
            vdbnoise::writeSlice(f.empty, out, options(axis, std::nullopt, "density", true));
        const Exr exr = readExr(out);
        expectWindow(exr, {0, 0, 0, 0});
        ASSERT_EQ(exr.channels.at("density").size(), 1u);
        std::printf("  %s: %s\n", vdbnoise::sliceAxisName(axis),
                    vdbnoise::describeSlice(r).c_str());
        EXPECT_EQ(exr.at("density", 0, 0), 0.25f);
        EXPECT_TRUE(r.emptyGrids);
        const Png png = readPng(r.pngs.at(0).path);
        EXPECT_EQ(png.width, 1);
        EXPECT_EQ(png.height, 1);
    }
    // Any index is accepted: there is no range to be outside of.
    EXPECT_NO_THROW(
        vdbnoise::writeSlice(f.empty, out, options(vdbnoise::SliceAxis::Z, 1000, "density")));
}

// ---- library: errors -------------------------------------------------------------------------

TEST(SliceErrors, LibraryErrorsNameTheProblemAndLeaveNothingBehind)
{
    const Files& f = files();
    const std::string out = f.dir + "/err/out.exr";
    fs::create_directories(f.dir + "/err");
    const openvdb::CoordBBox box = f.density->evalActiveVoxelBoundingBox();
    const auto expectThrow = [&](const vdbnoise::SliceOptions& o, const std::string& mention,
                                 const std::string& output) {
        std::string message;
        try {
            vdbnoise::writeSlice(f.scene, output, o);
        } catch (const std::exception& e) {
            message = e.what();
        }
        std::printf("  -> %s\n", message.c_str());
        EXPECT_NE(message.find(mention), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos);
        EXPECT_TRUE(listDir(f.dir + "/err").empty());
    };
    const std::string range = "outside the grid's z range [" + std::to_string(box.min().z()) +
                              ", " + std::to_string(box.max().z()) + "]";
    expectThrow(options(vdbnoise::SliceAxis::Z, 300, "density"), "index 300 is " + range, out);
    expectThrow(options(vdbnoise::SliceAxis::Z, box.min().z() - 1, "density"), range, out);
    vdbnoise::SliceOptions world = options(vdbnoise::SliceAxis::Z, std::nullopt, "density");
    world.world = 100.0;
    expectThrow(world, range, out);
    world.index = 3;
    expectThrow(world, "not both", out);
    expectThrow(options(vdbnoise::SliceAxis::Z, 3, "nope"), "no grid 'nope'", out);
    expectThrow(options(vdbnoise::SliceAxis::Z, 3, "nope"), "grids: density, color", out);
    expectThrow(options(vdbnoise::SliceAxis::Z, 3, "density"), "nonexistent",
                "/nonexistent/dir/x.exr");
    expectThrow(options(vdbnoise::SliceAxis::Z, 3, "density"), "is a directory", f.dir + "/err");
}

// ---- info ------------------------------------------------------------------------------------

namespace {

/// Active voxel counts per grid as vdb_print -l reports them.
std::map<std::string, long long> vdbPrintCounts(const std::string& path)
{
    const RunResult r = runShell("vdb_print -l '" + path + "'");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::map<std::string, long long> counts;
    std::string name;
    std::istringstream in(r.out);
    const std::regex nameLine("^Name: (.*)$"), countLine("Number of active voxels: +([0-9,]+)");
    for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (std::regex_search(line, m, nameLine)) name = m[1];
        if (std::regex_search(line, m, countLine)) {
            std::string digits = m[1];
            digits.erase(std::remove(digits.begin(), digits.end(), ','), digits.end());
            counts[name] = std::stoll(digits);
        }
    }
    return counts;
}

}  // namespace

TEST(InfoJson, AgreesWithVdbPrintPyopenvdbAndTheGrids)
{
    const Files& f = files();
    const RunResult r = runCli("info --json '" + f.scene + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json doc = nlohmann::json::parse(r.out);
    ASSERT_EQ(doc.at("grids").size(), 2u);
    EXPECT_EQ(doc.at("file"), f.scene);

    const auto printed = vdbPrintCounts(f.scene);
    const RunResult py = runShell(
        "/usr/bin/python3 -c \"import sys, pyopenvdb as v\n"
        "for g in v.readAll(sys.argv[1])[0]:\n"
        "    b = g.evalActiveVoxelBoundingBox()\n"
        "    mm = g.evalMinMax() if g.valueTypeName == 'float' else (0, 0)\n"
        "    print(g.name, g.activeVoxelCount(), *b[0], *b[1], repr(mm[0]), repr(mm[1]))\" '" +
        f.scene + "'");
    ASSERT_EQ(py.exitCode, 0) << py.err;
    std::map<std::string, std::vector<std::string>> pyRows;
    std::istringstream pin(py.out);
    for (std::string line; std::getline(pin, line);) {
        std::istringstream ls(line);
        std::vector<std::string> fields;
        for (std::string w; ls >> w;) fields.push_back(w);
        if (!fields.empty()) pyRows[fields[0]] = fields;
    }

    const std::map<std::string, openvdb::GridBase::Ptr> grids = {{"density", f.density},
                                                                 {"color", f.color}};
    for (const auto& g : doc.at("grids")) {
        const std::string name = g.at("name");
        const auto& grid = grids.at(name);
        const long long count = g.at("active_voxel_count");
        const auto& row = pyRows.at(name);
        std::printf(
            "  %s: info %lld, vdb_print %lld, pyopenvdb %s, OpenVDB %llu active voxels; "
            "bbox [%d %d %d]..[%d %d %d]; min %s max %s mean %s; memory %llu bytes\n",
            name.c_str(), count, printed.at(name), row.at(1).c_str(),
            static_cast<unsigned long long>(grid->activeVoxelCount()),
            int(g["index_bbox"]["min"][0]), int(g["index_bbox"]["min"][1]),
            int(g["index_bbox"]["min"][2]), int(g["index_bbox"]["max"][0]),
            int(g["index_bbox"]["max"][1]), int(g["index_bbox"]["max"][2]), g["min"].dump().c_str(),
            g["max"].dump().c_str(), g["mean"].dump().c_str(),
            static_cast<unsigned long long>(g.at("memory_bytes")));
        EXPECT_EQ(count, printed.at(name));
        EXPECT_EQ(count, std::stoll(row.at(1)));
        EXPECT_EQ(static_cast<unsigned long long>(count), grid->activeVoxelCount());
        const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(g["index_bbox"]["min"][a], box.min()[a]);
            EXPECT_EQ(g["index_bbox"]["max"][a], box.max()[a]);
            EXPECT_EQ(std::stoi(row.at(2 + a)), box.min()[a]);
            EXPECT_EQ(std::stoi(row.at(5 + a)), box.max()[a]);
            // Voxel i covers world [i h, (i + 1) h].
            EXPECT_DOUBLE_EQ(g["world_bbox"]["min"][a].get<double>(), box.min()[a] * kVoxel);
            EXPECT_DOUBLE_EQ(g["world_bbox"]["max"][a].get<double>(), (box.max()[a] + 1) * kVoxel);
            EXPECT_DOUBLE_EQ(g["voxel_size"][a].get<double>(), kVoxel);
        }
        EXPECT_EQ(g.at("memory_bytes").get<unsigned long long>(),
                  vdbnoise::readVdbGrid(f.scene, name)->memUsage());
    }

    const auto& d = doc.at("grids").at(0);
    EXPECT_EQ(d.at("type"), "float");
    EXPECT_EQ(d.at("class"), "fog volume");
    EXPECT_EQ(d.at("min").get<double>(), std::stod(pyRows.at("density").at(8)));
    EXPECT_EQ(d.at("max").get<double>(), std::stod(pyRows.at("density").at(9)));
    // Mean over voxels: the ellipsoid's values (as floats) plus the tile's 512 voxels.
    double sum = 0.0;
    long long n = 0;
    for (int i = -8; i <= 10; ++i)
        for (int j = -6; j <= 10; ++j)
            for (int k = 0; k <= 13; ++k) {
                const double v = ellipsoid(i, j, k);
                if (v > 0.0) sum += double(float(v)), ++n;
            }
    sum += 512.0 * kTileValue;
    n += 512;
    EXPECT_NEAR(d.at("mean").get<double>(), sum / double(n), 1e-12);
    EXPECT_EQ(d.at("active_tile_count"), 1);
    EXPECT_EQ(d.at("vdbnoise").at("seed"), 42);
    EXPECT_EQ(d.at("vdbnoise").at("octaves"), 3.5);
    EXPECT_EQ(d.at("vdbnoise").at("generator"), "vdbnoise test");
    EXPECT_EQ(d.at("vdbnoise").at("parameters"), nlohmann::json::parse(kParameters));
    EXPECT_EQ(d.at("vdbnoise").at("stats"), nlohmann::json::parse(kStats));
    const auto& c = doc.at("grids").at(1);
    EXPECT_EQ(c.at("type"), "vec3s");
    EXPECT_TRUE(c.at("vector").get<bool>());
    EXPECT_EQ(c.at("values_of"), "magnitude");
    EXPECT_TRUE(c.at("vdbnoise").empty());
    // |(1, 0, 0.5)| of the extra voxel is the largest magnitude.
    EXPECT_NEAR(c.at("max").get<double>(), std::sqrt(1.25), 1e-7);
}

TEST(InfoText, DescribesEveryGridAndEmptyGrids)
{
    const Files& f = files();
    const RunResult r = runCli("info '" + f.scene + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::printf("%s", r.out.c_str());
    for (const char* s : {"2 grids", "density: float, fog volume, voxel size 0.25", "color: vec3s",
                          "active voxels", "index bbox", "world bbox", "value min", "|value| min",
                          "seed 42", "octaves 3.5", "parameters {", "memory"}) {
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
    }
    const RunResult e = runCli("info --json '" + f.empty + "'");
    ASSERT_EQ(e.exitCode, 0) << e.err;
    const auto doc = nlohmann::json::parse(e.out);
    const auto& g = doc.at("grids").at(0);
    std::printf("  empty grid: active %s, bbox %s, min %s\n",
                g["active_voxel_count"].dump().c_str(), g["index_bbox"].dump().c_str(),
                g["min"].dump().c_str());
    EXPECT_EQ(g.at("active_voxel_count"), 0);
    EXPECT_TRUE(g.at("index_bbox").is_null());
    EXPECT_TRUE(g.at("min").is_null());
}

// ---- CLI: slice ------------------------------------------------------------------------------

TEST(SliceCli, WritesTheExrAndPrintsOneLine)
{
    const Files& f = files();
    const std::string out = f.dir + "/cli/slice.exr";
    fs::create_directories(f.dir + "/cli");
    const RunResult r = runCli("slice '" + f.scene + "' -o '" + out + "' --png");
    std::printf("  exit %d: %s", r.exitCode, r.out.c_str());
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
    for (const char* s :
         {"wrote", "z slice at index 8", "grid density", "window [", "slice.png", "-> [0, 255]"}) {
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
    }
    EXPECT_EQ(listDir(f.dir + "/cli"), (std::vector<std::string>{"slice.exr", "slice.png"}));
    EXPECT_EQ(readExr(out).channels.count("density"), 1u);

    const RunResult all =
        runCli("slice '" + f.scene + "' -o '" + out + "' --grid all --axis x --world 0.3");
    std::printf("  exit %d: %s", all.exitCode, all.out.c_str());
    ASSERT_EQ(all.exitCode, 0) << all.err;
    EXPECT_NE(all.out.find("x slice at index 1"), std::string::npos);
    EXPECT_EQ(readExr(out).channels.size(), 4u);

    const RunResult neg = runCli("slice '" + f.scene + "' -o '" + out + "' --axis y --index -3");
    std::printf("  exit %d: %s", neg.exitCode, neg.out.c_str());
    EXPECT_EQ(neg.exitCode, 0) << neg.err;
    EXPECT_NE(neg.out.find("y slice at index -3"), std::string::npos);
}

// ---- CLI: bad input --------------------------------------------------------------------------

namespace {

/// Checks a failed run: exit code in [1, 127], one stderr line "vdbnoise: error: ..." naming
/// mention, and the output directory still empty.
void expectCleanFailure(const RunResult& r, const std::string& mention, const std::string& outDir)
{
    std::printf("  exit %d: %s", r.exitCode, r.err.c_str());
    EXPECT_GT(r.exitCode, 0);
    EXPECT_LT(r.exitCode, 128) << "killed by a signal";
    EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos)
        << "expected '" << mention << "' in " << r.err;
    EXPECT_TRUE(listDir(outDir).empty())
        << "left behind: " << (listDir(outDir).empty() ? "" : listDir(outDir)[0]);
}

/// Runs info and slice on a bad file and checks that both fail cleanly.
void expectBothFail(const std::string& input, const std::string& mention, const std::string& outDir)
{
    expectCleanFailure(runCli("info '" + input + "'"), mention, outDir);
    expectCleanFailure(runCli("slice '" + input + "' -o '" + outDir + "/out.exr' --png --grid all"),
                       mention, outDir);
}

struct BadDir {
    std::string dir;
    explicit BadDir(const std::string& name) : dir(files().dir + "/" + name)
    {
        fs::create_directories(dir + "/out");
    }
    std::string out() const { return dir + "/out"; }
};

}  // namespace

TEST(SliceBadInput, MissingDirectoryEmptyAndNotAVdb)
{
    const BadDir d("basic");
    expectBothFail(d.dir + "/missing.vdb", "does not exist", d.out());
    expectBothFail(d.out(), "is a directory", d.out());
    writeBytes(d.dir + "/empty.vdb", "");
    expectBothFail(d.dir + "/empty.vdb", "is empty", d.out());
    writeBytes(d.dir + "/text.vdb", "this is not an OpenVDB file\n");
    expectBothFail(d.dir + "/text.vdb", "not a VDB file", d.out());
    writeBytes(d.dir + "/short.vdb", " BD");
    expectBothFail(d.dir + "/short.vdb", "not a VDB file", d.out());
}

TEST(SliceBadInput, TruncatedFilesAreReportedForEveryCompression)
{
    const BadDir d("truncated");
    const Files& f = files();
    for (const std::string& src : {f.scene, f.sceneZip, f.sceneNone}) {
        const std::string bytes = fileBytes(src);
        for (const size_t cut : {size_t(12), bytes.size() * 2 / 5, bytes.size() - 1}) {
            std::printf("  %s cut to %zu of %zu bytes\n", fs::path(src).filename().c_str(), cut,
                        bytes.size());
            writeBytes(d.dir + "/cut.vdb", bytes.substr(0, cut));
            expectBothFail(d.dir + "/cut.vdb", "is corrupt or truncated", d.out());
        }
    }
}

TEST(SliceBadInput, BitFlippedFilesNeverCrash)
{
    const BadDir d("flipped");
    const Files& f = files();
    // The file version right after the magic number, made older than any OpenVDB file format.
    std::string bytes = fileBytes(f.scene);
    bytes[8] = char(bytes[8] ^ 0x5a);
    writeBytes(d.dir + "/version.vdb", bytes);
    expectBothFail(d.dir + "/version.vdb", "is corrupt or truncated", d.out());

    // Random damage all over the file: every run must end cleanly, without a signal. A flip in
    // raw voxel values is undetectable (the format has no checksums) and reads as a valid file.
    std::mt19937 rng(5);
    int detected = 0, accepted = 0;
    for (const std::string& src : {f.scene, f.sceneZip, f.sceneNone}) {
        const std::string original = fileBytes(src);
        for (int trial = 0; trial < 12; ++trial) {
            std::string damaged = original;
            const size_t at = 8 + rng() % (damaged.size() - 8);
            const size_t len = trial % 2 ? 1 : 48;
            for (size_t i = at; i < std::min(at + len, damaged.size()); ++i)
                damaged[i] = char(rng());
            writeBytes(d.dir + "/flip.vdb", damaged);
            const RunResult r = runCli("slice '" + d.dir + "/flip.vdb' -o '" + d.out() +
                                       "/out.exr' --grid all --png");
            EXPECT_LT(r.exitCode, 128) << "killed by a signal at offset " << at;
            if (r.exitCode == 0) {
                ++accepted;
                EXPECT_TRUE(fs::exists(d.out() + "/out.exr"));
                fs::remove_all(d.out());
                fs::create_directories(d.out());
            } else {
                ++detected;
                EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << r.err;
                EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
                EXPECT_TRUE(listDir(d.out()).empty());
            }
        }
    }
    std::printf(
        "  36 damaged files: %d rejected with one-line errors, %d read as valid files, "
        "0 crashes\n",
        detected, accepted);
    EXPECT_GT(detected, 12);
}

TEST(SliceBadInput, UnknownGridIndexOutOfRangeAndUnwritableOutput)
{
    const BadDir d("usage");
    const Files& f = files();
    const openvdb::CoordBBox box = f.density->evalActiveVoxelBoundingBox();
    const std::string in = "'" + f.scene + "'";
    const std::string out = " -o '" + d.out() + "/out.exr'";
    expectCleanFailure(runCli("slice " + in + out + " --grid nope"), "grids: density, color",
                       d.out());
    expectCleanFailure(runCli("slice " + in + out + " --index 300"),
                       "index 300 is outside the grid's z range [" + std::to_string(box.min().z()) +
                           ", " + std::to_string(box.max().z()) + "]",
                       d.out());
    expectCleanFailure(runCli("slice " + in + out + " --axis x --index -99"),
                       "outside the grid's x range [" + std::to_string(box.min().x()) + ", " +
                           std::to_string(box.max().x()) + "]",
                       d.out());
    expectCleanFailure(runCli("slice " + in + out + " --world 1e6"), "outside the grid's z range",
                       d.out());
    expectCleanFailure(runCli("slice " + in + out + " --index 3 --world 1"), "excludes", d.out());
    expectCleanFailure(runCli("slice " + in + out + " --axis w"), "axis", d.out());
    expectCleanFailure(runCli("slice " + in + " -o /nonexistent/dir/x.exr"), "/nonexistent/dir",
                       d.out());
    expectCleanFailure(runCli("slice " + in + " -o '" + d.out() + "'"), "is a directory", d.out());
    expectCleanFailure(runCli("slice " + in + " -o '" + d.out() + "/'"), "is a directory", d.out());
    expectCleanFailure(runCli("slice " + in), "--output", d.out());
    // Writing over the input would destroy it.
    const std::string self = d.dir + "/self.vdb";
    fs::copy_file(f.scene, self);
    expectCleanFailure(runCli("slice '" + self + "' -o '" + self + "'"), "is the input file",
                       d.out());
    EXPECT_EQ(fileBytes(self), fileBytes(f.scene));
}
