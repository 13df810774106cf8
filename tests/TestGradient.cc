// Analytic gradients, curl noise and batch evaluation: gradients against central differences,
// values bit-identical to the plain kernels, divergence of curl noise, and batch results
// identical for any thread count.

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Batch.h"
#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/noise/Gradient.h"
#include "vdbnoise/noise/Noise.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace vdbnoise;

namespace {

std::vector<glm::dvec3> randomPoints(size_t count, double extent, uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-extent, extent);
    std::vector<glm::dvec3> points(count);
    for (auto& p : points) p = glm::dvec3(u(rng), u(rng), u(rng));
    return points;
}

/// Central-difference gradient of f at p with step h.
template <typename F>
glm::dvec3 centralGradient(const F& f, const glm::dvec3& p, double h)
{
    glm::dvec3 g;
    for (int a = 0; a < 3; ++a) {
        glm::dvec3 lo = p, hi = p;
        lo[a] -= h;
        hi[a] += h;
        g[a] = (f(hi) - f(lo)) / (hi[a] - lo[a]);
    }
    return g;
}

double maxAbs(const glm::dvec3& v)
{
    return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
}

/// Wavelength of the finest octave an octave count n touches, in noise-space units.
double finestWavelength(double n, double lacunarity = 1.99)
{
    return std::pow(lacunarity, -std::max(0.0, std::ceil(n) - 1));
}

bool allFinite(const glm::dvec3& v)
{
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

// Error measure for gradients: max over axes |analytic − central| / max(|analytic|₂, 1), so it is
// relative where the gradient is large and absolute where it is small.

TEST(Gradient, PerlinGradientMatchesCentralDifferences)
{
    const auto points = randomPoints(10000, 300, 1);
    const double h = 1e-5;
    for (uint32_t seed : {0u, 7u}) {
        const glm::ivec3 off = detail::seedOffset(seed, 0);
        const auto f = [&](const glm::dvec3& q) { return perlin<double>(q, off); };
        double maxErr = 0;
        for (const auto& p : points) {
            const glm::dvec3 g = perlinWithGradient<double>(p, off).gradient;
            const double err = maxAbs(g - centralGradient(f, p, h)) / std::max(glm::length(g), 1.0);
            maxErr = std::max(maxErr, err);
        }
        std::printf(
            "Perlin seed %u: max gradient error vs central differences (h=%g) %.3g "
            "over %zu points\n",
            seed, h, maxErr, points.size());
        EXPECT_LE(maxErr, 1e-6);
    }
}

TEST(Gradient, PerlinGradientIsContinuousAcrossCellFaces)
{
    // Quintic fade: the gradient on both sides of an integer coordinate agrees.
    const auto points = randomPoints(2000, 100, 2);
    double maxJump = 0;
    for (const auto& q : points) {
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 lo = q, hi = q;
            lo[a] = std::nextafter(std::round(q[a]), -1e300);
            hi[a] = std::round(q[a]);
            maxJump = std::max(maxJump, maxAbs(perlinWithGradient<double>(hi).gradient -
                                               perlinWithGradient<double>(lo).gradient));
        }
    }
    std::printf("Perlin gradient: max jump across cell faces %.3g\n", maxJump);
    EXPECT_LE(maxJump, 1e-12);
}

TEST(Gradient, FBmGradientMatchesCentralDifferences)
{
    // The step is 1e-5 of the finest octave's wavelength: a fixed h = 1e-5 in noise space is
    // too coarse for octave 7 (frequency 123), where the h² term alone is ~1e-5 relative.
    const auto points = randomPoints(10000, 50, 3);
    double worst = 0;
    for (uint32_t seed : {0u, 7u}) {
        for (double omega : {0.5, 0.7, 0.9}) {
            for (double n : {1.0, 2.5, 3.4, 5.0, 6.62, 8.0}) {
                FractalParams params;
                params.omega = omega;
                params.seed = seed;
                params.maxOctaves = 8;
                const double h = 1e-5 * finestWavelength(n);
                const auto f = [&](const glm::dvec3& q) {
                    return fbmOctaves<double>(q, n, params);
                };
                double maxErr = 0;
                for (const auto& p : points) {
                    const glm::dvec3 g = fbmWithGradient<double>(p, n, params).gradient;
                    const double err =
                        maxAbs(g - centralGradient(f, p, h)) / std::max(glm::length(g), 1.0);
                    maxErr = std::max(maxErr, err);
                }
                std::printf("FBm seed %u omega %.1f n %.2f (h=%.3g): max gradient error %.3g\n",
                            seed, omega, n, h, maxErr);
                EXPECT_LE(maxErr, 1e-6) << "seed " << seed << " omega " << omega << " n " << n;
                worst = std::max(worst, maxErr);
            }
        }
    }
    std::printf("FBm: max gradient error over all configurations %.3g (1e4 points each)\n", worst);
}

TEST(Gradient, FBmGradientWithFixedStepOfOneEMinus5)
{
    // Noise-space h = 1e-5 for every octave count: fine up to 5 octaves, dominated by the h²
    // truncation term of the finest octave beyond that (reported, checked loosely).
    const auto points = randomPoints(10000, 50, 4);
    const double h = 1e-5;
    for (double n : {1.0, 3.4, 5.0, 8.0}) {
        FractalParams params;
        params.omega = 0.7;
        params.seed = 7;
        const auto f = [&](const glm::dvec3& q) { return fbmOctaves<double>(q, n, params); };
        double maxErr = 0;
        for (const auto& p : points) {
            const glm::dvec3 g = fbmWithGradient<double>(p, n, params).gradient;
            maxErr = std::max(maxErr,
                              maxAbs(g - centralGradient(f, p, h)) / std::max(glm::length(g), 1.0));
        }
        std::printf("FBm omega 0.7 n %.1f, fixed h=1e-5: max gradient error %.3g\n", n, maxErr);
        EXPECT_LE(maxErr, n <= 5 ? 1e-6 : 1e-3);
    }
}

TEST(Gradient, ValuesAreBitIdenticalToPlainKernels)
{
    const auto points = randomPoints(10000, 1000, 5);
    size_t compared = 0;
    for (uint32_t seed : {0u, 7u}) {
        const glm::ivec3 off = detail::seedOffset(seed, 0);
        for (const auto& p : points) {
            EXPECT_EQ(perlinWithGradient<double>(p, off).value, perlin<double>(p, off));
            EXPECT_EQ(perlinWithGradient<float>(p, off).value, perlin<float>(p, off));
            compared += 2;
        }
        for (Compat compat : {Compat::Default, Compat::Pbrt}) {
            for (double n : {0.0, 0.35, 1.0, 3.4, 5.5, 8.0, 20.0}) {
                FractalParams params;
                params.omega = 0.6;
                params.seed = seed;
                params.compat = compat;
                for (size_t i = 0; i < 1000; ++i) {
                    const auto& p = points[i];
                    EXPECT_EQ(fbmWithGradient<double>(p, n, params).value,
                              fbmOctaves<double>(p, n, params));
                    EXPECT_EQ(fbmWithGradient<float>(p, n, params).value,
                              fbmOctaves<float>(p, n, params));
                    compared += 2;
                }
            }
        }
    }
    std::printf("value of *WithGradient == plain kernel: %zu comparisons (double and float)\n",
                compared);
}

TEST(Gradient, FloatGradientAgreesWithDouble)
{
    const auto points = randomPoints(10000, 1e6, 6);
    FractalParams params;
    params.seed = 7;
    double maxErr = 0;
    for (const auto& p : points) {
        const auto d = fbmWithGradient<double>(p, 8, params);
        const auto f = fbmWithGradient<float>(p, 8, params);
        maxErr = std::max(maxErr, maxAbs(glm::dvec3(f.gradient) - d.gradient) /
                                      std::max(glm::length(d.gradient), 1.0));
    }
    std::printf("FBm 8 octaves at |p| <= 1e6: max |float - double| gradient error %.3g\n", maxErr);
    EXPECT_LE(maxErr, 1e-4);
}

TEST(GradientCurl, DivergenceByCentralDifferencesIsNegligible)
{
    // Measure: RMS over points of the central-difference divergence divided by RMS |v|. The step
    // is 1e-4 of the finest octave's wavelength (h = 1e-4 in noise space for one octave).
    const auto points = randomPoints(10000, 50, 7);
    for (double n : {1.0, 3.5, 6.0, 8.0}) {
        for (uint32_t seed : {0u, 7u}) {
            FractalParams params;
            params.omega = 0.6;
            params.seed = seed;
            const double h = 1e-4 * finestWavelength(n);
            double sumDiv2 = 0, sumV2 = 0;
            for (const auto& p : points) {
                double div = 0;
                for (int a = 0; a < 3; ++a) {
                    glm::dvec3 lo = p, hi = p;
                    lo[a] -= h;
                    hi[a] += h;
                    div += (curlNoise<double>(hi, n, params)[a] -
                            curlNoise<double>(lo, n, params)[a]) /
                           (hi[a] - lo[a]);
                }
                const glm::dvec3 v = curlNoise<double>(p, n, params);
                sumDiv2 += div * div;
                sumV2 += glm::dot(v, v);
            }
            const double ratio = std::sqrt(sumDiv2 / sumV2);
            std::printf("curl noise n %.1f seed %u (h=%.3g): RMS divergence / RMS |v| = %.3g\n", n,
                        seed, h, ratio);
            EXPECT_LE(ratio, 1e-4);
        }
    }
}

TEST(GradientCurl, EqualsCurlOfPotentialByCentralDifferences)
{
    // Measure: max over points and axes |v − curl_fd ψ| / max(|v|, 1), h = 1e-4 of the finest
    // octave's wavelength. ψ samples at p + offset (|p + offset| up to ~220, ulp ~3e-14), and that
    // rounding perturbs the step by ulp/h, so a smaller h is not more accurate here.
    const auto points = randomPoints(10000, 50, 8);
    for (double n : {1.0, 4.3, 8.0}) {
        FractalParams params;
        params.omega = 0.5;
        params.seed = 7;
        const double h = 1e-4 * finestWavelength(n);
        double maxErr = 0;
        for (const auto& p : points) {
            glm::dvec3 d[3];  // d[a][k] = ∂ψk/∂x_a
            for (int a = 0; a < 3; ++a) {
                glm::dvec3 lo = p, hi = p;
                lo[a] -= h;
                hi[a] += h;
                d[a] =
                    (curlPotential<double>(hi, n, params) - curlPotential<double>(lo, n, params)) /
                    (hi[a] - lo[a]);
            }
            const glm::dvec3 fd(d[1][2] - d[2][1], d[2][0] - d[0][2], d[0][1] - d[1][0]);
            const glm::dvec3 v = curlNoise<double>(p, n, params);
            maxErr = std::max(maxErr, maxAbs(v - fd) / std::max(glm::length(v), 1.0));
        }
        std::printf("curl noise n %.1f: max |v - curl_fd(psi)| / max(|v|,1) = %.3g (h=%.3g)\n", n,
                    maxErr, h);
        EXPECT_LE(maxErr, 1e-6);
    }
}

TEST(GradientCurl, PotentialComponentsAreDecorrelated)
{
    const auto points = randomPoints(20000, 200, 9);
    FractalParams params;
    double s[3] = {0, 0, 0}, ss[3][3] = {{0}};
    for (const auto& p : points) {
        const glm::dvec3 psi = curlPotential<double>(p, 6, params);
        for (int a = 0; a < 3; ++a) {
            s[a] += psi[a];
            for (int b = 0; b < 3; ++b) ss[a][b] += psi[a] * psi[b];
        }
    }
    const double m = double(points.size());
    double maxCorr = 0;
    for (int a = 0; a < 3; ++a) {
        for (int b = a + 1; b < 3; ++b) {
            const double cov = ss[a][b] / m - s[a] * s[b] / (m * m);
            const double va = ss[a][a] / m - s[a] * s[a] / (m * m);
            const double vb = ss[b][b] / m - s[b] * s[b] / (m * m);
            maxCorr = std::max(maxCorr, std::fabs(cov / std::sqrt(va * vb)));
        }
    }
    std::printf("curl potential: max |correlation| between components %.3g\n", maxCorr);
    EXPECT_LE(maxCorr, 0.05);
}

namespace {

std::vector<NoiseSpec> batchSpecs()
{
    std::vector<NoiseSpec> specs;
    for (NoiseType type : {NoiseType::Perlin, NoiseType::FBm, NoiseType::Turbulence,
                           NoiseType::Marble, NoiseType::Worley}) {
        NoiseSpec spec;
        spec.type = type;
        spec.fractal.seed = 7;
        spec.fractal.omega = 0.6;
        specs.push_back(spec);
    }
    return specs;
}

void expectBatchesMatchPointwise(const std::vector<glm::dvec3>& points, bool threaded)
{
    size_t compared = 0;
    for (const NoiseSpec& spec : batchSpecs()) {
        const size_t channels = channelNames(spec.type).size();
        for (Precision precision : {Precision::Double, Precision::Float}) {
            const std::vector<double> batch = evaluateBatch(spec, points, precision, threaded);
            ASSERT_EQ(batch.size(), points.size() * channels);
            std::vector<double> expected(channels);
            for (size_t i = 0; i < points.size(); ++i) {
                evaluate(spec, points[i], glm::dvec3(0), glm::dvec3(0), precision, expected.data());
                ASSERT_EQ(
                    std::memcmp(expected.data(), &batch[i * channels], channels * sizeof(double)),
                    0)
                    << noiseTypeName(spec.type) << " point " << i;
                compared += channels;
            }
        }
    }
    FractalParams params;
    params.seed = 7;
    for (Precision precision : {Precision::Double, Precision::Float}) {
        const auto curl = curlBatch(points, 5.5, params, precision, threaded);
        const auto grad = fbmGradientBatch(points, 5.5, params, precision, threaded);
        for (size_t i = 0; i < points.size(); ++i) {
            const glm::dvec3 v = precision == Precision::Double
                                     ? curlNoise<double>(points[i], 5.5, params)
                                     : glm::dvec3(curlNoise<float>(points[i], 5.5, params));
            ASSERT_EQ(std::memcmp(&v, &curl[i], sizeof(v)), 0) << "curl point " << i;
            ValueGradient<double> g;
            if (precision == Precision::Double) {
                g = fbmWithGradient<double>(points[i], 5.5, params);
            } else {
                const auto gf = fbmWithGradient<float>(points[i], 5.5, params);
                g.value = gf.value;
                g.gradient = glm::dvec3(gf.gradient);
            }
            ASSERT_EQ(g.value, grad[i].value) << "gradient point " << i;
            ASSERT_EQ(std::memcmp(&g.gradient, &grad[i].gradient, sizeof(g.gradient)), 0)
                << "gradient point " << i;
            compared += 7;
        }
    }
    std::printf(
        "batch (threaded=%d, TBB max parallelism %zu, %zu points): %zu values "
        "bit-identical to pointwise\n",
        int(threaded),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
        points.size(), compared);
}

}  // namespace

TEST(GradientBatch, BitIdenticalToPointwiseWithOneThread)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    expectBatchesMatchPointwise(randomPoints(5000, 100, 10), true);
}

TEST(GradientBatch, BitIdenticalToPointwiseWithTwoThreads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    expectBatchesMatchPointwise(randomPoints(5000, 100, 10), true);
}

TEST(GradientBatch, BitIdenticalToPointwiseUnthreaded)
{
    expectBatchesMatchPointwise(randomPoints(1000, 100, 11), false);
}

TEST(GradientBatch, RejectsBadParameters)
{
    NoiseSpec spec;
    spec.fractal.omega = 1.5;
    const glm::dvec3 p(0.5);
    double out[3];
    EXPECT_THROW(evaluateBatch(spec, &p, 1, Precision::Double, out), ValueError);
    FractalParams params;
    glm::dvec3 v;
    ValueGradient<double> g;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(curlBatch(&p, 1, nan, params, Precision::Double, &v), ValueError);
    EXPECT_THROW(fbmGradientBatch(&p, 1, -1.0, params, Precision::Double, &g), ValueError);
    EXPECT_THROW(curlBatch(nullptr, 1, 4.0, params, Precision::Double, &v), ValueError);
    EXPECT_THROW(fbmGradientBatch(&p, 1, 4.0, params, Precision::Float, nullptr), ValueError);
    params.maxOctaves = -1;
    EXPECT_THROW(curlBatch(&p, 1, 4.0, params, Precision::Double, &v), ValueError);
    // An empty batch with null pointers is fine.
    EXPECT_NO_THROW(evaluateBatch(NoiseSpec{}, nullptr, 0, Precision::Double, nullptr));
    std::printf("batch: bad omega, octave count, maxOctaves and null pointers throw ValueError\n");
}

TEST(Gradient, NonFiniteAndHugeInputsGiveFiniteOutputs)
{
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<glm::dvec3> points = {
        {nan, 0.5, 0.5},     {inf, 1, 2},           {-inf, 1, 2},      {0.5, nan, inf},
        {1e15, 2e15, -3e15}, {-1e15, 0.25, 1e15},   {1e300, 1e300, 1}, {-1.7e308, 0, 0},
        {1e15 + 0.5, 7, 9},  {4.5e18, 1e19, -1e19},
    };
    FractalParams params;
    params.seed = 7;
    params.maxOctaves = 64;
    size_t checked = 0;
    for (const auto& p : points) {
        const bool finiteInput = allFinite(p);
        for (double n : {1.0, 8.0, 64.0}) {
            const auto gd = fbmWithGradient<double>(p, n, params);
            const auto gf = fbmWithGradient<float>(p, n, params);
            EXPECT_TRUE(std::isfinite(gd.value) && allFinite(gd.gradient));
            EXPECT_TRUE(std::isfinite(gf.value) && allFinite(glm::dvec3(gf.gradient)));
            EXPECT_TRUE(allFinite(curlNoise<double>(p, n, params)));
            EXPECT_TRUE(allFinite(glm::dvec3(curlNoise<float>(p, n, params))));
            checked += 4;
        }
        const auto pd = perlinWithGradient<double>(p);
        const auto pf = perlinWithGradient<float>(p);
        EXPECT_TRUE(std::isfinite(pd.value) && allFinite(pd.gradient));
        EXPECT_TRUE(std::isfinite(pf.value) && allFinite(glm::dvec3(pf.gradient)));
        if (!finiteInput) {
            EXPECT_EQ(pd.value, 0.0);
            EXPECT_EQ(glm::length(pd.gradient), 0.0);
            EXPECT_EQ(glm::length(glm::dvec3(curlNoise<double>(p, 8, params))), 0.0);
        }
        checked += 2;
    }
    for (Precision precision : {Precision::Double, Precision::Float}) {
        for (const auto& v : curlBatch(points, 8, params, precision)) {
            EXPECT_TRUE(allFinite(v));
            ++checked;
        }
        for (const auto& g : fbmGradientBatch(points, 8, params, precision)) {
            EXPECT_TRUE(std::isfinite(g.value) && allFinite(g.gradient));
            ++checked;
        }
        for (const NoiseSpec& spec : batchSpecs()) {
            for (double x : evaluateBatch(spec, points, precision)) {
                EXPECT_TRUE(std::isfinite(x)) << noiseTypeName(spec.type);
                ++checked;
            }
        }
    }
    std::printf("non-finite and huge (1e15..1e308) inputs: %zu outputs, all finite\n", checked);
}
