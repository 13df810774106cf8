// Worley cellular noise: the exact search against brute force, the point process's statistics
// and determinism, precision at large coordinates, and the parameters' validation.

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace vdbnoise;

namespace {

constexpr WorleyMetric kMetrics[] = {WorleyMetric::Euclidean, WorleyMetric::Manhattan,
                                     WorleyMetric::Chebyshev};

double metricDistance(WorleyMetric metric, const glm::dvec3& v)
{
    switch (metric) {
        case WorleyMetric::Manhattan: return std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z);
        case WorleyMetric::Chebyshev:
            return std::max(std::fabs(v.x), std::max(std::fabs(v.y), std::fabs(v.z)));
        case WorleyMetric::Euclidean: break;
    }
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

// A uniform double in [lo, hi) from 53 bits of a fixed-seed generator (no std:: distribution, so
// the query points are the same with every standard library).
double uniform(std::mt19937_64& rng, double lo, double hi)
{
    return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53);
}

struct BruteForce {
    std::vector<double> sorted;  // every distance found, ascending
    glm::i64vec3 nearestCube{0};
    int radius = 0;
};

// The k smallest distances from the point cube + f by listing every point of the block of cubes
// within Chebyshev offset R, growing R until the block is provably complete: a point outside the
// block lies beyond one of its faces, so some |Δ_a| ≥ R + min(f_a, 1 − f_a), and every metric is at
// least max |Δ_a|. Once the k-th smallest distance found is below that, no point outside can
// displace it. Displacements are (cube delta − f) + offset, never absolute coordinates.
BruteForce bruteForce(const glm::i64vec3& cube, const glm::dvec3& f, WorleyMetric metric,
                      const WorleyPointProcess& process, int k)
{
    double faceGap = 1.0;
    for (int a = 0; a < 3; ++a) faceGap = std::min(faceGap, std::min(f[a], 1.0 - f[a]));
    for (int r = 1; r <= 64; ++r) {
        std::vector<std::pair<double, glm::i64vec3>> all;
        for (int64_t dx = -r; dx <= r; ++dx) {
            for (int64_t dy = -r; dy <= r; ++dy) {
                for (int64_t dz = -r; dz <= r; ++dz) {
                    const glm::i64vec3 c(cube.x + dx, cube.y + dy, cube.z + dz);
                    const glm::dvec3 base(double(dx) - f.x, double(dy) - f.y, double(dz) - f.z);
                    process.forEachOffset(c, [&](const glm::dvec3& o) {
                        all.emplace_back(metricDistance(metric, base + o), c);
                    });
                }
            }
        }
        std::stable_sort(all.begin(), all.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        if (int(all.size()) >= k && all[k - 1].first < r + faceGap - 1e-12) {
            BruteForce b;
            for (const auto& e : all) b.sorted.push_back(e.first);
            b.nearestCube = all[0].second;
            b.radius = r;
            return b;
        }
    }
    ADD_FAILURE() << "brute force did not complete within radius 64";
    return {};
}

glm::dvec3 randomPoint(std::mt19937_64& rng, double extent)
{
    return glm::dvec3(uniform(rng, -extent, extent), uniform(rng, -extent, extent),
                      uniform(rng, -extent, extent));
}

void checkAgainstBruteForce(double density, int points, uint64_t rngSeed)
{
    std::mt19937_64 rng(rngSeed);
    const uint32_t seed = uint32_t(rngSeed);
    const WorleyPointProcess process(density, seed);
    for (WorleyMetric metric : kMetrics) {
        SCOPED_TRACE(std::string("density ") + std::to_string(density) + ", metric " +
                     worleyMetricName(metric));
        int radiusMax = 0;
        for (int i = 0; i < points; ++i) {
            const glm::dvec3 p = randomPoint(rng, 100.0);
            const glm::i64vec3 cube(int64_t(std::floor(p.x)), int64_t(std::floor(p.y)),
                                    int64_t(std::floor(p.z)));
            const glm::dvec3 f = p - glm::floor(p);
            const BruteForce truth = bruteForce(cube, f, metric, process, kWorleyMaxOrder);
            ASSERT_GE(truth.sorted.size(), size_t(kWorleyMaxOrder));
            radiusMax = std::max(radiusMax, truth.radius);

            const WorleyResult r = worleyNearest(p, kWorleyMaxOrder, metric, process);
            ASSERT_EQ(r.count, kWorleyMaxOrder);
            for (int k = 0; k < kWorleyMaxOrder; ++k) {
                ASSERT_NEAR(r.distance[k], truth.sorted[k], 1e-9)
                    << "F" << k + 1 << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
            }
            if (truth.sorted[1] - truth.sorted[0] > 1e-12) {
                EXPECT_EQ(r.nearestCube, truth.nearestCube);
            }

            // The per-feature entry point, each k searched on its own.
            WorleyParams params{density, metric, WorleyFeature::F1, seed};
            for (WorleyFeature feature : {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F3,
                                          WorleyFeature::F2MinusF1}) {
                params.feature = feature;
                const double expected = feature == WorleyFeature::F2MinusF1
                                            ? truth.sorted[1] - truth.sorted[0]
                                            : truth.sorted[worleyOrder(feature) - 1];
                ASSERT_NEAR(worley(p, params), expected, 1e-9) << worleyFeatureName(feature);
            }
            EXPECT_LE(r.distance[0], r.distance[1]);
            EXPECT_LE(r.distance[1], r.distance[2]);
            EXPECT_LE(r.distance[2], r.distance[3]);
        }
        testing::Test::RecordProperty("brute_force_radius_" + std::string(worleyMetricName(metric)),
                                      radiusMax);
    }
}

}  // namespace

TEST(TestWorley, MatchesBruteForceAtDensity005)
{
    checkAgainstBruteForce(0.05, 2000, 11);
}
TEST(TestWorley, MatchesBruteForceAtDensity03)
{
    checkAgainstBruteForce(0.3, 2000, 12);
}
TEST(TestWorley, MatchesBruteForceAtDensity1)
{
    checkAgainstBruteForce(1.0, 2000, 13);
}
TEST(TestWorley, MatchesBruteForceAtDensity4)
{
    checkAgainstBruteForce(4.0, 2000, 14);
}
TEST(TestWorley, MatchesBruteForceAtDensity8)
{
    checkAgainstBruteForce(8.0, 2000, 15);
}
TEST(TestWorley, MatchesBruteForceAtDensityLimits)
{
    checkAgainstBruteForce(kWorleyMinDensity, 200, 16);
    checkAgainstBruteForce(kWorleyMaxDensity, 300, 17);
}

TEST(TestWorley, MetricsAreOrdered)
{
    // Chebyshev ≤ Euclidean ≤ Manhattan for every displacement, so for every order statistic.
    std::mt19937_64 rng(21);
    const WorleyPointProcess process(1.0, 3);
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 p = randomPoint(rng, 50.0);
        const WorleyResult c = worleyNearest(p, 4, WorleyMetric::Chebyshev, process);
        const WorleyResult e = worleyNearest(p, 4, WorleyMetric::Euclidean, process);
        const WorleyResult m = worleyNearest(p, 4, WorleyMetric::Manhattan, process);
        for (int k = 0; k < 4; ++k) {
            EXPECT_LE(c.distance[k], e.distance[k]);
            EXPECT_LE(e.distance[k], m.distance[k]);
        }
    }
}

TEST(TestWorley, ZeroAtFeaturePoints)
{
    // Through the split query (cube, fraction): exactly 0 at any cube, also beyond int32.
    const WorleyPointProcess process(2.0, 5);
    int tested = 0;
    for (int64_t base : {int64_t(0), int64_t(-7), int64_t(3000000000), int64_t(-5000000000000)}) {
        for (int64_t i = 0; i < 4; ++i) {
            const glm::i64vec3 cube(base + i, -base + 2 * i, base - 3 * i);
            process.forEachOffset(cube, [&](const glm::dvec3& o) {
                for (WorleyMetric metric : kMetrics) {
                    const WorleyResult r = worleyNearest(cube, o, 2, metric, process);
                    EXPECT_EQ(r.distance[0], 0.0);
                    EXPECT_GT(r.distance[1], 0.0);
                    EXPECT_EQ(r.nearestCube, cube);
                }
                ++tested;
            });
        }
    }
    EXPECT_GT(tested, 20);

    // Through noise-space points: exact where cube + offset is exact (cubes 0 and −1), within the
    // rounding of the coordinate elsewhere.
    tested = 0;
    for (int64_t i = -3; i < 3; ++i) {
        for (int64_t j = -3; j < 3; ++j) {
            for (int64_t k = -3; k < 3; ++k) {
                const glm::i64vec3 cube(i, j, k);
                const bool exact = i >= -1 && i <= 0 && j >= -1 && j <= 0 && k >= -1 && k <= 0;
                for (const glm::dvec3& p : worleyFeaturePoints(cube, 2.0, 5)) {
                    for (WorleyMetric metric : kMetrics) {
                        const double f1 = worley(p, {2.0, metric, WorleyFeature::F1, 5});
                        if (exact) {
                            EXPECT_EQ(f1, 0.0);
                            ++tested;
                        } else {
                            EXPECT_LE(f1, 4e-16 * 3);
                        }
                    }
                }
            }
        }
    }
    EXPECT_GT(tested, 10);
}

TEST(TestWorley, ContinuousAcrossCubeFaces)
{
    // Each F_k is 1-Lipschitz in its metric, and a step along one axis has the same length in all
    // three, so points 1e-9 apart across a face differ by at most 1e-9 (F2 − F1: 2e-9).
    std::mt19937_64 rng(31);
    for (double density : {0.3, 1.0, 8.0}) {
        const WorleyPointProcess process(density, 9);
        for (WorleyMetric metric : kMetrics) {
            for (int i = 0; i < 3000; ++i) {
                glm::dvec3 p = randomPoint(rng, 40.0);
                const int axis = i % 3;
                const double face = std::round(p[axis]);
                glm::dvec3 a = p, b = p;
                a[axis] = face - 5e-10;
                b[axis] = face + 5e-10;
                const double step = b[axis] - a[axis];
                const WorleyResult ra = worleyNearest(a, 4, metric, process);
                const WorleyResult rb = worleyNearest(b, 4, metric, process);
                for (int k = 0; k < 4; ++k) {
                    ASSERT_LE(std::fabs(ra.distance[k] - rb.distance[k]), step + 1e-14)
                        << "F" << k + 1 << " " << worleyMetricName(metric);
                }
                ASSERT_LE(std::fabs((ra.distance[1] - ra.distance[0]) -
                                    (rb.distance[1] - rb.distance[0])),
                          2 * step + 1e-14);
            }
        }
    }
}

TEST(TestWorley, PoissonStatistics)
{
    // 1e5 cubes: the count's mean (standard error √(λ/1e5)) and variance match Poisson(λ), and
    // so does the share of empty cubes e^−λ; offsets are uniform in [0, 1).
    for (double density : {1.0, 4.0}) {
        const WorleyPointProcess process(density, 17);
        double sum = 0, sumSq = 0, empty = 0, offsetSum = 0, offsets = 0;
        const int64_t n = 100000;
        for (int64_t i = 0; i < n; ++i) {
            const glm::i64vec3 cube(i % 47 - 20, (i / 47) % 47 - 20, i / (47 * 47) - 20);
            const int c = process.forEachOffset(cube, [&](const glm::dvec3& o) {
                for (int a = 0; a < 3; ++a) {
                    ASSERT_GE(o[a], 0.0);
                    ASSERT_LT(o[a], 1.0);
                    offsetSum += o[a];
                    ++offsets;
                }
            });
            EXPECT_EQ(c, process.pointCount(cube));
            sum += c;
            sumSq += double(c) * c;
            empty += c == 0;
        }
        const double mean = sum / n;
        const double variance = sumSq / n - mean * mean;
        EXPECT_NEAR(mean, density, 0.01 * density) << "density " << density;
        EXPECT_NEAR(variance, density, 0.03 * density) << "density " << density;
        EXPECT_NEAR(empty / n, std::exp(-density), 0.005) << "density " << density;
        EXPECT_NEAR(offsetSum / offsets, 0.5, 0.005) << "density " << density;
    }
}

TEST(TestWorley, FeaturePointsAreCubePlusOffset)
{
    const WorleyPointProcess process(4.0, 2);
    for (int64_t i = -2; i <= 2; ++i) {
        const glm::i64vec3 cube(i, 3 * i, -i);
        std::vector<glm::dvec3> offsets;
        process.forEachOffset(cube, [&](const glm::dvec3& o) { offsets.push_back(o); });
        const std::vector<glm::dvec3> points = worleyFeaturePoints(cube, 4.0, 2);
        ASSERT_EQ(points.size(), offsets.size());
        for (size_t n = 0; n < points.size(); ++n) {
            EXPECT_EQ(points[n],
                      glm::dvec3(double(cube.x), double(cube.y), double(cube.z)) + offsets[n]);
            EXPECT_EQ(glm::floor(points[n]),
                      glm::dvec3(double(cube.x), double(cube.y), double(cube.z)));
        }
    }
}

TEST(TestWorley, SeedsGiveDifferentPoints)
{
    int shared = 0, total = 0;
    for (int64_t i = 0; i < 200; ++i) {
        const glm::i64vec3 cube(i, -i, 2 * i);
        const std::vector<glm::dvec3> a = worleyFeaturePoints(cube, 2.0, 0);
        const std::vector<glm::dvec3> b = worleyFeaturePoints(cube, 2.0, 1);
        for (const glm::dvec3& p : a) {
            ++total;
            shared += std::find(b.begin(), b.end(), p) != b.end();
        }
    }
    EXPECT_GT(total, 300);
    EXPECT_EQ(shared, 0);
    EXPECT_NE(worley(glm::dvec3(0.5), {1.0, WorleyMetric::Euclidean, WorleyFeature::F1, 0}),
              worley(glm::dvec3(0.5), {1.0, WorleyMetric::Euclidean, WorleyFeature::F1, 1}));
}

TEST(TestWorley, SameSeedInAnotherProcess)
{
    // A child process lists points and F1 values as hex floats; they must equal ours to the bit.
    const auto describe = [] {
        std::string s;
        char buf[128];
        for (int64_t i = -5; i < 5; ++i) {
            for (const glm::dvec3& p : worleyFeaturePoints(glm::i64vec3(i, 7, -i), 3.0, 42)) {
                std::snprintf(buf, sizeof(buf), "%a %a %a\n", p.x, p.y, p.z);
                s += buf;
            }
            const double f3 = worley(glm::dvec3(double(i) + 0.25, 7.5, 0.125 - double(i)),
                                     {0.5, WorleyMetric::Manhattan, WorleyFeature::F3, 42});
            std::snprintf(buf, sizeof(buf), "%a\n", f3);
            s += buf;
        }
        return s;
    };
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        close(fds[0]);
        const std::string s = describe();
        size_t done = 0;
        while (done < s.size()) {
            const ssize_t w = write(fds[1], s.data() + done, s.size() - done);
            if (w <= 0) _exit(2);
            done += size_t(w);
        }
        close(fds[1]);
        _exit(0);
    }
    close(fds[1]);
    std::string child;
    char buf[4096];
    for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) child.append(buf, size_t(n));
    close(fds[0]);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    EXPECT_EQ(child, describe());
    EXPECT_GT(child.size(), 200u);
}

TEST(TestWorley, GoldenValues)
{
    // The point process is part of the noise's definition: these bits must not change on any
    // machine or build (a change here changes every Worley volume users have made).
    EXPECT_EQ(detail::worleyCubeHash(glm::i64vec3(1, 2, 3), 0), 0x9f71aced1e96c474ull);
    const WorleyPointProcess process(2.0, 7);
    const std::vector<std::vector<glm::dvec3>> expected = {
        {{0x1.d66f14b3950c1p-1, 0x1.985c72e73241p-3, 0x1.395eba52011eep-2},
         {0x1.caf2e80c058p-1, 0x1.83b967c6c404p-6, 0x1.89428d15af47cp-1}},
        {{0x1.5034dd8ec76c8p-2, 0x1.41464e37f0559p-1, 0x1.c9574dbd2554ap-1}},
        {{0x1.beb3cac0f2ddap-2, 0x1.44c5911177da8p-3, 0x1.4223c475f2b6p-3},
         {0x1.a6ca67fec551cp-3, 0x1.95b33448eac6ap-1, 0x1.24d6bdebb596ep-2},
         {0x1.a9c72c7d4fec4p-1, 0x1.17f883112ea94p-3, 0x1.93794e3e26a9ep-1}},
    };
    for (int c = 0; c < 3; ++c) {
        std::vector<glm::dvec3> got;
        process.forEachOffset(glm::i64vec3(c, -2, 3),
                              [&](const glm::dvec3& o) { got.push_back(o); });
        EXPECT_EQ(got, expected[c]) << "cube " << c;
    }
    const double expectedF[3][4] = {
        {0x1.c2eb898be0258p-2, 0x1.001d769269971p+0, 0x1.012c741e98ffp+0, 0x1.19a9cc6b629dap+0},
        {0x1.35de8fa1286f1p-1, 0x1.7c4aa83b8f85bp+0, 0x1.8223f6517643bp+0, 0x1.a7c2612c93896p+0},
        {0x1.ac8c4c02978d4p-2, 0x1.9884d85b00209p-1, 0x1.d197a46b05e8fp-1, 0x1.d3076e4b2e653p-1},
    };
    for (int m = 0; m < 3; ++m) {
        const WorleyResult r =
            worleyNearest(glm::dvec3(0.3, 0.4, 0.5), 4, {1.0, kMetrics[m], WorleyFeature::F1, 0});
        for (int k = 0; k < 4; ++k) EXPECT_EQ(r.distance[k], expectedF[m][k]) << m << " " << k;
        EXPECT_EQ(r.nearestCube, glm::i64vec3(-1, 0, 0));
    }
}

TEST(TestWorley, ExpNegativeMatchesLibm)
{
    double worst = 0;
    for (int i = 0; i <= 64000; ++i) {
        const double x = i * 1e-3;
        worst = std::max(worst, std::fabs(detail::expNegative(x) / std::exp(-x) - 1.0));
    }
    EXPECT_LT(worst, 1e-13);
    EXPECT_EQ(detail::expNegative(0.0), 1.0);
}

TEST(TestWorley, AccurateAtLargeCoordinates)
{
    // At 1e12 + 0.3 the fraction is exact, and the search works on (cube delta, fraction): the
    // result matches a brute force on the same split as closely as near the origin. Cube indices
    // beyond int32 are distinct cubes (no truncation of the index in the hash).
    std::mt19937_64 rng(41);
    const WorleyPointProcess process(1.0, 8);
    for (double base : {1e12, -1e12, 3e9, -4.5e15}) {
        for (WorleyMetric metric : kMetrics) {
            for (int i = 0; i < 100; ++i) {
                const glm::dvec3 p(base + 0.3 + double(i % 10), -base / 2 + uniform(rng, 0, 8),
                                   base + uniform(rng, 0, 8));
                glm::i64vec3 cube;
                glm::dvec3 f;
                ASSERT_TRUE(splitWorleyPoint(p, cube, f));
                for (int a = 0; a < 3; ++a) {
                    ASSERT_EQ(double(cube[a]) + f[a], p[a]);  // the split is exact
                    ASSERT_EQ(double(cube[a]), std::floor(p[a]));
                }
                const BruteForce truth = bruteForce(cube, f, metric, process, 3);
                const WorleyResult r = worleyNearest(p, 3, metric, process);
                for (int k = 0; k < 3; ++k) ASSERT_NEAR(r.distance[k], truth.sorted[k], 1e-9);
                const WorleyResult local = worleyNearest(cube, f, 3, metric, process);
                for (int k = 0; k < 3; ++k) EXPECT_EQ(local.distance[k], r.distance[k]);
            }
        }
    }
    // 1e12 + 0.3: the fraction is 0.3 to the double's resolution at 1e12 (2^-13).
    glm::i64vec3 cube;
    glm::dvec3 f;
    ASSERT_TRUE(splitWorleyPoint(glm::dvec3(1e12 + 0.3, 0.3, 0.3), cube, f));
    EXPECT_EQ(cube, glm::i64vec3(1000000000000, 0, 0));
    EXPECT_NEAR(f.x, 0.3, 0x1.0p-13);

    // Beyond int32: a cube index and the same index modulo 2^32 hold different points.
    const glm::i64vec3 big(3000000000, -3000000000, 5000000000);
    const glm::i64vec3 wrapped(big.x - (int64_t(1) << 32), big.y + (int64_t(1) << 32),
                               big.z - (int64_t(1) << 32));
    const WorleyPointProcess dense(8.0, 0);
    std::vector<glm::dvec3> a, b;
    dense.forEachOffset(big, [&](const glm::dvec3& o) { a.push_back(o); });
    dense.forEachOffset(wrapped, [&](const glm::dvec3& o) { b.push_back(o); });
    ASSERT_FALSE(a.empty());
    EXPECT_NE(a, b);
    const glm::dvec3 corner(double(big.x), double(big.y), double(big.z));
    for (const glm::dvec3& p : worleyFeaturePoints(big, 8.0, 0)) {
        EXPECT_EQ(glm::floor(p), corner);
    }
}

TEST(TestWorley, NonFiniteAndHugeInput)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (WorleyFeature feature : {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F3,
                                  WorleyFeature::F4, WorleyFeature::F2MinusF1}) {
        const WorleyParams params{1.0, WorleyMetric::Euclidean, feature, 0};
        for (const glm::dvec3& p : {glm::dvec3(nan, 0, 0), glm::dvec3(0, inf, 0),
                                    glm::dvec3(0, 0, -inf), glm::dvec3(nan)}) {
            EXPECT_EQ(worley(p, params), 0.0);
        }
    }
    const WorleyResult r = worleyNearest(glm::dvec3(nan), 3, WorleyParams{});
    EXPECT_EQ(r.count, 3);
    EXPECT_EQ(r.distance[0], 0.0);
    EXPECT_EQ(r.distance[2], 0.0);

    // Coordinates beyond ±9e18 are clamped to ±9e18: finite, and equal to the value there.
    for (WorleyMetric metric : kMetrics) {
        const WorleyParams params{1.0, metric, WorleyFeature::F2, 4};
        const double atLimit = worley(glm::dvec3(9e18, 0.5, -9e18), params);
        EXPECT_TRUE(std::isfinite(atLimit));
        EXPECT_GT(atLimit, 0.0);
        EXPECT_EQ(worley(glm::dvec3(1e19, 0.5, -1e300), params), atLimit);
        EXPECT_EQ(worley(glm::dvec3(std::numeric_limits<double>::max(), 0.5, -1e25), params),
                  atLimit);
    }
}

TEST(TestWorley, LowDensityHighOrderTerminates)
{
    std::mt19937_64 rng(51);
    const WorleyPointProcess process(kWorleyMinDensity, 1);
    for (WorleyMetric metric : kMetrics) {
        for (int i = 0; i < 200; ++i) {
            const WorleyResult r = worleyNearest(randomPoint(rng, 1e6), 4, metric, process);
            EXPECT_TRUE(std::isfinite(r.distance[3]));
            EXPECT_GT(r.distance[3], r.distance[0]);
        }
    }
}

TEST(TestWorley, Validation)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (double density :
         {0.0, -1.0, nan, 64.0001, 100.0, 0.0099, std::numeric_limits<double>::infinity()}) {
        WorleyParams params;
        params.density = density;
        try {
            validate(params);
            ADD_FAILURE() << "density " << density << " accepted";
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
        }
        EXPECT_THROW(WorleyPointProcess(density, 0), ValueError);
        EXPECT_THROW(worleyFeaturePoints(glm::i64vec3(0), density, 0), ValueError);
        EXPECT_THROW(worley(glm::dvec3(0.5), params), ValueError);
    }
    for (double density : {kWorleyMinDensity, 1.0, kWorleyMaxDensity}) {
        WorleyParams params;
        params.density = density;
        EXPECT_NO_THROW(validate(params));
    }
    WorleyParams bad;
    bad.metric = static_cast<WorleyMetric>(7);
    EXPECT_THROW(validate(bad), ValueError);
    bad = WorleyParams{};
    bad.feature = static_cast<WorleyFeature>(-1);
    EXPECT_THROW(validate(bad), ValueError);

    const WorleyPointProcess process(1.0, 0);
    EXPECT_THROW(worleyNearest(glm::dvec3(0.5), 0, WorleyMetric::Euclidean, process), ValueError);
    EXPECT_THROW(worleyNearest(glm::dvec3(0.5), 5, WorleyMetric::Euclidean, process), ValueError);
    EXPECT_THROW(worleyNearest(glm::i64vec3(0), glm::dvec3(0.5, 1.5, 0.5), 1,
                               WorleyMetric::Euclidean, process),
                 ValueError);
    EXPECT_THROW(
        worleyNearest(glm::i64vec3(0), glm::dvec3(nan), 1, WorleyMetric::Euclidean, process),
        ValueError);
    WorleyResult one;
    one.count = 1;
    EXPECT_THROW(worleyFeatureValue(one, WorleyFeature::F2), ValueError);
}

TEST(TestWorley, Names)
{
    for (WorleyFeature f : {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F3,
                            WorleyFeature::F4, WorleyFeature::F2MinusF1}) {
        EXPECT_EQ(parseWorleyFeature(worleyFeatureName(f)), f);
    }
    for (WorleyMetric m : kMetrics) EXPECT_EQ(parseWorleyMetric(worleyMetricName(m)), m);
    EXPECT_EQ(parseWorleyFeature("F2-F1"), WorleyFeature::F2MinusF1);
    EXPECT_EQ(parseWorleyFeature("f3"), WorleyFeature::F3);
    EXPECT_EQ(parseWorleyMetric("Chebyshev"), WorleyMetric::Chebyshev);
    EXPECT_EQ(worleyOrder(WorleyFeature::F2MinusF1), 2);
    EXPECT_EQ(worleyOrder(WorleyFeature::F4), 4);
    try {
        parseWorleyFeature("F5");
        ADD_FAILURE();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("F1, F2, F3, F4, F2-F1"), std::string::npos);
    }
    try {
        parseWorleyMetric("euclid");
        ADD_FAILURE();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("euclidean, manhattan, chebyshev"), std::string::npos);
    }
}

TEST(TestWorley, PointApi)
{
    EXPECT_EQ(parseNoiseType("worley"), NoiseType::Worley);
    EXPECT_STREQ(noiseTypeName(NoiseType::Worley), "worley");
    EXPECT_EQ(channelNames(NoiseType::Worley), std::vector<std::string>{"value"});
    NoiseSpec spec;
    spec.type = NoiseType::Worley;
    spec.worley = {0.3, WorleyMetric::Chebyshev, WorleyFeature::F2MinusF1, 6};
    EXPECT_NO_THROW(validate(spec));
    std::mt19937_64 rng(61);
    for (int i = 0; i < 100; ++i) {
        const glm::dvec3 p = randomPoint(rng, 20.0);
        double out[3] = {-1, -1, -1};
        evaluate(spec, p, glm::dvec3(0), glm::dvec3(0), Precision::Double, out);
        EXPECT_EQ(out[0], worley(p, spec.worley));
        evaluate(spec, p, glm::dvec3(0), glm::dvec3(0), Precision::Float, out);
        EXPECT_EQ(out[0], worley(p, spec.worley));
    }
    spec.worley.density = 0.0;
    EXPECT_THROW(validate(spec), ValueError);
}
