// Numerical stress (reliability issue, parts 1, 4 and 5): coordinates from 0 and denormals to
// ±DBL_MAX, NaN and ±Inf; footprints from 0 to 1e30 and NaN; octave counts up to 10⁶; omega at
// and beyond its limits; Worley at its density limits; voxel sizes 1e-6 (refused) to 1e6; grids
// 1e9 away from the origin. Every result must be finite and in its documented range, and where a
// reference exists (the period-reduced point, the double kernel, brute-force Worley, the same grid
// at the origin) accurate; each test prints its table of maximum errors. Then determinism (the
// same command writes the same bytes for any thread count) and load (512³ runs and their peak
// memory, and a run over --max-memory refused before it allocates).

#include "TestUtil.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace vdbnoise;
using vdbnoise::test::runShell;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDenormMin = std::numeric_limits<double>::denorm_min();

/// A row of the coordinate table: points whose coordinates all have one magnitude.
struct Magnitude {
    const char* label;
    double value;  ///< 0, a tiny value, -1 for "denormal", or the magnitude M
};

const Magnitude kMagnitudes[] = {
    {"0", 0.0},   {"1e-300", 1e-300}, {"denormal", -1.0}, {"1", 1.0},     {"1e3", 1e3},
    {"1e6", 1e6}, {"1e9", 1e9},       {"1e12", 1e12},     {"1e15", 1e15}, {"DBL_MAX", DBL_MAX},
};

/// One coordinate of the given magnitude with a random sign: ±0, ±u·1e-300, a random denormal,
/// ±M + u (u uniform in [-8, 8), rounded to what M's binade holds), or ±DBL_MAX·(1 − u·2⁻²⁰).
double coordinate(const Magnitude& m, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double sign = rng() & 1 ? -1.0 : 1.0;
    if (m.value == 0.0) return sign * 0.0;
    if (m.value < 0)
        return sign * kDenormMin * double(1 + (rng() >> 12));  // < 2^52 ulps: subnormal
    if (m.value < 1e-100) return sign * m.value * u(rng);
    if (m.value == DBL_MAX) return sign * DBL_MAX * (1.0 - u(rng) * 0x1p-20);
    return sign * m.value + (16.0 * u(rng) - 8.0);
}

glm::dvec3 point(const Magnitude& m, std::mt19937_64& rng)
{
    const double x = coordinate(m, rng), y = coordinate(m, rng), z = coordinate(m, rng);
    return {x, y, z};
}

/// x reduced modulo the Perlin period into (−256, 256), exactly (fmod is exact; adding 256 to a
/// negative remainder would round).
double reduceToPeriod(double x)
{
    return std::fmod(x, double(kPerlinPeriod));
}

double distance(const glm::dvec3& d, WorleyMetric metric)
{
    const double ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
    switch (metric) {
        case WorleyMetric::Euclidean: return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        case WorleyMetric::Manhattan: return ax + ay + az;
        case WorleyMetric::Chebyshev: return std::max({ax, ay, az});
    }
    return 0.0;
}

/// The k nearest distances to p by brute force over a block of cubes that provably holds them:
/// any point outside the cubes within Chebyshev ring R of p's cube is at least R away in every
/// metric, so the block is grown until its k-th distance is at most R. Returns the ring used.
int bruteForceNearest(const glm::dvec3& p, int k, WorleyMetric metric,
                      const WorleyPointProcess& process, double* out)
{
    glm::i64vec3 cube;
    glm::dvec3 frac;
    if (!splitWorleyPoint(p, cube, frac)) {
        for (int i = 0; i < k; ++i) out[i] = 0.0;
        return 0;
    }
    for (int ring = 2;; ring *= 2) {
        std::vector<double> d;
        for (int dx = -ring; dx <= ring; ++dx)
            for (int dy = -ring; dy <= ring; ++dy)
                for (int dz = -ring; dz <= ring; ++dz) {
                    const glm::dvec3 corner(dx, dy, dz);
                    process.forEachOffset(cube + glm::i64vec3(dx, dy, dz),
                                          [&](const glm::dvec3& o) {
                                              d.push_back(distance(corner + o - frac, metric));
                                          });
                }
        std::sort(d.begin(), d.end());
        if (int(d.size()) >= k && d[k - 1] <= ring) {
            for (int i = 0; i < k; ++i) out[i] = d[i];
            return ring;
        }
        if (ring >= 64) throw std::runtime_error("brute force did not converge");
    }
}

/// The documented range of a noise's first channel for a spec (marble: every channel).
struct Range {
    double lo, hi;
};

Range documentedRange(const NoiseSpec& spec)
{
    const double fbmBound =
        kPerlinBound * fractalWeightSum(spec.fractal.maxOctaves, spec.fractal.omega);
    switch (spec.type) {
        case NoiseType::Perlin: return {-kPerlinBound, kPerlinBound};
        case NoiseType::FBm: return {-fbmBound, fbmBound};
        case NoiseType::Turbulence:
        case NoiseType::Wrinkled: return {0.0, fbmBound};
        case NoiseType::Windy: {
            const double b =
                kPerlinBound * fractalWeightSum(3, 0.5) * kPerlinBound * fractalWeightSum(6, 0.5);
            return {-b, b};
        }
        case NoiseType::Dots:
        case NoiseType::Dots3D: return {0.0, 1.0};
        case NoiseType::Marble: return {1.5 * double(0.2f) - 1e-6, 1.5 * double(0.6f) + 1e-6};
        case NoiseType::Worley: return {0.0, 1e3};
    }
    return {0.0, 0.0};
}

}  // namespace

// ---- coordinates --------------------------------------------------------------------------------

TEST(StressCoordinates, FiniteInRangeAndAccurateAtEveryMagnitude)
{
    std::mt19937_64 rng(20240601);
    FractalParams fractal;  // 8 octaves, omega 0.5
    const double fbmBound = kPerlinBound * fractalWeightSum(8, 0.5);
    const WorleyPointProcess process(1.0, 0);
    std::printf(
        "Max errors per coordinate magnitude (each coordinate ±M + u, u in [-8, 8); references:\n"
        "period = double kernel at the point reduced exactly mod 256; float = |float - double|;\n"
        "Worley F1..F4 = |exact search - brute force|):\n");
    std::printf("%-9s %9s %10s %10s %10s %10s %10s %10s\n", "magnitude", "max|N|", "N period",
                "N float", "max|fbm|/b", "fbm float", "turb float", "Worley");
    size_t checks = 0;
    for (const Magnitude& m : kMagnitudes) {
        double maxN = 0, periodErr = 0, perlinFloat = 0, maxFbm = 0, fbmFloat = 0, turbFloat = 0,
               worleyErr = 0;
        bool allFinite = true, inRange = true;
        for (int i = 0; i < 2000; ++i) {
            const glm::dvec3 p = point(m, rng);
            const double n = perlin<double>(p);
            const double nf = perlin<float>(p);
            const double nr =
                perlin<double>({reduceToPeriod(p.x), reduceToPeriod(p.y), reduceToPeriod(p.z)});
            const double f = fbmOctaves<double>(p, 8.0, fractal);
            const double ff = fbmOctaves<float>(p, 8.0, fractal);
            const double t = turbulenceOctaves<double>(p, 8.0, fractal);
            const double tf = turbulenceOctaves<float>(p, 8.0, fractal);
            allFinite = allFinite && std::isfinite(n) && std::isfinite(nf) && std::isfinite(f) &&
                        std::isfinite(ff) && std::isfinite(t) && std::isfinite(tf);
            inRange = inRange && std::fabs(n) <= kPerlinBound && std::fabs(nf) <= kPerlinBound &&
                      std::fabs(f) <= fbmBound && t >= 0 && t <= fbmBound && tf >= 0;
            maxN = std::max(maxN, std::fabs(n));
            periodErr = std::max(periodErr, std::fabs(n - nr));
            perlinFloat = std::max(perlinFloat, std::fabs(nf - n));
            maxFbm = std::max(maxFbm, std::fabs(f) / fbmBound);
            fbmFloat = std::max(fbmFloat, std::fabs(ff - f));
            turbFloat = std::max(turbFloat, std::fabs(tf - t));
            if (i < 300) {
                const WorleyResult w = worleyNearest(p, 4, WorleyMetric::Euclidean, process);
                double brute[4];
                bruteForceNearest(p, 4, WorleyMetric::Euclidean, process, brute);
                for (int k = 0; k < 4; ++k) {
                    allFinite = allFinite && std::isfinite(w.distance[k]);
                    inRange = inRange && w.distance[k] >= 0;
                    worleyErr = std::max(worleyErr, std::fabs(w.distance[k] - brute[k]));
                }
            }
            checks += 8;
        }
        std::printf("%-9s %9.4f %10.1e %10.1e %10.3f %10.1e %10.1e %10.1e\n", m.label, maxN,
                    periodErr, perlinFloat, maxFbm, fbmFloat, turbFloat, worleyErr);
        EXPECT_TRUE(allFinite) << m.label;
        EXPECT_TRUE(inRange) << m.label;
        EXPECT_EQ(periodErr, 0.0) << m.label << ": the split into cell and fraction is exact";
        EXPECT_LE(perlinFloat, 1e-5) << m.label;
        EXPECT_LE(fbmFloat, 1e-5) << m.label;
        EXPECT_LE(turbFloat, 1e-5) << m.label;
        EXPECT_LE(worleyErr, 1e-12) << m.label;
    }
    std::printf("%zu values checked\n", checks);
}

TEST(StressCoordinates, NonFiniteInputGivesFiniteOutputForEveryNoise)
{
    // Every noise type and precision at every magnitude, NaN and ±Inf on any axis, with footprints
    // from 0 to 1e30 and NaN: the value is finite and in the noise's documented range.
    const double special[] = {kNaN,       kInf,   -kInf, 0.0,     -0.0,
                              kDenormMin, 1e-300, 1e300, DBL_MAX, -DBL_MAX};
    const double footprints[] = {0.0, kDenormMin, 1e-30, 0.5, 1e30, kNaN, kInf};
    const NoiseType types[] = {NoiseType::Perlin, NoiseType::FBm,      NoiseType::Turbulence,
                               NoiseType::Windy,  NoiseType::Wrinkled, NoiseType::Dots,
                               NoiseType::Dots3D, NoiseType::Marble,   NoiseType::Worley};
    std::printf("%-10s %8s %12s %12s %10s\n", "noise", "values", "min", "max", "non-finite");
    size_t total = 0;
    for (NoiseType type : types) {
        NoiseSpec spec;
        spec.type = type;
        const Range range = documentedRange(spec);
        double lo = kInf, hi = -kInf;
        size_t count = 0, bad = 0, outside = 0;
        for (double a : special)
            for (double b : special)
                for (double c : {kNaN, 0.5, 1e15})
                    for (double len : footprints)
                        for (Precision precision : {Precision::Double, Precision::Float}) {
                            double out[3] = {0, 0, 0};
                            evaluate(spec, {a, b, c}, {len, 0, 0}, {0, len, 0}, precision, out);
                            for (size_t ch = 0; ch < channelNames(type).size(); ++ch) {
                                ++count;
                                if (!std::isfinite(out[ch])) {
                                    ++bad;
                                    continue;
                                }
                                lo = std::min(lo, out[ch]), hi = std::max(hi, out[ch]);
                                outside += out[ch] < range.lo || out[ch] > range.hi;
                            }
                        }
        std::printf("%-10s %8zu %12.5g %12.5g %10zu\n", noiseTypeName(type), count, lo, hi, bad);
        EXPECT_EQ(bad, 0u) << noiseTypeName(type);
        EXPECT_EQ(outside, 0u) << noiseTypeName(type) << " outside [" << range.lo << ", "
                               << range.hi << "]";
        total += count;
    }
    // The documented rule for non-finite points: Perlin, FBm and Worley give exactly 0.
    for (double bad : {kNaN, kInf, -kInf}) {
        EXPECT_EQ(perlin<double>({bad, 0.5, 0.5}), 0.0);
        EXPECT_EQ(perlin<float>({0.5, bad, 0.5}), 0.0f);
        EXPECT_EQ(fbmOctaves<double>({0.5, 0.5, bad}, 8.0, FractalParams{}), 0.0);
        EXPECT_EQ(worley({bad, 1.0, 2.0}, WorleyParams{}), 0.0);
    }
    std::printf("%zu values checked\n", total);
}

// ---- footprints, octaves, omega
// ------------------------------------------------------------------

TEST(StressFractal, FootprintsAndOctaveCountsFollowTheClampRule)
{
    // Rule (Fractal.h): n = clamp(−1 − log2(len) + bias·clamp(n0, 0, 1), 0, min(maxOctaves, 64));
    // len 0 gives all allowed octaves, NaN gives 0, maxOctaves is clamped to [0, 64].
    const struct {
        const char* label;
        double len;
    } footprints[] = {{"0", 0.0},   {"denormal", kDenormMin}, {"1e-30", 1e-30}, {"1/16", 0.0625},
                      {"0.5", 0.5}, {"1e30", 1e30},           {"NaN", kNaN},    {"Inf", kInf}};
    const int maxOctaves[] = {-5, 0, 1, 8, 64, 1000000};
    std::printf("octaveCount(len, maxOctaves) (bias 0 | bias 1.5):\n%-9s", "len");
    for (int m : maxOctaves) std::printf(" %15d", m);
    std::printf("\n");
    std::mt19937_64 rng(7);
    double maxRatio = 0;
    for (const auto& f : footprints) {
        std::printf("%-9s", f.label);
        for (int m : maxOctaves) {
            const double n0 = octaveCount(f.len, m, 0.0), n1 = octaveCount(f.len, m, 1.5);
            std::printf("   %5.2f | %5.2f", n0, n1);
            const double cap = std::clamp(m, 0, kMaxOctaveLimit);
            EXPECT_TRUE(n0 >= 0 && n0 <= cap && n1 >= 0 && n1 <= cap) << f.label << " " << m;
            if (f.len == 0.0) {
                EXPECT_EQ(n0, cap);
            }
            if (std::isnan(f.len) || f.len >= 0.5) {
                EXPECT_EQ(n1, 0.0) << f.label;
            }
            if (f.len > 0 && f.len <= 1e-30) {
                EXPECT_EQ(n0, cap) << f.label;
            }
            // FBm and turbulence at this footprint: finite, in range, and 10⁶ octaves = 64.
            FractalParams params;
            params.maxOctaves = m;
            params.octaveBias = 1.5;
            FractalParams capped = params;
            capped.maxOctaves = std::clamp(m, 0, kMaxOctaveLimit);
            const double bound = kPerlinBound * fractalWeightSum(capped.maxOctaves, params.omega);
            for (int i = 0; i < 50; ++i) {
                const glm::dvec3 p = point(kMagnitudes[3 + i % 6], rng);
                const glm::dvec3 d(f.len, 0, 0);
                const double v = fbm<double>(p, d, d, params),
                             t = turbulence<float>(p, d, d, params);
                ASSERT_TRUE(std::isfinite(v) && std::isfinite(t));
                EXPECT_LE(std::fabs(v), bound);
                EXPECT_TRUE(t >= 0 && t <= bound);
                EXPECT_EQ(v, (fbm<double>(p, d, d, capped))) << "clamped to " << capped.maxOctaves;
                if (bound > 0) maxRatio = std::max(maxRatio, std::fabs(v) / bound);
            }
        }
        std::printf("\n");
    }
    std::printf("largest |fbm| / bound: %.3f\n", maxRatio);
    // The point API and scenes: a negative octave count is rejected, a large one clamped to 64
    // (the CLI and scene files reject more than 64 with a message).
    NoiseSpec spec;
    spec.fractal.maxOctaves = -1;
    EXPECT_THROW(validate(spec), ValueError);
    spec.fractal.maxOctaves = 1000000;
    EXPECT_NO_THROW(validate(spec));
    CloudParams cloud;
    cloud.fractal.maxOctaves = 1000000;
    const Scene scene{{}, cloud};
    EXPECT_THROW(validate(scene), ValueError);
}

TEST(StressFractal, OmegaOutsideZeroOneIsRejected)
{
    // Rule: omega in [0, 1] (validate, noiseField, scenes and the CLI reject anything else,
    // NaN included); at omega = 1 and 64 octaves FBm is still finite, |FBm| ≤ 64·1.04.
    const double omegas[] = {0.0, 0.5, 1.0, std::nextafter(1.0, 2.0), 2.0, 1e300, -0.1, kNaN, kInf};
    std::mt19937_64 rng(11);
    std::printf("%-12s %-9s %12s %12s\n", "omega", "verdict", "max|fbm|", "bound");
    for (double omega : omegas) {
        NoiseSpec spec;
        spec.fractal.omega = omega;
        spec.fractal.maxOctaves = 64;
        bool accepted = true;
        try {
            validate(spec);
        } catch (const ValueError& e) {
            accepted = false;
            EXPECT_NE(std::string(e.what()).find("omega"), std::string::npos) << e.what();
        }
        const bool valid = omega >= 0.0 && omega <= 1.0;
        EXPECT_EQ(accepted, valid) << omega;
        if (!accepted) {
            EXPECT_THROW(noiseField(spec, 4.0), ValueError);
            CloudParams cloud;
            cloud.fractal.omega = omega;
            const Scene scene{{}, cloud};
            EXPECT_THROW(validate(scene), ValueError);
            std::printf("%-12.17g %-9s\n", omega, "rejected");
            continue;
        }
        double maxAbs = 0;
        const double bound = kPerlinBound * fractalWeightSum(64, omega);
        for (int i = 0; i < 500; ++i) {
            const glm::dvec3 p = point(kMagnitudes[3 + i % 7], rng);
            double v = 0;
            evaluate(spec, p, glm::dvec3(0), glm::dvec3(0), Precision::Float, &v);
            ASSERT_TRUE(std::isfinite(v));
            maxAbs = std::max(maxAbs, std::fabs(v));
        }
        std::printf("%-12.17g %-9s %12.5f %12.5f\n", omega, "accepted", maxAbs, bound);
        EXPECT_LE(maxAbs, bound);
    }
}

// ---- Worley
// ---------------------------------------------------------------------------------------

TEST(StressWorley, ExactAtTheDensityLimitsAndRejectedBeyond)
{
    std::mt19937_64 rng(3);
    const WorleyMetric metrics[] = {WorleyMetric::Euclidean, WorleyMetric::Manhattan,
                                    WorleyMetric::Chebyshev};
    std::printf("Worley F1..F4, exact search vs brute force (200 points, magnitudes 1 .. 1e15):\n");
    std::printf("%-8s %-10s %10s %10s %6s\n", "density", "metric", "max error", "max F4", "ring");
    for (double density : {kWorleyMinDensity, 0.1, 1.0, 8.0, kWorleyMaxDensity}) {
        for (WorleyMetric metric : metrics) {
            const WorleyPointProcess process(density, 99);
            double err = 0, maxF4 = 0;
            int maxRing = 0;
            for (int i = 0; i < 200; ++i) {
                const glm::dvec3 p = point(kMagnitudes[3 + i % 6], rng);
                const WorleyResult w = worleyNearest(p, 4, metric, process);
                double brute[4];
                maxRing = std::max(maxRing, bruteForceNearest(p, 4, metric, process, brute));
                for (int k = 0; k < 4; ++k) {
                    ASSERT_TRUE(std::isfinite(w.distance[k]));
                    err = std::max(err, std::fabs(w.distance[k] - brute[k]));
                }
                maxF4 = std::max(maxF4, w.distance[3]);
            }
            std::printf("%-8g %-10s %10.1e %10.4f %6d\n", density, worleyMetricName(metric), err,
                        maxF4, maxRing);
            EXPECT_LE(err, 1e-12);
        }
    }
    for (double density : {std::nextafter(kWorleyMinDensity, 0.0),
                           std::nextafter(kWorleyMaxDensity, 100.0), 0.0, -1.0, kNaN, kInf}) {
        WorleyParams params;
        params.density = density;
        EXPECT_THROW(validate(params), ValueError) << density;
        EXPECT_THROW(WorleyPointProcess(density, 0), ValueError) << density;
        EXPECT_THROW(worley(glm::dvec3(0.5), params), ValueError) << density;
    }
}

// ---- the sampler: voxel sizes and far grids
// --------------------------------------------------------

namespace {

class StressSampler : public ::testing::Test {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }
};

SamplerSettings cubeSettings(double voxelSize, int dim, const glm::dvec3& origin = glm::dvec3(0))
{
    SamplerSettings s;
    s.voxelSize = voxelSize;
    s.origin = origin;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(dim - 1));
    s.cutoff = -FLT_MAX;  // every voxel active, so every value is checked
    return s;
}

/// Every voxel of a grid sampled from field, with the field evaluated at the same world point.
struct VoxelCheck {
    size_t voxels = 0, mismatches = 0, nonFinite = 0;
    double lo = kInf, hi = -kInf;
};

VoxelCheck checkVoxels(const openvdb::FloatGrid& grid, const Field& field, const SamplerSettings& s)
{
    VoxelCheck c;
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const openvdb::Coord ijk = it.getCoord();
        const openvdb::Coord o = ijk & ~7;
        const glm::dvec3 leaf = s.origin + (glm::dvec3(o.x(), o.y(), o.z()) + 0.5) * s.voxelSize;
        const glm::dvec3 w =
            leaf + s.voxelSize * glm::dvec3(ijk.x() - o.x(), ijk.y() - o.y(), ijk.z() - o.z());
        const float v = *it;
        c.voxels += it.getVoxelCount();  // a constant region is one tile
        c.nonFinite += !std::isfinite(v);
        c.mismatches += v != float(field.evaluate(w, s.voxelSize));
        c.lo = std::min(c.lo, double(v)), c.hi = std::max(c.hi, double(v));
    }
    return c;
}

}  // namespace

TEST_F(StressSampler, VoxelSizesFromTheOpenVdbLimitToAMillion)
{
    NoiseSpec fbmSpec;  // FBm, 8 octaves, grid bias
    fbmSpec.fractal.octaveBias = kGridOctaveBias;
    NoiseSpec perlinSpec;
    perlinSpec.type = NoiseType::Perlin;
    // Rule: voxels smaller than kMinVoxelSize (1.5e-5; OpenVDB's own limit is about 1.442e-5) are
    // refused with a message naming the limit.
    for (double h :
         {1e-6, 1e-5, 1.44e-5, std::nextafter(kMinVoxelSize, 0.0), 0.0, -1.0, kNaN, kInf}) {
        try {
            sampleField(*noiseField(fbmSpec, 4.0), cubeSettings(h, 8));
            ADD_FAILURE() << "voxel size " << h << " was accepted";
        } catch (const ValueError& e) {
            std::printf("voxel size %-9g refused: %s\n", h, e.what());
            if (h > 0 && h < 1) {
                EXPECT_NE(std::string(e.what()).find("below 1.5e-05"), std::string::npos)
                    << e.what();
            }
        }
    }
    Scene scene;
    scene.volume.voxelSize = 1e-6;
    try {
        validate(scene);
        ADD_FAILURE() << "a scene with voxel size 1e-6 was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("below 1.5e-05"), std::string::npos) << e.what();
    }
    std::printf("%-10s %-7s %8s %9s %10s %10s %10s\n", "voxel", "noise", "voxels", "octaves", "min",
                "max", "mismatch");
    for (double h : {kMinVoxelSize, 1e-3, 1.0, 1e3, 1e6}) {
        for (const NoiseSpec* spec : {&fbmSpec, &perlinSpec}) {
            // Frequency π: voxel centres never fall on lattice points, at any voxel size.
            const FieldPtr field = noiseField(*spec, 3.141592653589793);
            const SamplerSettings s = cubeSettings(h, 16);
            SamplerStats stats;
            const openvdb::FloatGrid::Ptr grid = sampleField(*field, s, &stats);
            const VoxelCheck c = checkVoxels(*grid, *field, s);
            std::printf("%-10g %-7s %8zu %9.3f %10.5f %10.5f %10zu\n", h, noiseTypeName(spec->type),
                        c.voxels, stats.octaves, c.lo, c.hi, c.mismatches);
            EXPECT_EQ(c.voxels, 16u * 16 * 16);
            EXPECT_EQ(c.nonFinite, 0u);
            EXPECT_EQ(c.mismatches, 0u);
            EXPECT_LE(std::max(std::fabs(c.lo), std::fabs(c.hi)), documentedRange(*spec).hi);
            EXPECT_NEAR(grid->voxelSize()[0], h, h * 1e-12);
            if (spec == &fbmSpec && h >= 1.0) {
                EXPECT_EQ(stats.octaves, 0.0) << "voxels wider than a cell";
            }
        }
    }
}

TEST_F(StressSampler, GridsFarFromTheOriginMatchTheirReferences)
{
    // Perlin at frequency 4: 4e9 is a multiple of the period 256, so a grid whose corner is 1e9
    // away must equal the same grid at the origin, up to the rounding of world positions near 1e9
    // (ulp 1.2e-7). FBm's higher octaves are not 256-periodic there, so its reference is the
    // double-precision kernel at the same world positions.
    NoiseSpec perlinSpec;
    perlinSpec.type = NoiseType::Perlin;
    NoiseSpec fbmSpec;
    fbmSpec.fractal.octaveBias = kGridOctaveBias;
    const double frequency = 4.0, h = 1.0 / 128;
    const FieldPtr perlinField = noiseField(perlinSpec, frequency);
    const FieldPtr fbmField = noiseField(fbmSpec, frequency);
    const FieldPtr fbmExact = noiseField(fbmSpec, frequency, {}, Precision::Double);
    const openvdb::FloatGrid::Ptr perlinNear = sampleField(*perlinField, cubeSettings(h, 32));
    std::printf("%-24s %8s %16s %16s %9s\n", "origin", "voxels", "Perlin vs at 0", "FBm vs double",
                "mismatch");
    for (const glm::dvec3& origin :
         {glm::dvec3(1e9, 0, 0), glm::dvec3(-1e9, 1e9, -1e9), glm::dvec3(1e9)}) {
        const SamplerSettings s = cubeSettings(h, 32, origin);
        const openvdb::FloatGrid::Ptr perlinGrid = sampleField(*perlinField, s);
        const openvdb::FloatGrid::Ptr fbmGrid = sampleField(*fbmField, s);
        const VoxelCheck cp = checkVoxels(*perlinGrid, *perlinField, s);
        const VoxelCheck cf = checkVoxels(*fbmGrid, *fbmField, s);
        double vsNear = 0, vsDouble = 0;
        for (auto it = perlinGrid->cbeginValueOn(); it; ++it) {
            vsNear = std::max(
                vsNear,
                std::fabs(double(*it) - double(perlinNear->tree().getValue(it.getCoord()))));
        }
        for (auto it = fbmGrid->cbeginValueOn(); it; ++it) {
            const openvdb::Vec3d w = fbmGrid->transform().indexToWorld(it.getCoord());
            vsDouble = std::max(
                vsDouble, std::fabs(double(*it) - fbmExact->evaluate({w.x(), w.y(), w.z()}, h)));
        }
        char label[64];
        std::snprintf(label, sizeof(label), "(%g, %g, %g)", origin.x, origin.y, origin.z);
        std::printf("%-24s %8zu %16.1e %16.1e %9zu\n", label, cf.voxels, vsNear, vsDouble,
                    cp.mismatches + cf.mismatches);
        EXPECT_EQ(cp.voxels, 32u * 32 * 32);
        EXPECT_EQ(cf.voxels, 32u * 32 * 32);
        EXPECT_EQ(cp.nonFinite + cf.nonFinite, 0u);
        EXPECT_EQ(cp.mismatches + cf.mismatches, 0u)
            << "voxels equal the point API at the same world position";
        EXPECT_LE(vsNear, 1e-5);
        EXPECT_LE(vsDouble, 1e-5);
        const openvdb::Vec3d corner = fbmGrid->transform().indexToWorld(openvdb::Vec3d(-0.5));
        EXPECT_NEAR(corner.x(), origin.x, 1e-6);
        EXPECT_NEAR(corner.z(), origin.z, 1e-6);
    }
}

// ---- determinism
// ----------------------------------------------------------------------------------

namespace {

std::string slurp(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return {};
    std::string bytes;
    char buffer[1 << 16];
    for (size_t n; (n = std::fread(buffer, 1, sizeof(buffer), f)) > 0;) bytes.append(buffer, n);
    std::fclose(f);
    return bytes;
}

std::string makeTempDir(const char* name)
{
    std::string tmpl = std::string("/tmp/vdbnoise_") + name + "_XXXXXX";
    return mkdtemp(tmpl.data());
}

/// The UUID text of a VDB file's header (36 characters at offset 21).
std::string headerUuid(const std::string& bytes)
{
    return bytes.size() >= 57 ? bytes.substr(21, 36) : "";
}

}  // namespace

TEST(Determinism, SameCommandWritesTheSameBytesForAnyThreadCount)
{
    const std::string dir = makeTempDir("determinism");
    const std::string out = dir + "/out.vdb";
    const char* commands[] = {
        "cloud --res 48",
        "cloud --res 48 --shape sphere --seed 5 --compression zip",
        "cloud --res 40 --compression none --half",
        "marble --res 32",
        "field --noise worley --res 32 --feature F2-F1",
        "field --noise turbulence --res 32 --voxel-size 0.05",
    };
    std::printf("%-58s %8s %9s  %s\n", "command (x2 runs each at --threads 1, 2, 0)", "bytes",
                "identical", "uuid");
    for (const char* command : commands) {
        std::vector<std::string> files;
        for (int threads : {1, 2, 0}) {
            for (int run = 0; run < 2; ++run) {
                const auto r =
                    vdbnoise::test::runCli(std::string(command) + " --quiet --threads " +
                                           std::to_string(threads) + " -o '" + out + "'");
                ASSERT_EQ(r.exitCode, 0) << command << ": " << r.err;
                files.push_back(slurp(out));
            }
        }
        size_t identical = 0;
        for (const std::string& f : files) identical += f == files[0];
        const std::string uuid = headerUuid(files[0]);
        std::printf("%-58s %8zu %6zu/%zu  %s\n", command, files[0].size(), identical, files.size(),
                    uuid.c_str());
        EXPECT_EQ(identical, files.size()) << command;
        ASSERT_EQ(uuid.size(), 36u);
        EXPECT_EQ(uuid[14], '8') << "a version-8 (hash-derived) UUID: " << uuid;
        EXPECT_NE(std::string("89ab").find(uuid[19]), std::string::npos) << uuid;
    }
    // Different content, different UUID.
    ASSERT_EQ(vdbnoise::test::runCli("cloud --res 48 --quiet -o '" + out + "'").exitCode, 0);
    const std::string a = headerUuid(slurp(out));
    ASSERT_EQ(vdbnoise::test::runCli("cloud --res 48 --seed 1 --quiet -o '" + out + "'").exitCode,
              0);
    const std::string b = headerUuid(slurp(out));
    EXPECT_NE(a, b);
    // OpenVDB reads the UUID back as the file's unique tag.
    openvdb::initialize();
    openvdb::io::File file(out);
    file.open();
    EXPECT_EQ(file.getUniqueTag(), b);
    file.close();
    runShell("rm -rf '" + dir + "'");
}

// ---- load
// -----------------------------------------------------------------------------------------

namespace {

/// A CLI run with its peak resident memory (wait4's ru_maxrss) and wall time.
struct MeasuredRun {
    int exitCode = -1;
    double peakMiB = 0, seconds = 0;
    std::string out, err;
};

MeasuredRun runMeasured(const std::vector<std::string>& args, const std::string& dir)
{
    const std::string outPath = dir + "/stdout", errPath = dir + "/stderr";
    std::vector<std::string> argv = {VDBNOISE_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid == 0) {
        const int o = open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(o, STDOUT_FILENO);
        dup2(e, STDERR_FILENO);
        std::vector<char*> cargv;
        for (std::string& a : argv) cargv.push_back(a.data());
        cargv.push_back(nullptr);
        execv(cargv[0], cargv.data());
        _exit(127);
    }
    MeasuredRun r;
    int status = 0;
    struct rusage usage {};
    wait4(pid, &status, 0, &usage);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.peakMiB = double(usage.ru_maxrss) / 1024.0;
    r.out = slurp(outPath);
    r.err = slurp(errPath);
    return r;
}

/// The number after `key` in --stats output (or in an error message).
double statValue(const std::string& text, const std::string& key)
{
    const size_t at = text.find(key);
    return at == std::string::npos ? -1.0 : std::strtod(text.c_str() + at + key.size(), nullptr);
}

}  // namespace

TEST(Load, DenseFieldAndDefaultCloudAt512FitTheMemoryLimit)
{
    // Both runs under --max-memory 1 (GiB): the estimate is checked against it before allocating,
    // and the whole run's peak resident memory (sampling, compression, writing) must stay below it.
    const std::string dir = makeTempDir("load");
    const double limitMiB = 1024;
    const struct {
        const char* label;
        std::vector<std::string> args;
        double minActive;
    } runs[] = {
        {"field fbm 512^3, dense",
         {"field", "--noise", "fbm", "--res", "512", "--low", "-4", "--high", "4"},
         512.0 * 512 * 512},
        {"cloud --res 512", {"cloud", "--res", "512"}, 1e6},
    };
    std::printf("%-24s %12s %12s %12s %12s %9s %10s\n", "run", "active", "estimate MiB", "peak MiB",
                "limit MiB", "seconds", "file MiB");
    for (const auto& run : runs) {
        std::vector<std::string> args = run.args;
        for (const char* a : {"--max-memory", "1", "--quiet", "--stats", "-o"}) args.push_back(a);
        args.push_back(dir + "/out.vdb");
        const MeasuredRun r = runMeasured(args, dir);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const double active = statValue(r.out, "voxels active");
        const double estimate = statValue(r.out, "memory estimate");
        const double reported = statValue(r.out, "peak memory");
        struct stat st {};
        stat((dir + "/out.vdb").c_str(), &st);
        std::printf("%-24s %12.0f %12.1f %12.1f %12.0f %9.2f %10.1f\n", run.label, active, estimate,
                    r.peakMiB, limitMiB, r.seconds, double(st.st_size) / (1 << 20));
        EXPECT_GE(active, run.minActive);
        EXPECT_GT(reported, 0) << "--stats reports the peak memory: " << r.out;
        EXPECT_NEAR(reported, r.peakMiB, 0.05 * r.peakMiB + 1);
        EXPECT_LT(r.peakMiB, limitMiB);
        std::remove((dir + "/out.vdb").c_str());
    }
    runShell("rm -rf '" + dir + "'");
}

TEST(Load, RunOverMaxMemoryIsRefusedBeforeItAllocates)
{
    const std::string dir = makeTempDir("refuse");
    const struct {
        const char* label;
        std::vector<std::string> args;
    } runs[] = {
        {"cloud 512, 0.01 GiB", {"cloud", "--res", "512", "--max-memory", "0.01"}},
        {"dense field 512, 0.25 GiB",
         {"field", "--res", "512", "--low", "-4", "--high", "4", "--max-memory", "0.25"}},
    };
    std::printf("%-28s %6s %14s %10s  %s\n", "run", "exit", "estimate MiB", "peak MiB", "message");
    for (const auto& run : runs) {
        std::vector<std::string> args = run.args;
        for (const char* a : {"--quiet", "-o"}) args.push_back(a);
        args.push_back(dir + "/out.vdb");
        const MeasuredRun r = runMeasured(args, dir);
        const double estimateMiB = statValue(r.err, "memory estimate ") * 1024;
        std::printf("%-28s %6d %14.1f %10.1f  %s", run.label, r.exitCode, estimateMiB, r.peakMiB,
                    r.err.c_str());
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_EQ(r.err.rfind("vdbnoise: error: memory estimate", 0), 0u) << r.err;
        EXPECT_LT(r.peakMiB, 200.0) << "refused before allocating the grid";
        EXPECT_LT(r.peakMiB, estimateMiB);
        EXPECT_NE(access((dir + "/out.vdb").c_str(), F_OK), 0) << "no output file";
    }
    runShell("rm -rf '" + dir + "'");
}
