// `vdbnoise cloud --shape FILE` and animation end to end: a torus mesh and a level-set sphere the
// test writes, the cloud in the file's coordinates, and frames that evolve smoothly.

#include "TestUtil.h"
#include "scene/LevelSetDistance.h"  // lib/src: the private shape-distance adapter

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <unistd.h>
#include <cmath>
#include <fstream>
#include <string>

using vdbnoise::test::runCli;
using vdbnoise::test::runShell;

namespace {

constexpr double kPi = 3.14159265358979323846;

class CliCloudShape : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_shape_XXXXXX";
        mDir = mkdtemp(tmpl);
    }

    void TearDown() override { runShell("rm -rf '" + mDir + "'"); }

    std::string path(const std::string& name) const { return mDir + "/" + name; }

    /// A torus about the z axis at centre c (major radius R, minor r); yUp: exported Y-up
    /// (file (x, y, z) = world (x, z, −y)).
    void writeTorus(const std::string& name, const glm::dvec3& c, double R, double r,
                    bool yUp = false)
    {
        std::ofstream out(path(name));
        const int nu = 64, nv = 24;
        for (int i = 0; i < nu; ++i)
            for (int j = 0; j < nv; ++j) {
                const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
                const glm::dvec3 p =
                    c + glm::dvec3((R + r * std::cos(v)) * std::cos(u),
                                   (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
                if (yUp)
                    out << "v " << p.x << " " << p.z << " " << -p.y << "\n";
                else
                    out << "v " << p.x << " " << p.y << " " << p.z << "\n";
            }
        for (int i = 0; i < nu; ++i)
            for (int j = 0; j < nv; ++j) {
                const int a = i * nv + j + 1, b = (i + 1) % nu * nv + j + 1;
                const int cc = (i + 1) % nu * nv + (j + 1) % nv + 1, d = i * nv + (j + 1) % nv + 1;
                out << "f " << a << " " << b << " " << cc << "\nf " << a << " " << cc << " " << d
                    << "\n";
            }
    }

    std::string mDir;
};

openvdb::FloatGrid::Ptr readDensity(const std::string& file)
{
    openvdb::io::File f(file);
    f.open();
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
    f.close();
    return grid;
}

/// Sum of density over active voxels whose world centre satisfies pred, and the total.
template <typename Pred>
double densityWhere(const openvdb::FloatGrid& g, Pred pred)
{
    double sum = 0;
    for (auto it = g.cbeginValueOn(); it; ++it) {
        openvdb::CoordBBox box;
        it.getBoundingBox(box);
        const openvdb::Vec3d w = g.indexToWorld(box.getCenter());
        if (pred(glm::dvec3(w.x(), w.y(), w.z()))) sum += double(*it) * double(box.volume());
    }
    return sum;
}

/// World box of the active voxels.
openvdb::BBoxd worldBox(const openvdb::FloatGrid& g)
{
    const openvdb::CoordBBox b = g.evalActiveVoxelBoundingBox();
    return openvdb::BBoxd(g.indexToWorld(b.min().asVec3d() - 0.5),
                          g.indexToWorld(b.max().asVec3d() + 0.5));
}

/// Mean absolute difference of two grids over the union of their active voxels.
double meanDifference(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b)
{
    openvdb::FloatGrid::Ptr u = a.deepCopy();
    u->topologyUnion(b);
    auto aa = a.getConstAccessor();
    auto ba = b.getConstAccessor();
    double sum = 0;
    size_t n = 0;
    for (auto it = u->cbeginValueOn(); it; ++it, ++n) {
        sum += std::fabs(double(aa.getValue(it.getCoord())) - double(ba.getValue(it.getCoord())));
    }
    return n ? sum / double(n) : 0.0;
}

TEST_F(CliCloudShape, TorusMeshInTheTubeNotTheHole)
{
    const glm::dvec3 c(2, 0, 1);
    const double R = 1.0, r = 0.45;
    writeTorus("torus.obj", c, R, r);
    // Billows smaller than the hole (the default reach closes a hole this narrow).
    const auto res = runCli("cloud --shape '" + path("torus.obj") +
                            "' --res 96 --billow 0.06 --quiet -o '" + path("t.vdb") + "'");
    ASSERT_EQ(res.exitCode, 0) << res.err;
    const auto g = readDensity(path("t.vdb"));
    ASSERT_TRUE(g);
    const auto radial = [&](const glm::dvec3& p) { return std::hypot(p.x - c.x, p.y - c.y); };
    const double total = densityWhere(*g, [](const glm::dvec3&) { return true; });
    const double hole =
        densityWhere(*g, [&](const glm::dvec3& p) { return radial(p) < 0.5 * (R - r); });
    const double tube = densityWhere(
        *g, [&](const glm::dvec3& p) { return std::hypot(radial(p) - R, p.z - c.z) < r; });
    EXPECT_GT(total, 0);
    EXPECT_EQ(hole, 0.0) << "density in the torus's hole";
    EXPECT_GT(tube, 0.8 * total) << "most of the cloud lies in the tube";
    // The cloud lies around (2, 0, 1): its box is the torus's, grown by the billows.
    const openvdb::BBoxd box = worldBox(*g);
    const double slack = 0.35;
    EXPECT_NEAR(box.min().x(), c.x - R - r, slack);
    EXPECT_NEAR(box.max().x(), c.x + R + r, slack);
    EXPECT_NEAR(box.min().y(), c.y - R - r, slack);
    EXPECT_NEAR(box.max().y(), c.y + R + r, slack);
    EXPECT_NEAR(box.min().z(), c.z - r, slack);
    EXPECT_NEAR(box.max().z(), c.z + r, slack);
    EXPECT_GT(box.min().z(), c.z - r) << "the base is cut flat above the torus's bottom";
}

TEST_F(CliCloudShape, YUpMeshLandsZUp)
{
    const glm::dvec3 c(2, 0, 1);
    writeTorus("torus_y.obj", c, 1.0, 0.45, /*yUp=*/true);
    const auto res = runCli("cloud --shape '" + path("torus_y.obj") +
                            "' --up y --res 64 --billow 0.06 --quiet -o '" + path("ty.vdb") + "'");
    ASSERT_EQ(res.exitCode, 0) << res.err;
    const openvdb::BBoxd box = worldBox(*readDensity(path("ty.vdb")));
    EXPECT_NEAR(box.min().z(), 1.0 - 0.45, 0.35);
    EXPECT_NEAR(box.max().z(), 1.0 + 0.45, 0.35);
    EXPECT_NEAR(box.max().x(), 3.45, 0.35);
}

TEST_F(CliCloudShape, LevelSetSphereVdb)
{
    const openvdb::Vec3f centre(-1.0f, 2.0f, 0.5f);
    const float radius = 1.5f;
    auto sphere =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, centre, 0.05f, 3.0f);
    sphere->setName("ball");
    openvdb::io::File(path("sphere.vdb")).write({sphere});
    const auto res = runCli("cloud --shape '" + path("sphere.vdb") +
                            "' --shape-grid ball --res 64 --billow 0.05 "
                            "--quiet -o '" +
                            path("s.vdb") + "'");
    ASSERT_EQ(res.exitCode, 0) << res.err;
    const auto g = readDensity(path("s.vdb"));
    const glm::dvec3 c(centre.x(), centre.y(), centre.z());
    const double total = densityWhere(*g, [](const glm::dvec3&) { return true; });
    const double inside =
        densityWhere(*g, [&](const glm::dvec3& p) { return glm::length(p - c) < radius; });
    EXPECT_GT(total, 0);
    EXPECT_GT(inside, 0.85 * total) << "the cloud lies in the sphere";
    const double outside =
        densityWhere(*g, [&](const glm::dvec3& p) { return glm::length(p - c) > 1.3 * radius; });
    EXPECT_EQ(outside, 0.0);
}

TEST_F(CliCloudShape, FramesEvolveSmoothlyAndFrameAloneMatches)
{
    const std::string common = " --res 48 --quiet --wind 0,0,0";
    ASSERT_EQ(runCli("cloud --frames 1:3" + common + " -o '" + path("c_####.vdb") + "'").exitCode,
              0);
    ASSERT_EQ(runCli("cloud --frame 2" + common + " -o '" + path("alone.vdb") + "'").exitCode, 0);
    ASSERT_EQ(runCli("cloud --frame 96" + common + " -o '" + path("far.vdb") + "'").exitCode, 0);
    const auto f1 = readDensity(path("c_0001.vdb")), f2 = readDensity(path("c_0002.vdb"));
    const auto f3 = readDensity(path("c_0003.vdb")), alone = readDensity(path("alone.vdb"));
    const auto far = readDensity(path("far.vdb"));
    ASSERT_TRUE(f1 && f2 && f3 && alone && far);
    // --frame 2 alone is frame 2 of the sequence, bit for bit.
    EXPECT_TRUE(f2->tree().hasSameTopology(alone->tree()));
    EXPECT_EQ(meanDifference(*f2, *alone), 0.0);
    // Zero wind: the frames still differ (the noise evolves), a little from frame to frame and much
    // more from a frame four seconds later.
    const double step12 = meanDifference(*f1, *f2), step23 = meanDifference(*f2, *f3);
    const double distant = meanDifference(*f1, *far);
    EXPECT_GT(step12, 0.0);
    EXPECT_GT(step23, 0.0);
    EXPECT_LT(step12, 0.25 * distant) << step12 << " vs " << distant;
    EXPECT_LT(step23, 0.25 * distant) << step23 << " vs " << distant;
}

// The shape distance's bounds hold every value a dense evaluation finds inside the box, for boxes
// of every size, in the band and beyond it (where the stored values are clamped).
TEST(LevelSetDistance, BoundHoldsDenseEvaluation)
{
    openvdb::initialize();
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        1.0f, openvdb::Vec3f(0.3f, -0.2f, 1.0f), 0.04f, 4.0f);
    const glm::dvec3 origin(-1.2, -1.7, -0.5);
    const double size = 3.0;
    const vdbnoise::FieldPtr d = vdbnoise::recipe::levelSetDistanceField(sphere, origin, size);
    uint32_t state = 12345;
    const auto uniform = [&] {
        state = state * 1664525u + 1013904223u;
        return double(state >> 8) / double(1u << 24);
    };
    size_t checked = 0;
    for (int b = 0; b < 400; ++b) {
        const double extent = std::pow(2.0, -1.0 - 6.0 * uniform());
        vdbnoise::Box box;
        box.min = glm::dvec3(uniform(), uniform(), uniform()) * (1.0 - extent);
        box.max = box.min + glm::dvec3(extent);
        const vdbnoise::Interval bound = d->bound(box, 1.0 / 128);
        const int n = 8;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n; ++j)
                for (int k = 0; k <= n; ++k, ++checked) {
                    const glm::dvec3 p =
                        box.min + (box.max - box.min) * glm::dvec3(i, j, k) / double(n);
                    const double v = d->evaluate(p, 1.0 / 128);
                    ASSERT_GE(v, bound.lo) << "box " << b;
                    ASSERT_LE(v, bound.hi) << "box " << b;
                }
    }
    EXPECT_GT(checked, 100000u);
    // Unit lengths: the centre of the sphere is a radius (1 / size) deep.
    EXPECT_NEAR(d->evaluate((glm::dvec3(0.3, -0.2, 1.0) - origin) / size, 0.01), -4 * 0.04 / size,
                1e-6);
}

}  // namespace
