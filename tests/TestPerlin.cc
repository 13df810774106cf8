// Perlin noise against pbrt's reference values and its defining properties.

#include "TestUtil.h"

#include "vdbnoise/noise/Perlin.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace vdbnoise;

namespace {

const test::CsvTable& noiseTable()
{
    static const test::CsvTable t = test::readCsv(test::dataPath("noise.csv"));
    return t;
}

glm::dvec3 rowPoint(const test::CsvTable& t, size_t i)
{
    return glm::dvec3(t.at(i, "x"), t.at(i, "y"), t.at(i, "z"));
}

}  // namespace

TEST(Perlin, DoubleMatchesPbrtEveryRow)
{
    const auto& t = noiseTable();
    ASSERT_EQ(t.rows.size(), 2062u);
    double maxErr = 0;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        const double expected = t.at(i, "noise_double");
        const double got = perlin<double>(rowPoint(t, i));
        EXPECT_NEAR(got, expected, 1e-12) << "row " << i + 1;
        maxErr = std::max(maxErr, std::fabs(got - expected));
    }
    std::printf("noise.csv: max |double - pbrt double| = %.3g over %zu rows\n", maxErr,
                t.rows.size());
}

TEST(Perlin, KenPerlinReferencePoint)
{
    // Perlin's Java ImprovedNoise gives this value at (3.14, 42, 7); pbrt agrees there.
    EXPECT_EQ(perlin(3.14, 42, 7), 0.13691995878400012);
}

TEST(Perlin, FloatKernelWithinOneEMinus5OfDoubleTruthAtEveryMagnitude)
{
    const auto& t = noiseTable();
    double maxErr = 0;
    for (size_t i = 0; i < t.rows.size(); ++i) {
        const double expected = t.at(i, "noise_double");
        const double got = perlin<float>(rowPoint(t, i));
        EXPECT_NEAR(got, expected, 1e-5) << "row " << i + 1;
        maxErr = std::max(maxErr, std::fabs(got - expected));
    }
    std::printf(
        "noise.csv: max |float kernel - pbrt double| = %.3g (pbrt's own float build "
        "is off by ~0.2 at 1e6)\n",
        maxErr);
}

TEST(Perlin, FloatVsDoubleByMagnitude)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    std::printf("magnitude  max|float-double|\n");
    for (int e = 0; e <= 9; ++e) {
        const double m = std::pow(10.0, e);
        double maxErr = 0;
        for (int i = 0; i < 20000; ++i) {
            const glm::dvec3 p(m * u(rng), m * u(rng), m * u(rng));
            maxErr = std::max(maxErr, std::fabs(double(perlin<float>(p)) - perlin<double>(p)));
        }
        std::printf("1e%-8d %.3g\n", e, maxErr);
        EXPECT_LE(maxErr, 1e-5) << "magnitude 1e" << e;
    }
}

TEST(Perlin, ZeroAtLatticePoints)
{
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int64_t> cell(-(int64_t(1) << 40), int64_t(1) << 40);
    for (int i = 0; i < 100000; ++i) {
        const glm::dvec3 p(double(cell(rng)), double(cell(rng)), double(cell(rng)));
        ASSERT_EQ(perlin<double>(p), 0.0) << p.x << " " << p.y << " " << p.z;
        ASSERT_EQ(perlin<float>(p), 0.0f);
    }
}

TEST(Perlin, Period256OnEachAxis)
{
    // Dyadic fractions keep p + 256k exact, so the values must be bit-identical.
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<int64_t> q(-(int64_t(1) << 30), int64_t(1) << 30);
    for (int i = 0; i < 20000; ++i) {
        const glm::dvec3 p(q(rng) / 1024.0, q(rng) / 1024.0, q(rng) / 1024.0);
        const double v = perlin<double>(p);
        for (int a = 0; a < 3; ++a) {
            for (double k : {-3.0, 1.0, 1e6}) {
                glm::dvec3 s = p;
                s[a] += 256.0 * k;
                ASSERT_EQ(perlin<double>(s), v) << "axis " << a << " shift " << k;
            }
        }
    }
}

TEST(Perlin, RangeMeanAndSpread)
{
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 256);
    double maxAbs = 0, sum = 0, sum2 = 0;
    const int n = 1000000;
    for (int i = 0; i < n; ++i) {
        const double v = perlin<double>(glm::dvec3(u(rng), u(rng), u(rng)));
        maxAbs = std::max(maxAbs, std::fabs(v));
        sum += v;
        sum2 += v * v;
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    std::printf("1e6 samples: max|N| %.4f mean %.5f std %.4f\n", maxAbs, mean, sd);
    EXPECT_LE(maxAbs, kPerlinBound);
    EXPECT_GT(maxAbs, 0.9);  // the range is really used
    EXPECT_NEAR(mean, 0.0, 2e-3);
    EXPECT_NEAR(sd, 0.268, 2e-3);
}

TEST(Perlin, HugeAndNonFiniteInputsAreFiniteAndPeriodic)
{
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(-1, 1);
    std::uniform_int_distribution<int> ex(0, 308);
    const double specials[] = {nan,  inf,    -inf,    DBL_MAX,  -DBL_MAX,
                               1e15, -1e300, DBL_MIN, 4.9e-324, -0.0};
    int nonFinite = 0;
    for (int i = 0; i < 1000000; ++i) {
        glm::dvec3 p;
        for (int a = 0; a < 3; ++a) {
            const int kind = int(rng() % 8);
            p[a] = kind == 0   ? specials[rng() % 10]
                   : kind == 1 ? u(rng) * 1e15
                               : u(rng) * std::pow(10.0, ex(rng));
        }
        const double d = perlin<double>(p);
        const float f = perlin<float>(p);
        nonFinite += !std::isfinite(d) || !std::isfinite(f);
        if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
            ASSERT_EQ(d, 0.0);
            ASSERT_EQ(f, 0.0f);
        }
    }
    EXPECT_EQ(nonFinite, 0);

    // Consistent with the period: a huge coordinate equals its residue mod 256.
    for (double x : {1e15 + 0.375, -1e15 - 0.625, -1e300, 1e300, DBL_MAX, 3.0e9 + 0.5}) {
        double r = std::fmod(x, 256.0);
        if (r < 0) r += 256.0;
        EXPECT_EQ(perlin(x, 0.3, 0.7), perlin(r, 0.3, 0.7)) << x;
        EXPECT_EQ(perlin(0.3, x, 0.7), perlin(0.3, r, 0.7)) << x;
        EXPECT_EQ(perlin(0.3, 0.7, x), perlin(0.3, 0.7, r)) << x;
    }
}

TEST(Perlin, SeedZeroIsPbrtAndOtherSeedsShiftTheLattice)
{
    EXPECT_EQ(detail::seedOffset(0, 0), glm::ivec3(0));
    EXPECT_EQ(detail::seedOffset(0, 5), glm::ivec3(0));
    const glm::ivec3 o1 = detail::seedOffset(1, 0);
    EXPECT_NE(o1, detail::seedOffset(2, 0));
    EXPECT_NE(o1, detail::seedOffset(1, 1));  // octaves decorrelated
    for (int a = 0; a < 3; ++a) {
        EXPECT_GE(o1[a], 0);
        EXPECT_LT(o1[a], 256);
    }
    // A seed is an exact whole-cell shift of the domain.
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-50, 50);
    int differ = 0;
    for (int i = 0; i < 1000; ++i) {
        const glm::dvec3 p(u(rng), u(rng), u(rng));
        const double seeded = perlin(p.x, p.y, p.z, 1);
        // p + o1 may round, so compare with a tolerance.
        EXPECT_NEAR(seeded, perlin<double>(p + glm::dvec3(o1)), 1e-12);
        differ += seeded != perlin(p.x, p.y, p.z);
    }
    EXPECT_GT(differ, 990);
}

TEST(Perlin, PermutationIsAPermutationRepeatedTwice)
{
    int seen[256] = {};
    for (int i = 0; i < 256; ++i) {
        ++seen[detail::kPerlinPerm[i]];
        EXPECT_EQ(detail::kPerlinPerm[i], detail::kPerlinPerm[i + 256]);
    }
    for (int i = 0; i < 256; ++i) EXPECT_EQ(seen[i], 1) << i;
}
