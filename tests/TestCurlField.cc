// Curl noise through the sampler (issue 5): the velocity grid equals curlNoise at its voxels,
// its divergence by central differences on the grid is small and falls at second order with
// the voxel size (a gradient flow is the control), and `vdbnoise field --noise curl` end to end.

#include "TestUtil.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/noise/Gradient.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

using namespace vdbnoise;

namespace {

class CurlField : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

/// Settings for a grid of voxel size h over the index box [lo, hi]³.
SamplerSettings gridSettings(double h, int lo, int hi, const glm::dvec3& origin = glm::dvec3(0.0))
{
    SamplerSettings s;
    s.voxelSize = h;
    s.origin = origin;
    s.domain = openvdb::CoordBBox(openvdb::Coord(lo), openvdb::Coord(hi));
    return s;
}

/// A vector field sampled at every voxel of the settings' domain (a constant-1 block topology).
openvdb::Vec3SGrid::Ptr sampleEverywhere(const VectorField& field, const SamplerSettings& s)
{
    const openvdb::FloatGrid::Ptr block = sampleField(*constantField(1.0), s);
    return sampleVectorField(field, *block, s);
}

glm::dvec3 toGlm(const openvdb::Vec3d& v)
{
    return {v.x(), v.y(), v.z()};
}

double octavesFor(const FractalParams& fractal, double voxelSize, double frequency)
{
    return octaveCount(glm::dvec3(voxelSize * frequency, 0.0, 0.0), glm::dvec3(0.0), fractal);
}

/// A compressible control: the gradient flow v = ∇ₚ FBm(frequency·p), whose divergence is the
/// Laplacian, sampled like curlVelocityField (same octave rule).
class GradientFlow final : public VectorField {
public:
    GradientFlow(const FractalParams& f, double frequency) : mF(f), mFrequency(frequency) {}
    glm::dvec3 evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        const double n = octavesFor(mF, voxelSize, mFrequency);
        return mFrequency * fbmWithGradient<double>(p * mFrequency, n, mF).gradient;
    }

private:
    FractalParams mF;
    double mFrequency;
};

/// RMS of the central-difference divergence and of the Frobenius norm of the central-difference
/// velocity gradient, over voxels whose six neighbours are active; also RMS |v| there.
struct DivergenceStats {
    double rmsDivergence = 0, rmsGradient = 0, rmsSpeed = 0;
    size_t voxels = 0;
};

DivergenceStats divergence(const openvdb::Vec3SGrid& grid)
{
    const double h = grid.voxelSize()[0];
    auto acc = grid.getConstAccessor();
    double div2 = 0, grad2 = 0, speed2 = 0;
    size_t count = 0;
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        openvdb::Vec3d d[3];  // d[a] = ∂v/∂x_a
        bool interior = true;
        for (int a = 0; a < 3 && interior; ++a) {
            openvdb::Coord up = c, down = c;
            up[a] += 1;
            down[a] -= 1;
            interior = acc.isValueOn(up) && acc.isValueOn(down);
            if (interior) {
                d[a] = (openvdb::Vec3d(acc.getValue(up)) - openvdb::Vec3d(acc.getValue(down))) /
                       (2 * h);
            }
        }
        if (!interior) continue;
        const double div = d[0][0] + d[1][1] + d[2][2];
        div2 += div * div;
        for (int a = 0; a < 3; ++a) grad2 += d[a].lengthSqr();
        speed2 += openvdb::Vec3d(*it).lengthSqr();
        ++count;
    }
    DivergenceStats s;
    s.voxels = count;
    if (count) {
        s.rmsDivergence = std::sqrt(div2 / double(count));
        s.rmsGradient = std::sqrt(grad2 / double(count));
        s.rmsSpeed = std::sqrt(speed2 / double(count));
    }
    return s;
}

}  // namespace

TEST_F(CurlField, VelocityEqualsCurlNoiseAtActiveVoxels)
{
    // An unaligned domain with a shifted origin, so leaves are partial and offsets matter.
    const FractalParams fractal{0.5, 6, kGridOctaveBias, 7, Compat::Default};
    const double frequency = 3.0, amplitude = 0.25, h = 1.0 / 32;
    SamplerSettings s = gridSettings(h, 0, 0, glm::dvec3(0.1, -0.2, 0.3));
    s.domain = openvdb::CoordBBox(openvdb::Coord(-5, 3, 0), openvdb::Coord(20, 30, 27));
    const double n = octavesFor(fractal, h, frequency);
    ASSERT_GT(n, 3.0);

    for (const Precision precision : {Precision::Double, Precision::Float}) {
        const auto field = curlVelocityField(fractal, frequency, amplitude, precision);
        const auto grid = sampleEverywhere(*field, s);
        EXPECT_EQ(grid->activeVoxelCount(), s.domain.volume());
        double maxRelative = 0;
        for (auto it = grid->cbeginValueOn(); it; ++it) {
            const glm::dvec3 p = toGlm(grid->transform().indexToWorld(it.getCoord()));
            const glm::dvec3 truth =
                amplitude * frequency * curlNoise<double>(p * frequency, n, fractal);
            const openvdb::Vec3s v = *it;
            const double err = glm::length(glm::dvec3(v.x(), v.y(), v.z()) - truth);
            maxRelative = std::max(maxRelative, err / std::max(glm::length(truth), 1e-3));
            // Float storage: each component is the double value rounded once.
            if (precision == Precision::Double) {
                for (int a = 0; a < 3; ++a) {
                    ASSERT_NEAR(v[a], truth[a], 1.2e-7 * std::fabs(truth[a]) + 1e-12)
                        << "voxel " << it.getCoord() << " axis " << a;
                }
            }
        }
        std::printf("curl velocity grid (%s kernel) vs curlNoise<double>: max |dv|/|v| = %.3g\n",
                    precision == Precision::Double ? "double" : "float", maxRelative);
        EXPECT_LT(maxRelative, precision == Precision::Double ? 2e-7 : 2e-4);
    }
}

TEST_F(CurlField, EvaluateLeafMatchesEvaluateAndRejectsBadParameters)
{
    const FractalParams fractal{0.6, 5, 1.0, 3, Compat::Default};
    const auto field = curlVelocityField(fractal, 2.5, 1.5, Precision::Double);
    const LeafPoints leaf{glm::dvec3(0.3, -0.7, 1.1), 1.0 / 40};
    glm::dvec3 values[kLeafVoxels];
    field->evaluateLeaf(leaf, values);
    for (int i = 0; i < kLeafVoxels; ++i) {
        const glm::dvec3 v = field->evaluate(leaf.point(i), leaf.voxelSize);
        ASSERT_EQ(v, values[i]) << "voxel " << i;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(curlVelocityField(fractal, 0.0), ValueError);
    EXPECT_THROW(curlVelocityField(fractal, nan), ValueError);
    EXPECT_THROW(curlVelocityField(fractal, 1.0, nan), ValueError);
    EXPECT_THROW(curlVelocityField(FractalParams{1.5, 5, 0.0, 0, Compat::Default}, 1.0),
                 ValueError);
    // Non-finite positions give zero velocity, never NaN.
    const glm::dvec3 inf(std::numeric_limits<double>::infinity(), 0, 0);
    EXPECT_EQ(field->evaluate(inf, 0.01), glm::dvec3(0.0));
}

TEST_F(CurlField, GridDivergenceIsSmallAndFallsAtSecondOrder)
{
    // Measure: RMS(div_h v) / RMS(|grad_h v|_F) over interior voxels of [0, 0.5]³ (finest octave
    // 2·1.99³ ≈ 15.8 cells per unit: 2, 4, 8 voxels per cell at h = 1/32, 1/64, 1/128), central
    // differences of the stored float grid. ≈ 0 for a solenoidal field up to the O(h²) error of
    // the differences; ≈ 1 for the gradient flow (isotropic: E(tr H)² = E|H|²_F).
    const FractalParams fractal{0.5, 4, kGridOctaveBias, 3, Compat::Default};
    const double frequency = 2.0;
    const auto curl = curlVelocityField(fractal, frequency, 1.0 / frequency, Precision::Double);
    const GradientFlow control(fractal, frequency);
    double ratio[3] = {0, 0, 0};
    int i = 0;
    for (const int cells : {16, 32, 64}) {
        const double h = 0.5 / cells;
        const SamplerSettings s = gridSettings(h, 0, cells - 1);
        ASSERT_EQ(octavesFor(fractal, h, frequency), 4.0);  // the same field at every h
        const DivergenceStats d = divergence(*sampleEverywhere(*curl, s));
        const DivergenceStats g = divergence(*sampleEverywhere(control, s));
        ASSERT_GT(d.voxels, 0u);
        ratio[i] = d.rmsDivergence / d.rmsGradient;
        std::printf(
            "curl grid h=1/%d: RMS div / RMS |grad v| = %.4f, RMS div*h / RMS |v| = %.2e "
            "(gradient flow: %.3f)\n",
            2 * cells, ratio[i], d.rmsDivergence * h / d.rmsSpeed, g.rmsDivergence / g.rmsGradient);
        EXPECT_GT(g.rmsDivergence / g.rmsGradient, 0.8);
        EXPECT_LT(ratio[i], 0.3 * g.rmsDivergence / g.rmsGradient);
        ++i;
    }
    const double order1 = std::log2(ratio[0] / ratio[1]), order2 = std::log2(ratio[1] / ratio[2]);
    std::printf("curl grid divergence: observed order %.2f, %.2f\n", order1, order2);
    EXPECT_GT(order1, 1.5);
    EXPECT_GT(order2, 1.5);
    // Measured: 0.208, 0.062, 0.017 at 2, 4 and 8 voxels per cell of the finest octave.
    EXPECT_LT(ratio[2], 0.025);

    // The CLI's defaults at res 64 (8 octaves, bias 1.5: the finest octave near the grid's
    // Nyquist limit, where central differences are poor): reported, and still far below 1.
    const FractalParams cliDefaults{kCurlPotentialOmega, 8, kGridOctaveBias, 0, Compat::Default};
    const auto cliCurl = curlVelocityField(cliDefaults, 4.0, 1.0);
    const DivergenceStats d =
        divergence(*sampleEverywhere(*cliCurl, gridSettings(1.0 / 64, 0, 63)));
    const double cliRatio = d.rmsDivergence / d.rmsGradient;
    std::printf("curl grid, CLI defaults at res 64 (%.2f octaves): RMS div / RMS |grad v| = %.3f\n",
                octavesFor(cliDefaults, 1.0 / 64, 4.0), cliRatio);
    EXPECT_LT(cliRatio, 0.5);
}

// -------------------------------------------------------------------------------------------------
// `vdbnoise field --noise curl` end to end.

#ifdef VDBNOISE_CLI

namespace {

using test::runCli;
using test::runShell;

class CliCurl : public CurlField {
protected:
    void SetUp() override
    {
        char tmpl[] = "/tmp/vdbnoise_curl_XXXXXX";
        mDir = mkdtemp(tmpl);
    }
    void TearDown() override { runShell("rm -rf '" + mDir + "'"); }
    std::string path(const std::string& name) const { return mDir + "/" + name; }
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

bool exists(const std::string& file)
{
    struct stat st {};
    return ::stat(file.c_str(), &st) == 0;
}

template <typename T>
T metaValue(const openvdb::GridBase& g, const char* name)
{
    const auto m = g.getMetadata<openvdb::TypedMetadata<T>>(name);
    if (!m)
        throw std::runtime_error(std::string("missing metadata ") + name + " on " + g.getName());
    return m->value();
}

}  // namespace

TEST_F(CliCurl, WritesVelocityAndDensityWithMetadata)
{
    const std::string out = path("curl.vdb");
    const auto r = runCli(
        "field --noise curl --res 24 --octaves 5 --omega 0.5 --seed 11 --frequency 3 "
        "--amplitude 0.5 --quiet -o '" +
        out + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto grids = readAll(out);
    ASSERT_EQ(grids->size(), 2u);
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
    auto velocity = openvdb::gridPtrCast<openvdb::Vec3SGrid>((*grids)[1]);
    ASSERT_TRUE(density) << "grid 0 is not a FloatGrid";
    ASSERT_TRUE(velocity) << "grid 1 is not a Vec3SGrid";
    EXPECT_EQ(density->getName(), "density");
    EXPECT_EQ(velocity->getName(), "velocity");
    EXPECT_EQ(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(velocity->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    EXPECT_EQ(density->background(), 0.0f);
    EXPECT_DOUBLE_EQ(velocity->voxelSize()[0], 1.0 / 24);

    // Velocity: every voxel of the unit cube, equal to the library's field at its centre.
    const double h = 1.0 / 24;
    EXPECT_EQ(velocity->activeVoxelCount(), 24u * 24u * 24u);
    EXPECT_EQ(velocity->evalActiveVoxelBoundingBox(),
              openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(23)));
    const FractalParams fractal{0.5, 5, kGridOctaveBias, 11, Compat::Default};
    const auto field = curlVelocityField(fractal, 3.0, 0.5);
    double maxSpeed = 0, maxErr = 0;
    for (auto it = velocity->cbeginValueOn(); it; ++it) {
        const openvdb::Vec3s v = *it;
        ASSERT_TRUE(std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()));
        const glm::dvec3 want = field->evaluate(toGlm(velocity->indexToWorld(it.getCoord())), h);
        maxErr = std::max(maxErr, glm::length(glm::dvec3(v.x(), v.y(), v.z()) - want) /
                                      std::max(glm::length(want), 1e-6));
        maxSpeed = std::max(maxSpeed, openvdb::Vec3d(v).length());
    }
    EXPECT_LT(maxErr, 2e-7);
    EXPECT_GT(maxSpeed, 0.1);

    // Density: |v| / max |v| in (cutoff, 1], exactly 1 at the fastest voxel.
    float dMax = 0;
    auto vacc = velocity->getConstAccessor();
    for (auto it = density->cbeginValueAll(); it; ++it) {
        const float d = *it;
        ASSERT_TRUE(std::isfinite(d));
        ASSERT_GE(d, 0.0f);
        ASSERT_LE(d, 1.0f);
        if (!it.isValueOn()) continue;
        ASSERT_TRUE(it.isVoxelValue());
        const double want = openvdb::Vec3d(vacc.getValue(it.getCoord())).length() / maxSpeed;
        ASSERT_NEAR(d, want, 1e-6);
        dMax = std::max(dMax, d);
    }
    EXPECT_EQ(dMax, 1.0f);
    EXPECT_GT(density->activeVoxelCount(), 24u * 24u * 24u * 99 / 100);

    // Metadata on both grids; parameters are a scene that reads back as curl.
    const double n = octavesFor(fractal, h, 3.0);
    for (const auto& g : *grids) {
        EXPECT_EQ(metaValue<std::string>(*g, meta::kGenerator).rfind("vdbnoise ", 0), 0u);
        EXPECT_EQ(metaValue<int64_t>(*g, meta::kSeed), 11);
        EXPECT_EQ(metaValue<double>(*g, meta::kOctaves), n);
        EXPECT_NE(metaValue<std::string>(*g, meta::kStats).find("\"voxels_evaluated\":13824"),
                  std::string::npos);
        const Scene scene = parseScene(metaValue<std::string>(*g, meta::kParameters));
        ASSERT_EQ(scene.kind(), VolumeKind::Field);
        const FieldVolumeParams& field = std::get<FieldVolumeParams>(scene.params);
        ASSERT_TRUE(isCurl(field.noise));
        EXPECT_EQ(std::get<CurlNoise>(field.noise).amplitude, 0.5);
        EXPECT_EQ(field.frequency, 3.0);
        EXPECT_EQ(field.fractal.maxOctaves, 5);
        EXPECT_EQ(field.fractal.seed, 11u);
    }
    EXPECT_NEAR(metaValue<double>(*density, meta::kMaxSpeed), maxSpeed, 1e-12 * maxSpeed);

    // `vdbnoise run` on the stored parameters regenerates the velocity voxel for voxel.
    {
        std::ofstream(path("scene.json")) << metaValue<std::string>(*density, meta::kParameters);
    }
    const auto rerun =
        runCli("run '" + path("scene.json") + "' --quiet -o '" + path("again.vdb") + "'");
    ASSERT_EQ(rerun.exitCode, 0) << rerun.err;
    const auto again = openvdb::gridPtrCast<openvdb::Vec3SGrid>((*readAll(path("again.vdb")))[1]);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->activeVoxelCount(), velocity->activeVoxelCount());
    auto aacc = again->getConstAccessor();
    for (auto it = velocity->cbeginValueOn(); it; ++it) {
        ASSERT_EQ(aacc.getValue(it.getCoord()), *it) << it.getCoord();
    }

    // `vdbnoise info` describes both grids.
    const auto info = runCli("info '" + out + "'");
    ASSERT_EQ(info.exitCode, 0) << info.err;
    EXPECT_NE(info.out.find("velocity"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find("density: float, fog volume"), std::string::npos) << info.out;
}

TEST_F(CliCurl, DefaultPotentialOmegaIsKolmogorovUnlessGiven)
{
    // Without --omega the potential's FBm uses kCurlPotentialOmega (0.4), with it the value given.
    for (const auto& [args, omega] : {std::pair<std::string, double>{"", kCurlPotentialOmega},
                                      std::pair<std::string, double>{" --omega 0.5", 0.5}}) {
        const std::string out = path("omega.vdb");
        const auto r = runCli("field --noise curl --res 8 --quiet" + args + " -o '" + out + "'");
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const Scene scene =
            parseScene(metaValue<std::string>(*(*readAll(out))[0], meta::kParameters));
        EXPECT_EQ(std::get<FieldVolumeParams>(scene.params).fractal.omega, omega) << args;
    }
    EXPECT_EQ(kCurlPotentialOmega, 0.4);
}

TEST_F(CliCurl, RejectsWhatDoesNotApplyAndLeavesNoFile)
{
    const std::string out = path("bad.vdb");
    for (const std::string args :
         {"field --noise curl --low 0 --quiet", "field --noise curl --high 2 --quiet",
          "field --noise fbm --amplitude 2 --quiet",
          "field --noise curl --amplitude nan --quiet"}) {
        const auto r = runCli(args + " -o '" + out + "'");
        EXPECT_NE(r.exitCode, 0) << args;
        EXPECT_EQ(r.err.rfind("vdbnoise: error: ", 0), 0u) << args << ": " << r.err;
        EXPECT_FALSE(exists(out)) << args;
    }
    // The point API is scalar: `sample` has no curl.
    const auto r = runCli("sample --noise curl", "x,y,z\n0.5,0.5,0.5\n");
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.err.find("vdbnoise: error:"), std::string::npos) << r.err;
}

#endif  // VDBNOISE_CLI

TEST_F(CurlField, SceneJsonRoundTripsCurl)
{
    Scene scene;
    scene.volume.output = "x.vdb";
    FieldVolumeParams field;
    field.noise = CurlNoise{0.125};
    field.fractal.maxOctaves = 3;
    scene.params = field;
    const Scene back = parseScene(sceneToJson(scene));
    const FieldVolumeParams& b = std::get<FieldVolumeParams>(back.params);
    ASSERT_TRUE(isCurl(b.noise));
    EXPECT_EQ(std::get<CurlNoise>(b.noise).amplitude, 0.125);
    EXPECT_EQ(b.fractal.maxOctaves, 3);
    EXPECT_TRUE(std::isnan(b.low) && std::isnan(b.high));
    EXPECT_EQ(sceneToJson(back), sceneToJson(scene));
    // amplitude is a curl key only; low/high do not apply to curl.
    EXPECT_THROW(parseScene(R"({"command":"field","field":{"noise":"fbm","amplitude":2}})"),
                 ValueError);
    EXPECT_THROW(parseScene(R"({"command":"field","field":{"noise":"curl","low":0}})"), ValueError);
    EXPECT_NO_THROW(parseScene(R"({"command":"field","field":{"noise":"curl","amplitude":2}})"));
}
