// Shapes from files (vdb/Shape.h): a torus mesh as .obj, .ply and .stl lies where the file puts
// it, Y-up files turn Z-up, .vdb level sets and fog volumes load, every bad input has its error,
// and the mask's bound is conservative and keeps empty space free.

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/vdb/Shape.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace vdbnoise;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TriMesh {
    std::vector<glm::dvec3> points;
    std::vector<glm::ivec3> triangles;
};

/// A closed torus around the z axis through centre: major radius R, tube radius r.
TriMesh torus(const glm::dvec3& centre, double R, double r, int nu = 48, int nv = 24)
{
    TriMesh m;
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
            m.points.push_back(centre + glm::dvec3((R + r * std::cos(v)) * std::cos(u),
                                                   (R + r * std::cos(v)) * std::sin(u),
                                                   r * std::sin(v)));
        }
    }
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
            const int a = i * nv + j, b = ((i + 1) % nu) * nv + j;
            const int c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
            m.triangles.push_back({a, b, c});
            m.triangles.push_back({a, c, d});
        }
    }
    return m;
}

/// An axis-aligned cube (12 triangles, 8 shared corners).
void addCube(TriMesh& m, const glm::dvec3& lo, const glm::dvec3& hi)
{
    const int base = int(m.points.size());
    for (int c = 0; c < 8; ++c) {
        m.points.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
    }
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
        m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
    }
}

class ShapeTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_shape_XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        mDir = tmpl;
    }
    void TearDown() override
    {
        const std::string cmd = "rm -rf '" + mDir + "'";
        EXPECT_EQ(std::system(cmd.c_str()), 0);
    }

    std::string path(const std::string& name) const { return mDir + "/" + name; }

    std::string writeText(const std::string& name, const std::string& text) const
    {
        std::ofstream(path(name), std::ios::binary) << text;
        return path(name);
    }

    std::string writeObj(const std::string& name, const TriMesh& m) const
    {
        std::ofstream out(path(name));
        out.precision(17);
        for (const auto& p : m.points) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
        for (const auto& t : m.triangles)
            out << "f " << t.x + 1 << ' ' << t.y + 1 << ' ' << t.z + 1 << '\n';
        return path(name);
    }

    std::string writePly(const std::string& name, const TriMesh& m) const
    {
        std::ofstream out(path(name));
        out.precision(17);
        out << "ply\nformat ascii 1.0\nelement vertex " << m.points.size()
            << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
            << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (const auto& p : m.points) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
        for (const auto& t : m.triangles) out << "3 " << t.x << ' ' << t.y << ' ' << t.z << '\n';
        return path(name);
    }

    std::string writeStl(const std::string& name, const TriMesh& m) const
    {
        std::ofstream out(path(name));
        out.precision(17);
        out << "solid torus\n";
        for (const auto& t : m.triangles) {
            out << "facet normal 0 0 0\nouter loop\n";
            for (int k = 0; k < 3; ++k) {
                const auto& p = m.points[t[k]];
                out << "vertex " << p.x << ' ' << p.y << ' ' << p.z << '\n';
            }
            out << "endloop\nendfacet\n";
        }
        out << "endsolid torus\n";
        return path(name);
    }

    std::string writeVdb(const std::string& name, const openvdb::GridPtrVec& grids) const
    {
        openvdb::io::File file(path(name));
        file.write(grids);
        file.close();
        return path(name);
    }

    std::string mDir;
};

const glm::dvec3 kTorusCentre(2.0, 0.0, 1.0);
constexpr double kMajor = 1.0, kMinor = 0.35;

/// The torus mask at the points that tell tube, hole and outside apart.
void expectTorusMask(const Field& f, const glm::dvec3& c, const glm::dvec3& axisX,
                     const glm::dvec3& axisUp)
{
    EXPECT_EQ(f.evaluate(c + kMajor * axisX, 0.01), 1.0) << "tube centre";
    EXPECT_EQ(f.evaluate(c - kMajor * axisX, 0.01), 1.0) << "tube centre, other side";
    EXPECT_EQ(f.evaluate(c, 0.01), 0.0) << "hole";
    EXPECT_EQ(f.evaluate(c + 0.5 * axisX, 0.01), 0.0) << "hole, near the tube";
    EXPECT_EQ(f.evaluate(c + kMajor * axisX + 0.5 * axisUp, 0.01), 0.0) << "above the tube";
    EXPECT_EQ(f.evaluate(c + 1.5 * axisX, 0.01), 0.0) << "outside the ring";
    EXPECT_EQ(f.evaluate(glm::dvec3(40, -30, 20), 0.01), 0.0) << "far away";
    const double mid = f.evaluate(c + (kMajor + kMinor - 0.03) * axisX, 0.01);
    EXPECT_GT(mid, 0.0);
    EXPECT_LT(mid, 1.0) << "the edge falls smoothly";
}

void expectTorusBox(const openvdb::BBoxd& b, double tol)
{
    EXPECT_NEAR(b.min().x(), 2 - kMajor - kMinor, tol);
    EXPECT_NEAR(b.max().x(), 2 + kMajor + kMinor, tol);
    EXPECT_NEAR(b.min().y(), -kMajor - kMinor, tol);
    EXPECT_NEAR(b.max().y(), kMajor + kMinor, tol);
    EXPECT_NEAR(b.min().z(), 1 - kMinor, tol);
    EXPECT_NEAR(b.max().z(), 1 + kMinor, tol);
}

TEST_F(ShapeTest, TorusMeshLiesWhereTheFilePutsIt)
{
    const TriMesh m = torus(kTorusCentre, kMajor, kMinor);
    ShapeOptions o;
    o.resolution = 96;
    o.interiorWidth = 0.25;  // deep enough for the edge below: no rebuild
    for (const std::string& file :
         {writeObj("torus.obj", m), writePly("torus.ply", m), writeStl("torus.stl", m)}) {
        SCOPED_TRACE(file);
        const Shape s = loadShape(file, o);
        ASSERT_TRUE(s.levelSet);
        EXPECT_EQ(s.levelSet->getGridClass(), openvdb::GRID_LEVEL_SET);
        expectTorusBox(s.worldBox, 1e-6);
        EXPECT_NEAR(s.levelSet->voxelSize()[0], 2 * (kMajor + kMinor) / 96,
                    1e-8);  // float vertices
        expectTorusBox(shapeWorldBox(*s.levelSet), 2 * s.levelSet->voxelSize()[0]);
        const FieldPtr f = levelSetShapeField(s.levelSet, 0.1);
        expectTorusMask(*f, kTorusCentre, {1, 0, 0}, {0, 0, 1});
        expectTorusMask(*f, kTorusCentre, {0, 1, 0}, {0, 0, 1});
    }
}

TEST_F(ShapeTest, YUpFilesTurnZUp)
{
    // The file holds the torus with its axis along y: (x, y, z)_file = (x, z, −y)_world.
    TriMesh m = torus(kTorusCentre, kMajor, kMinor);
    for (auto& p : m.points) p = glm::dvec3(p.x, p.z, -p.y);
    const std::string file = writeObj("torus_yup.obj", m);
    ShapeOptions o;
    o.resolution = 96;
    o.up = UpAxis::Y;
    const Shape s = loadShape(file, o);
    expectTorusBox(s.worldBox, 1e-6);
    expectTorusMask(*levelSetShapeField(s.levelSet, 0.1), kTorusCentre, {1, 0, 0}, {0, 0, 1});
    // Read Z-up, the same file is a torus standing on its side at (2, 1, 0).
    o.up = UpAxis::Z;
    const Shape side = loadShape(file, o);
    EXPECT_NEAR(side.worldBox.min().y(), 1 - kMinor, 1e-6);
    EXPECT_NEAR(side.worldBox.max().z(), kMajor + kMinor, 1e-6);
}

TEST_F(ShapeTest, LevelSetSphereVdb)
{
    const openvdb::Vec3f c(1, 2, 3);
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, c, 0.02f, 3.0f);
    sphere->setName("ball");
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("v");
    const std::string file = writeVdb("sphere.vdb", {vel, sphere});
    const Shape s = loadShape(file);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(s.worldBox.min()[a], c[a] - 0.5, 0.03);
        EXPECT_NEAR(s.worldBox.max()[a], c[a] + 0.5, 0.03);
    }
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.1);  // rebuilds a deeper band
    EXPECT_EQ(f->evaluate({1, 2, 3}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({1, 2, 3.35}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({1, 2, 3.52}, 0.02), 0.0);
    EXPECT_EQ(f->evaluate({1, 2.6, 3}, 0.02), 0.0);
    EXPECT_EQ(f->evaluate({-5, 2, 3}, 0.02), 0.0);
    // Picked by name; with up = y the centre (1, 2, 3) moves to (1, −3, 2).
    ShapeOptions o;
    o.gridName = "ball";
    o.up = UpAxis::Y;
    const Shape y = loadShape(file, o);
    EXPECT_NEAR(0.5 * (y.worldBox.min().y() + y.worldBox.max().y()), -3.0, 0.03);
    EXPECT_NEAR(0.5 * (y.worldBox.min().z() + y.worldBox.max().z()), 2.0, 0.03);
    const FieldPtr fy = levelSetShapeField(y.levelSet, 0.1);
    EXPECT_EQ(fy->evaluate({1, -3, 2}, 0.02), 1.0);
    EXPECT_EQ(fy->evaluate({1, 2, 3}, 0.02), 0.0);
}

TEST_F(ShapeTest, FogVolumeVdb)
{
    auto fog =
        openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, {0, 0, 0}, 0.02f, 3.0f);
    openvdb::tools::sdfToFogVolume(*fog);
    fog->setName("density");
    auto other = openvdb::FloatGrid::create();
    other->setName("temperature");
    const std::string file = writeVdb("fog.vdb", {other, fog});
    ShapeOptions o;
    o.resolution = 50;
    const Shape s = loadShape(file, o);
    EXPECT_EQ(s.levelSet->getGridClass(), openvdb::GRID_LEVEL_SET);
    for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(s.worldBox.min()[a], -0.5, 0.06);
        EXPECT_NEAR(s.worldBox.max()[a], 0.5, 0.06);
    }
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.05);
    EXPECT_EQ(f->evaluate({0, 0, 0}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({0.3, 0, 0}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({0, 0.7, 0}, 0.02), 0.0);
}

std::string base64(const std::vector<uint8_t>& bytes)
{
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        uint32_t v = uint32_t(bytes[i]) << 16;
        if (i + 1 < bytes.size()) v |= uint32_t(bytes[i + 1]) << 8;
        if (i + 2 < bytes.size()) v |= bytes[i + 2];
        const size_t n = bytes.size() - i;
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += n > 1 ? k[(v >> 6) & 63] : '=';
        out += n > 2 ? k[v & 63] : '=';
    }
    return out;
}

TEST_F(ShapeTest, GltfNodeTransformsAndYUp)
{
    // A unit cube mesh used by two nodes of a Y-up glTF scene: translated to (2, 1, 0) and
    // (−3, 1, 0) in file coordinates, i.e. (2, 0, 1) and (−3, 0, 1) in the Z-up world.
    TriMesh cube;
    addCube(cube, {-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
    std::vector<uint8_t> bytes;
    for (const auto& p : cube.points)
        for (int a = 0; a < 3; ++a) {
            const float f = float(p[a]);
            const auto* b = reinterpret_cast<const uint8_t*>(&f);
            bytes.insert(bytes.end(), b, b + 4);
        }
    for (const auto& t : cube.triangles)
        for (int a = 0; a < 3; ++a) {
            const auto i = uint16_t(t[a]);
            bytes.push_back(uint8_t(i & 255));
            bytes.push_back(uint8_t(i >> 8));
        }
    const std::string json = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
"nodes":[{"mesh":0,"translation":[2,1,0]},{"mesh":0,"translation":[-3,1,0]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"byteLength":168,"uri":"data:application/octet-stream;base64,)" +
                             base64(bytes) + R"("}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":96},{"buffer":0,"byteOffset":96,"byteLength":72}],
"accessors":[{"bufferView":0,"componentType":5126,"count":8,"type":"VEC3","min":[-0.5,-0.5,-0.5],"max":[0.5,0.5,0.5]},
{"bufferView":1,"componentType":5123,"count":36,"type":"SCALAR"}]})";
    ASSERT_EQ(bytes.size(), 168u);
    const std::string file = writeText("cubes.gltf", json);
    ShapeOptions o;
    o.resolution = 80;
    o.up = UpAxis::Y;
    const Shape s = loadShape(file, o);
    EXPECT_NEAR(s.worldBox.min().x(), -3.5, 1e-6);
    EXPECT_NEAR(s.worldBox.max().x(), 2.5, 1e-6);
    EXPECT_NEAR(s.worldBox.min().z(), 0.5, 1e-6);
    EXPECT_NEAR(s.worldBox.max().y(), 0.5, 1e-6);
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.05);
    EXPECT_EQ(f->evaluate({2, 0, 1}, 0.05), 1.0);
    EXPECT_EQ(f->evaluate({-3, 0, 1}, 0.05), 1.0);
    EXPECT_EQ(f->evaluate({0, 0, 1}, 0.05), 0.0);
    EXPECT_EQ(f->evaluate({2, 1, 0}, 0.05), 0.0);
}

TEST_F(ShapeTest, OverlappingPartsGiveTheirUnion)
{
    TriMesh m;
    addCube(m, {0, 0, 0}, {1, 1, 1});
    addCube(m, {0.5, 0.5, 0.5}, {1.5, 1.5, 1.5});  // self-intersecting with the first
    ShapeOptions o;
    o.resolution = 60;
    const Shape s = loadShape(writeObj("cubes.obj", m), o);
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.05);
    EXPECT_EQ(f->evaluate({0.25, 0.25, 0.25}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({0.75, 0.75, 0.75}, 0.02), 1.0);  // in both
    EXPECT_EQ(f->evaluate({1.25, 1.25, 1.25}, 0.02), 1.0);
    EXPECT_EQ(f->evaluate({1.25, 0.25, 0.25}, 0.02), 0.0);
    EXPECT_EQ(f->evaluate({0.25, 1.25, 1.25}, 0.02), 0.0);
}

/// Runs fn and returns the message of the exception of type E it throws ("" and a failure if none).
template <typename E>
std::string messageOf(const std::function<void()>& fn)
{
    try {
        fn();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no exception";
    return "";
}

TEST_F(ShapeTest, BadInputNamesTheProblem)
{
    using openvdb::IoError;
    const auto load = [](const std::string& p, ShapeOptions o = {}) {
        return [p, o] { loadShape(p, o); };
    };
    EXPECT_NE(messageOf<IoError>(load(path("missing.obj"))).find("does not exist"),
              std::string::npos);
    EXPECT_NE(messageOf<IoError>(load(writeText("empty.obj", ""))).find("is empty"),
              std::string::npos);
    EXPECT_NE(messageOf<IoError>(load(mDir)).find("directory"), std::string::npos);
    EXPECT_NE(
        messageOf<IoError>(load(writeText("shape.xyz1", "1 2 3\n"))).find("unsupported format"),
        std::string::npos);
    EXPECT_NE(messageOf<IoError>(load(writeText("junk.ply", "ply\nthis is not a ply header\n")))
                  .find("cannot read"),
              std::string::npos);
    EXPECT_NE(messageOf<IoError>(load(writeText("junk.vdb", "not a vdb at all, just text\n"))),
              std::string());
    EXPECT_NE(messageOf<ValueError>(load(writeText("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")))
                  .find("no faces"),
              std::string::npos);

    TriMesh open = torus(kTorusCentre, kMajor, kMinor);
    open.triangles.erase(open.triangles.begin() + 10, open.triangles.begin() + 12);
    EXPECT_NE(messageOf<ValueError>(load(writeObj("open.obj", open))).find("not closed"),
              std::string::npos);

    TriMesh flat;  // a square, both sides: every edge used twice, yet no volume
    flat.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    flat.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 2, 1}, {0, 3, 2}};
    EXPECT_NE(messageOf<ValueError>(load(writeObj("flat.obj", flat))).find("encloses no volume"),
              std::string::npos);

    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("velocity");
    const std::string noShape = writeVdb("velocity.vdb", {vel});
    EXPECT_NE(messageOf<ValueError>(load(noShape)).find("no level set or fog volume"),
              std::string::npos);
    ShapeOptions named;
    named.gridName = "cloud";
    EXPECT_NE(messageOf<ValueError>(load(noShape, named)).find("no grid named 'cloud'"),
              std::string::npos);
    named.gridName = "velocity";
    EXPECT_NE(messageOf<ValueError>(load(noShape, named)).find("not a float"), std::string::npos);

    auto emptyFog = openvdb::FloatGrid::create();
    emptyFog->setName("density");
    EXPECT_NE(messageOf<ValueError>(load(writeVdb("emptyfog.vdb", {emptyFog})))
                  .find("no positive density"),
              std::string::npos);

    ShapeOptions badRes;
    badRes.resolution = 0;
    EXPECT_NE(messageOf<ValueError>(load(writeObj("t.obj", torus(kTorusCentre, 1, 0.3)), badRes))
                  .find("resolution"),
              std::string::npos);
    EXPECT_THROW(levelSetShapeField(nullptr, 0.1), ValueError);
    EXPECT_THROW(levelSetShapeField(openvdb::FloatGrid::create(1.0f), -1.0), ValueError);
}

TEST_F(ShapeTest, BoundIsConservativeAndLeafMatchesPoints)
{
    ShapeOptions o;
    o.resolution = 64;
    const Shape s = loadShape(writeObj("torus.obj", torus(kTorusCentre, kMajor, kMinor)), o);
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.12);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> pos(-0.2, 4.2), size(0.0, 1.0);
    int exact = 0;
    for (int b = 0; b < 600; ++b) {
        glm::dvec3 lo(pos(rng), pos(rng) - 2.0, pos(rng) - 1.0);
        const double e = std::pow(size(rng), 3.0) * 2.0;
        Box box{lo, lo + glm::dvec3(e * size(rng), e * size(rng), e * size(rng))};
        const Interval iv = f->bound(box, 0.03);
        if (iv.lo == iv.hi) ++exact;
        std::uniform_real_distribution<double> ux(box.min.x, box.max.x), uy(box.min.y, box.max.y),
            uz(box.min.z, box.max.z);
        for (int k = 0; k < 200; ++k) {
            const glm::dvec3 p =
                k < 8 ? glm::dvec3(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y,
                                   k & 4 ? box.max.z : box.min.z)
                      : glm::dvec3(ux(rng), uy(rng), uz(rng));
            const double v = f->evaluate(p, 0.03);
            ASSERT_GE(v, iv.lo) << "box " << b << " at " << p.x << "," << p.y << "," << p.z;
            ASSERT_LE(v, iv.hi) << "box " << b << " at " << p.x << "," << p.y << "," << p.z;
        }
    }
    EXPECT_GT(exact, 100) << "most boxes away from the surface have an exact bound";
    // Far away, deep inside and in the hole, big boxes are exact.
    EXPECT_EQ(f->bound({{10, 10, 10}, {30, 30, 30}}, 0.03).hi, 0.0);
    EXPECT_EQ(f->bound({{1.9, -0.1, 0.9}, {2.1, 0.1, 1.1}}, 0.03).hi, 0.0);
    const Interval deep = f->bound({{2.98, -0.02, 0.98}, {3.02, 0.02, 1.02}}, 0.03);
    EXPECT_EQ(deep.lo, 1.0);

    LeafPoints leaf;
    leaf.origin = {2.9, -0.1, 0.8};
    leaf.voxelSize = 0.05;
    double out[kLeafVoxels];
    f->evaluateLeaf(leaf, out);
    for (int n = 0; n < kLeafVoxels; ++n) ASSERT_EQ(out[n], f->evaluate(leaf.point(n), 0.05));
}

TEST_F(ShapeTest, SamplerLeavesEmptySpaceFree)
{
    ShapeOptions o;
    o.resolution = 64;
    const Shape s = loadShape(writeObj("torus.obj", torus(kTorusCentre, kMajor, kMinor)), o);
    const FieldPtr f = levelSetShapeField(s.levelSet, 0.1);
    // A domain four times the torus on each side: the leaves stay near the tube.
    SamplerSettings set;
    set.voxelSize = 2.7 / 64;
    set.origin = glm::dvec3(-4, -6, -5);
    set.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(255));
    SamplerStats stats;
    const openvdb::FloatGrid::Ptr g = sampleField(*f, set, &stats);
    const double tubeVolume = 2 * kPi * kMajor * kPi * kMinor * kMinor;
    const double voxelVolume = std::pow(set.voxelSize, 3);
    const double active = double(g->activeVoxelCount());
    EXPECT_GT(active, 0.5 * tubeVolume / voxelVolume);
    EXPECT_LT(active, 1.5 * tubeVolume / voxelVolume);
    // Allocated leaves cover at most a thick shell around the tube, far below the domain's 32768.
    EXPECT_LT(g->tree().leafCount(), 3000u);
    const openvdb::CoordBBox bb = g->evalActiveVoxelBoundingBox();
    const openvdb::Vec3d lo = g->indexToWorld(bb.min()), hi = g->indexToWorld(bb.max());
    EXPECT_NEAR(lo.x(), 2 - kMajor - kMinor, 0.1);
    EXPECT_NEAR(hi.z(), 1 + kMinor, 0.1);
}

}  // namespace
