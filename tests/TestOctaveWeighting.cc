// The default value range from the parameters (naturalRange) and the Nyquist octave weighting
// (OctaveWeighting::Nyquist, perlinPowerBelow): clamped fraction counted at 100 000 random points,
// the tabulated spectrum against a fresh FFT of Perlin samples, the schedule's special cases and
// bit-identity of the leaf kernels across instruction sets.

#include "Spectral.h"

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <random>
#include <vector>

using namespace vdbnoise;

namespace {

/// Fraction of `points` independent random points (footprint h, anywhere in the noise period)
/// whose value lies outside [low, high]. Points, not leaves: at a fine footprint the 512 voxels of
/// a leaf see nearly one value, so a few hundred leaves would be a few hundred samples.
double clampedFraction(const Field& field, double h, ValueRange range, int points)
{
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(0.0, 256.0);
    long outside = 0;
    for (int i = 0; i < points; ++i) {
        const double v = field.evaluate(glm::dvec3(u(rng), u(rng), u(rng)), h);
        outside += v < range.low || v > range.high ? 1 : 0;
    }
    return double(outside) / double(points);
}

}  // namespace

TEST(NaturalRange, ClampsAtMostOneVoxelInAThousand)
{
    for (NoiseType type : {NoiseType::FBm, NoiseType::Turbulence})
        for (OctaveWeighting weighting : {OctaveWeighting::Blend, OctaveWeighting::Nyquist})
            for (double omega : {0.5, 0.7, 0.85})
                for (int octaves : {2, 4, 6, 8}) {
                    NoiseSpec spec;
                    spec.type = type;
                    spec.fractal.omega = omega;
                    spec.fractal.maxOctaves = octaves;
                    spec.fractal.weighting = weighting;
                    const FieldPtr field = noiseField(spec, 1.0);
                    // A fine grid (all octaves) and the default footprint 1/64 of the CLI.
                    for (double h : {1.0 / 1024, 1.0 / 64}) {
                        const double n = field->octavesUsed(h);
                        const ValueRange range = naturalRange(spec, n);
                        const double f = clampedFraction(*field, h, range, 100000);
                        EXPECT_LE(f, 0.001) << noiseTypeName(type) << " omega " << omega
                                            << " octaves " << octaves << " h " << h << " n " << n
                                            << " range " << range.low << " " << range.high;
                    }
                }
}

TEST(NaturalRange, PerlinAndTheOthers)
{
    NoiseSpec spec;
    spec.type = NoiseType::Perlin;
    const ValueRange p = naturalRange(spec, 8);
    EXPECT_NEAR(p.high, 3.5 * kPerlinStd, 1e-12);
    EXPECT_LE(clampedFraction(*noiseField(spec, 1.0), 1.0 / 16, p, 100000), 0.001);
    spec.type = NoiseType::Worley;
    EXPECT_EQ(naturalRange(spec, 8).low, 0.0);
    EXPECT_EQ(naturalRange(spec, 8).high, 1.0);
}

TEST(NyquistWeighting, TableMatchesAnFftOfPerlin)
{
    // Perlin sampled 8 per unit over 16 units (a Hann window against the box edge), power per
    // wavenumber cube max |k_a| <= c summed, averaged over boxes. Bin m (wavenumber m/16) covers
    // [m − 0.5, m + 0.5]/16, so the bins up to m make the cube of half-width (m + 0.5)/16.
    constexpr int n = 128;
    constexpr double d = 1.0 / 8;
    std::vector<double> cutoffs;
    for (int m : {4, 6, 8, 10, 12, 16, 24}) cutoffs.push_back((m + 0.5) / (n * d));
    std::vector<double> inside(cutoffs.size(), 0.0);
    double total = 0;
    std::vector<std::complex<double>> data(size_t(n) * n * n);
    std::vector<double> win(n);
    for (int i = 0; i < n; ++i) win[size_t(i)] = 0.5 - 0.5 * std::cos(2 * M_PI * (i + 0.5) / n);
    for (int box = 0; box < 2; ++box) {
        const glm::dvec3 o(17.3 + 61.1 * box, 5.9 + 23.7 * box, 101.2 - 44.4 * box);
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b)
                for (int c = 0; c < n; ++c)
                    data[(size_t(a) * n + b) * n + c] =
                        perlin<double>(o + d * glm::dvec3(a, b, c)) * win[a] * win[b] * win[c];
        spectral::fft3(data, n, false);
        const auto wave = [&](int i) { return std::abs(i <= n / 2 ? i : i - n) / (n * d); };
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b)
                for (int c = 0; c < n; ++c) {
                    const double p = std::norm(data[(size_t(a) * n + b) * n + c]);
                    const double k = std::max({wave(a), wave(b), wave(c)});
                    total += p;
                    for (size_t i = 0; i < cutoffs.size(); ++i)
                        inside[i] += k < cutoffs[i] ? p : 0.0;
                }
    }
    for (size_t i = 0; i < cutoffs.size(); ++i) {
        EXPECT_NEAR(perlinPowerBelow(cutoffs[i]), inside[i] / total, 0.03) << "c " << cutoffs[i];
    }
}

TEST(NyquistWeighting, Schedule)
{
    FractalParams params;
    params.omega = 0.7;
    params.weighting = OctaveWeighting::Nyquist;
    // Octave i's blend is F(1/(2h·1.99^i)).
    const double h = 1.0 / 16;
    const double n = octaveCount(glm::dvec3(h, 0, 0), glm::dvec3(0.0), params);
    int count = 0;
    octaveSchedule(n, params).forEachFbmOctave([&](const Octave& o) {
        EXPECT_NEAR(o.blend, perlinPowerBelow(1.0 / (2 * h * o.frequency)), 1e-12);
        ++count;
    });
    EXPECT_GE(count, 5);
    EXPECT_LE(count, params.maxOctaves);
    // A point sample: the same octaves and weights as the blended schedule, to the bit.
    const glm::dvec3 p(0.3, 1.7, -2.2), zero(0.0);
    FractalParams blend = params;
    blend.weighting = OctaveWeighting::Blend;
    EXPECT_EQ(fbm(p, zero, zero, params), fbm(p, zero, zero, blend));
    EXPECT_EQ(turbulence(p, zero, zero, params), turbulence(p, zero, zero, blend));
    // Compat::Pbrt ignores the weighting.
    params.compat = blend.compat = Compat::Pbrt;
    const glm::dvec3 dx(h, 0, 0);
    EXPECT_EQ(fbm(p, dx, zero, params), fbm(p, dx, zero, blend));
    EXPECT_EQ(turbulence(p, dx, zero, params), turbulence(p, dx, zero, blend));
}

TEST(NyquistWeighting, LeafKernelsBitIdenticalAcrossIsas)
{
    const detail::KernelIsa saved = detail::activeKernelIsa();
    for (NoiseType type : {NoiseType::FBm, NoiseType::Turbulence}) {
        NoiseSpec spec;
        spec.type = type;
        spec.fractal.omega = 0.7;
        spec.fractal.weighting = OctaveWeighting::Nyquist;
        const FieldPtr field = noiseField(spec, 1.0);
        for (double h : {1.0 / 16, 1.0 / 64, 0.3}) {
            const LeafPoints leaf{glm::dvec3(3.1, -7.2, 11.9), h};
            double ref[kLeafVoxels], out[kLeafVoxels];
            detail::setKernelIsa(detail::KernelIsa::Scalar);
            field->evaluateLeaf(leaf, ref);
            // The point path gives the same bits as the leaf path.
            EXPECT_EQ(field->evaluate(leaf.point(77), h), ref[77]);
            for (detail::KernelIsa isa :
                 {detail::KernelIsa::Sse2, detail::KernelIsa::Avx2, detail::KernelIsa::Avx512}) {
                if (!detail::kernelIsaSupported(isa)) continue;
                detail::setKernelIsa(isa);
                field->evaluateLeaf(leaf, out);
                EXPECT_EQ(std::memcmp(ref, out, sizeof ref), 0) << detail::kernelIsaName(isa);
            }
        }
    }
    detail::setKernelIsa(saved);
}
