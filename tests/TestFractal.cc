// FBm, turbulence and the octave count against pbrt's reference values and their definitions.

#include "TestUtil.h"

#include "vdbnoise/noise/Fractal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace vdbnoise;

namespace {

struct FractalRow {
    glm::dvec3 p, dpdx, dpdy;
    FractalParams params;
    double valueDouble;
};

std::vector<FractalRow> readFractalRows(const std::string& file, Compat compat)
{
    const test::CsvTable t = test::readCsv(test::dataPath(file));
    std::vector<FractalRow> rows;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        FractalRow r;
        r.p = {t.at(i, "x"), t.at(i, "y"), t.at(i, "z")};
        r.dpdx = {t.at(i, "dpdx_x"), t.at(i, "dpdx_y"), t.at(i, "dpdx_z")};
        r.dpdy = {t.at(i, "dpdy_x"), t.at(i, "dpdy_y"), t.at(i, "dpdy_z")};
        r.params.omega = t.at(i, "omega");
        r.params.maxOctaves = int(t.at(i, "maxOctaves"));
        r.params.compat = compat;
        r.valueDouble = t.at(i, "value_double");
        rows.push_back(r);
    }
    return rows;
}

template <typename F>
void expectRowsMatch(const std::vector<FractalRow>& rows, F&& evaluateRow, double tolerance,
                     const char* what)
{
    ASSERT_EQ(rows.size(), 1000u);
    double maxErr = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
        const double got = evaluateRow(rows[i]);
        EXPECT_NEAR(got, rows[i].valueDouble, tolerance) << what << " row " << i + 1;
        maxErr = std::max(maxErr, std::fabs(got - rows[i].valueDouble));
    }
    std::printf("%s: max error %.3g over %zu rows (tolerance %g)\n", what, maxErr, rows.size(),
                tolerance);
}

}  // namespace

TEST(Fractal, PbrtFBmMatchesEveryRow)
{
    expectRowsMatch(
        readFractalRows("fbm.csv", Compat::Pbrt),
        [](const FractalRow& r) { return fbm<double>(r.p, r.dpdx, r.dpdy, r.params); }, 1e-12,
        "fbm.csv, Compat::Pbrt, double");
}

TEST(Fractal, PbrtTurbulenceMatchesEveryRow)
{
    // Bit-exact Log2 means even the rows at integer octave counts (pbrt's jumps) match.
    expectRowsMatch(
        readFractalRows("turbulence.csv", Compat::Pbrt),
        [](const FractalRow& r) { return turbulence<double>(r.p, r.dpdx, r.dpdy, r.params); },
        1e-12, "turbulence.csv, Compat::Pbrt, double");
}

TEST(Fractal, FloatKernelsWithinOneEMinus5OfDoubleTruth)
{
    expectRowsMatch(
        readFractalRows("fbm.csv", Compat::Pbrt),
        [](const FractalRow& r) { return double(fbm<float>(r.p, r.dpdx, r.dpdy, r.params)); }, 1e-5,
        "fbm.csv, float kernel");
    expectRowsMatch(
        readFractalRows("turbulence.csv", Compat::Pbrt),
        [](const FractalRow& r) {
            return double(turbulence<float>(r.p, r.dpdx, r.dpdy, r.params));
        },
        1e-5, "turbulence.csv, float kernel");
}

TEST(Fractal, FloatFBmAccurateAtHugeCoordinates)
{
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> u(-1, 1);
    FractalParams params;
    params.maxOctaves = 8;
    for (double m : {1e3, 1e6, 1e9}) {
        double maxErr = 0;
        for (int i = 0; i < 5000; ++i) {
            const glm::dvec3 p(m + 10 * u(rng), m * u(rng), -m + u(rng));
            maxErr = std::max(maxErr, std::fabs(double(fbmOctaves<float>(p, 8, params)) -
                                                fbmOctaves<double>(p, 8, params)));
        }
        std::printf("FBm 8 octaves at %g: max|float-double| %.3g\n", m, maxErr);
        EXPECT_LE(maxErr, 1e-5);
    }
}

TEST(Fractal, OctaveCountIsPbrtsFormula)
{
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> e(-20, 3);
    for (int i = 0; i < 10000; ++i) {
        const double len = std::pow(2.0, e(rng));
        const double expected = std::clamp(-1 - std::log2(len), 0.0, 12.0);
        EXPECT_NEAR(octaveCount(len, 12), expected, 1e-12) << len;
        // pbrt's own rule from differentials agrees to rounding.
        EXPECT_NEAR(octaveCountPbrt(glm::dvec3(len, 0, 0), glm::dvec3(0, len * 0.5, 0), 12),
                    expected, 1e-12);
    }
    EXPECT_EQ(octaveCount(0.0, 8), 8.0);    // zero footprint: the maximum
    EXPECT_EQ(octaveCount(1e-30, 8), 8.0);  // clamps to maxOctaves
    EXPECT_EQ(octaveCount(1.0 / 64, 4), 4.0);
    EXPECT_EQ(octaveCount(1.0 / 64, 8), 5.0);
    EXPECT_EQ(octaveCount(0.5, 8), 0.0);  // half a cell: nothing resolvable
    EXPECT_EQ(octaveCount(0.75, 8), 0.0);
    EXPECT_EQ(octaveCount(1e30, 8), 0.0);
    EXPECT_EQ(octaveCount(std::numeric_limits<double>::quiet_NaN(), 8), 0.0);
    EXPECT_EQ(octaveCount(0.25, 8, 1.5), 2.5);  // bias adds octaves
    EXPECT_EQ(octaveCount(0.5, 8, 1.5), 0.0);   // ... but never below half a cell
    EXPECT_EQ(octaveCount(0.8, 8, 1.5), 0.0);
    EXPECT_NEAR(octaveCount(0.5 * std::pow(2.0, -0.5), 8, 1.5), 0.5 + 0.75, 1e-12);  // fading in
    EXPECT_NEAR(octaveCount(1.0 / 32, 12, 1.5) - octaveCount(1.0 / 16, 12, 1.5), 1.0, 1e-12);
    EXPECT_EQ(octaveCount(0.0, 1000000), double(kMaxOctaveLimit));
    EXPECT_EQ(octaveCount(1e-9, -3), 0.0);
    // Halving the footprint adds one octave.
    EXPECT_NEAR(octaveCount(1.0 / 32, 12) - octaveCount(1.0 / 16, 12), 1.0, 1e-15);
}

TEST(Fractal, CorrectedTurbulenceIsContinuousAcrossIntegerOctaveCounts)
{
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> u(-20, 20);
    double maxJumpDefault = 0, maxJumpPbrt = 0;
    for (double omega : {0.5, 0.7, 0.9}) {
        for (int k = 1; k <= 7; ++k) {
            for (int i = 0; i < 200; ++i) {
                const glm::dvec3 p(u(rng), u(rng), u(rng));
                FractalParams params;
                params.omega = omega;
                params.maxOctaves = 8;
                const double below = turbulenceOctaves<double>(p, k - 1e-9, params);
                const double above = turbulenceOctaves<double>(p, k + 1e-9, params);
                maxJumpDefault = std::max(maxJumpDefault, std::fabs(above - below));
                params.compat = Compat::Pbrt;
                maxJumpPbrt = std::max(maxJumpPbrt,
                                       std::fabs(turbulenceOctaves<double>(p, k + 1e-9, params) -
                                                 turbulenceOctaves<double>(p, k - 1e-9, params)));
            }
        }
    }
    std::printf("turbulence jump at integer n: corrected %.3g, pbrt %.3g\n", maxJumpDefault,
                maxJumpPbrt);
    EXPECT_LE(maxJumpDefault, 1e-6);
    EXPECT_GT(maxJumpPbrt, 1e-3);  // pbrt's quirk is real, so this test can tell them apart
}

TEST(Fractal, ClampedTurbulenceOctavesUseTheMeasuredMeanOfAbsNoise)
{
    // Measure E|N| independently of the constant.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0, 256);
    double sum = 0;
    const int n = 2000000;
    for (int i = 0; i < n; ++i) sum += std::fabs(perlin<double>({u(rng), u(rng), u(rng)}));
    const double measured = sum / n;
    std::printf("measured E|N| = %.5f, library constant %.5f\n", measured, kPerlinMeanAbs);
    EXPECT_NEAR(measured, kPerlinMeanAbs, 5e-4);

    // With no resolvable octave, turbulence is exactly the weighted mean.
    FractalParams params;
    params.omega = 0.6;
    params.maxOctaves = 5;
    double expected = 0, o = 1;
    for (int i = 0; i < 5; ++i, o *= 0.6) expected += o * kPerlinMeanAbs;
    EXPECT_NEAR(turbulenceOctaves<double>({1.3, 2.7, 3.1}, 0.0, params), expected, 1e-15);

    // Unbiased: the spatial mean does not depend on how many octaves are resolved.
    for (double nOct : {0.0, 1.5, 3.0, 5.0}) {
        double s = 0;
        std::mt19937_64 r2(4);
        for (int i = 0; i < 200000; ++i)
            s += turbulenceOctaves<double>({u(r2), u(r2), u(r2)}, nOct, params);
        EXPECT_NEAR(s / 200000, expected, 3e-3) << "n = " << nOct;
    }
}

TEST(Fractal, FBmIsZeroWithoutOctavesAndBoundedByWeights)
{
    FractalParams params;
    params.omega = 0.7;
    params.maxOctaves = 8;
    EXPECT_EQ(fbmOctaves<double>({1.2, 3.4, 5.6}, 0.0, params), 0.0);
    EXPECT_EQ(fbm<double>({1.2, 3.4, 5.6}, {0.6, 0, 0}, {0, 0, 0}, params), 0.0);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-100, 100);
    const double bound = kPerlinBound * fractalWeightSum(8, 0.7);
    for (int i = 0; i < 20000; ++i) {
        EXPECT_LE(std::fabs(fbmOctaves<double>({u(rng), u(rng), u(rng)}, 8, params)), bound);
    }
}

TEST(Fractal, SeedsDecorrelateOctavesAndSeedZeroIsPbrt)
{
    FractalParams a, b;
    b.seed = 42;
    const glm::dvec3 p(1.3, -2.25, 7.5);
    EXPECT_NE(fbmOctaves<double>(p, 6, a), fbmOctaves<double>(p, 6, b));
    // Seed 0 equals the plain octave sum of pbrt's noise.
    double expected = 0, lambda = 1, o = 1;
    for (int i = 0; i < 6; ++i, lambda *= 1.99, o *= 0.5)
        expected += o * perlin<double>(lambda * p);
    EXPECT_EQ(fbmOctaves<double>(p, 6, a), expected);
}

TEST(Fractal, ExtremeParametersStayFinite)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    FractalParams params;
    params.maxOctaves = 1000000;
    for (double n : {0.0, 1e-300, 0.5, 1e6, nan}) {
        for (double omega : {0.0, 1.0}) {
            params.omega = omega;
            EXPECT_TRUE(std::isfinite(fbmOctaves<double>({1e15, -3.5, 2.25}, n, params)));
            EXPECT_TRUE(std::isfinite(turbulenceOctaves<double>({1e15, -3.5, 2.25}, n, params)));
        }
    }
}
