// pbrt's textures (marble, windy, wrinkled, polka dots) against pbrt's reference values.

#include "TestUtil.h"

#include "vdbnoise/noise/Textures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace vdbnoise;

namespace {

glm::dvec3 vec(const test::CsvTable& t, size_t i, const char* x, const char* y, const char* z)
{
    return {t.at(i, x), t.at(i, y), t.at(i, z)};
}

}  // namespace

TEST(Textures, MarbleMatchesPbrtWithTheCorrectedSegmentRule)
{
    const test::CsvTable t = test::readCsv(test::dataPath("marble.csv"));
    ASSERT_EQ(t.rows.size(), 300u);
    double maxErr = 0;
    int beyondV3Bug = 0;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        MarbleParams params;
        params.scale = t.at(i, "scale");
        params.variation = t.at(i, "variation");
        params.fractal.maxOctaves = int(t.at(i, "octaves"));
        params.fractal.omega = t.at(i, "omega");
        params.fractal.compat = Compat::Pbrt;
        const glm::dvec3 p = vec(t, i, "x", "y", "z");
        const glm::dvec3 dpdx = vec(t, i, "dpdx_x", "dpdx_y", "dpdx_z");
        const glm::dvec3 dpdy = vec(t, i, "dpdy_x", "dpdy_y", "dpdy_z");
        const glm::dvec3 rgb = marble<double>(p, dpdx, dpdy, params);
        const glm::dvec3 expected = vec(t, i, "r", "g", "b");
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(rgb[c], expected[c], 1e-10) << "row " << i + 1 << " channel " << c;
            maxErr = std::max(maxErr, std::fabs(rgb[c] - expected[c]));
            // 1.5 × the extreme control colours .2f and .6f.
            EXPECT_GE(rgb[c], 1.5 * double(.2f));
            EXPECT_LE(rgb[c], 1.5 * double(.6f));
        }
        EXPECT_NEAR(marbleParameter<double>(p, dpdx, dpdy, params), t.at(i, "t"), 1e-12);
        beyondV3Bug += std::floor(6 * t.at(i, "t")) > 1;
    }
    std::printf(
        "marble.csv: max colour error %.3g; %d rows exercise segments past pbrt-v3's "
        "min(1, ...) bug\n",
        maxErr, beyondV3Bug);
    EXPECT_GT(beyondV3Bug, 50);
}

TEST(Textures, MarbleSplineIsContinuousInsideSegmentsAndUsesAllSix)
{
    // The cubic segments meet with jumps only at t = k/6 (pbrt behaviour); inside they are smooth.
    for (int seg = 0; seg < 6; ++seg) {
        const double t0 = (seg + 0.25) / 6, t1 = t0 + 1e-9;
        const glm::dvec3 a = marbleSpline(t0), b = marbleSpline(t1);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-7);
    }
    // t = 1 stays on the last segment (index 5), at its end point 1.5·c[8].
    EXPECT_NEAR(marbleSpline(1.0).x, 1.5 * double(.58f), 1e-12);
}

TEST(Textures, WindyMatchesPbrt)
{
    const test::CsvTable t = test::readCsv(test::dataPath("windy.csv"));
    ASSERT_EQ(t.rows.size(), 300u);
    double maxErr = 0, maxFloatErr = 0;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        const glm::dvec3 p = vec(t, i, "x", "y", "z");
        const glm::dvec3 dpdx = vec(t, i, "dpdx_x", "dpdx_y", "dpdx_z");
        const glm::dvec3 dpdy = vec(t, i, "dpdy_x", "dpdy_y", "dpdy_z");
        const double expected = t.at(i, "value_double");
        const double got = windy<double>(p, dpdx, dpdy, 0, Compat::Pbrt);
        EXPECT_NEAR(got, expected, 1e-12) << "row " << i + 1;
        maxErr = std::max(maxErr, std::fabs(got - expected));
        const double gotFloat = windy<float>(p, dpdx, dpdy, 0, Compat::Pbrt);
        EXPECT_NEAR(gotFloat, expected, 1e-5) << "row " << i + 1;
        maxFloatErr = std::max(maxFloatErr, std::fabs(gotFloat - expected));
    }
    std::printf("windy.csv: max error double %.3g, float kernel %.3g\n", maxErr, maxFloatErr);
}

TEST(Textures, WrinkledIsPbrtTurbulence)
{
    // pbrt's WrinkledTexture returns Turbulence(p, dpdx, dpdy, omega, octaves).
    const test::CsvTable t = test::readCsv(test::dataPath("turbulence.csv"));
    for (size_t i = 0; i < t.rows.size(); ++i) {
        FractalParams params;
        params.omega = t.at(i, "omega");
        params.maxOctaves = int(t.at(i, "maxOctaves"));
        params.compat = Compat::Pbrt;
        const double got =
            wrinkled<double>(vec(t, i, "x", "y", "z"), vec(t, i, "dpdx_x", "dpdx_y", "dpdx_z"),
                             vec(t, i, "dpdy_x", "dpdy_y", "dpdy_z"), params);
        EXPECT_NEAR(got, t.at(i, "value_double"), 1e-12) << "row " << i + 1;
    }
}

TEST(Textures, PolkaDots2DMatchPbrt)
{
    const test::CsvTable t = test::readCsv(test::dataPath("dots.csv"));
    ASSERT_EQ(t.rows.size(), 500u);
    int dots = 0;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        const double s = t.at(i, "s"), tt = t.at(i, "t");
        const DotSample d = polkaDots2D<double>(s, tt);
        ASSERT_EQ(d.hasDot, t.at(i, "has_dot_double") != 0) << "row " << i + 1;
        EXPECT_EQ(d.inside, t.at(i, "inside_double") != 0) << "row " << i + 1;
        EXPECT_EQ(polkaDots2D<float>(s, tt).inside, d.inside) << "row " << i + 1;
        if (d.hasDot) {
            ++dots;
            EXPECT_NEAR(d.center.x, t.at(i, "sCenter_double"), 1e-12) << "row " << i + 1;
            EXPECT_NEAR(d.center.y, t.at(i, "tCenter_double"), 1e-12) << "row " << i + 1;
        }
    }
    EXPECT_GT(dots, 100);
}

TEST(Textures, PolkaDots3DAreWholeSpheresInTheirCells)
{
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-30, 30);
    int inside = 0, cellsWithDot = 0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
        const glm::dvec3 p(u(rng), u(rng), u(rng));
        const DotSample d = polkaDots3D<double>(p);
        cellsWithDot += d.hasDot;
        if (d.hasDot) {
            // The centre stays within 0.15 of the cell centre, so the sphere never crosses a face.
            const glm::dvec3 cell(std::floor(p.x + 0.5), std::floor(p.y + 0.5),
                                  std::floor(p.z + 0.5));
            for (int a = 0; a < 3; ++a) EXPECT_LE(std::fabs(d.center[a] - cell[a]), kDotMaxShift);
            const glm::dvec3 q = p - d.center;
            EXPECT_EQ(d.inside, q.x * q.x + q.y * q.y + q.z * q.z < kDotRadius * kDotRadius);
            // The centre of a dot is inside it.
            EXPECT_TRUE(polkaDots3D<double>(d.center).inside);
        } else {
            EXPECT_FALSE(d.inside);
        }
        inside += d.inside;
    }
    // Volume fraction = fraction of cells with a dot × sphere volume.
    const double sphere = 4.0 / 3.0 * M_PI * std::pow(kDotRadius, 3);
    const double expected = double(cellsWithDot) / n * sphere;
    std::printf("3D dots: %.3f of cells hold a sphere; inside fraction %.4f (expected %.4f)\n",
                double(cellsWithDot) / n, double(inside) / n, expected);
    EXPECT_NEAR(double(inside) / n, expected, 0.004);
}
