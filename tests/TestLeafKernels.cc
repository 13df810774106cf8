// The leaf kernels: every instruction-set variant gives the bits of the single-point functions,
// the float grid Perlin kernel is as accurate as perlin<float>, and the leaf-coherent Worley
// search is the exact point search, voxel for voxel.

#include "IsaUtil.h"
#include "TestUtil.h"

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace vdbnoise;
using detail::KernelIsa;
using test::IsaGuard;
using test::supportedIsas;

namespace {

constexpr int kVoxels = 512;

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

/// A leaf's per-axis noise-space coordinates: (origin + h·t)·frequency, as the fields compute.
struct LeafCoords {
    double q[3][8];
};

LeafCoords leafCoords(const glm::dvec3& origin, double h, double frequency)
{
    LeafCoords c;
    for (int a = 0; a < 3; ++a)
        for (int t = 0; t < 8; ++t) c.q[a][t] = (origin[a] + h * double(t)) * frequency;
    return c;
}

glm::dvec3 voxel(const LeafCoords& c, int n)
{
    return {c.q[0][n >> 6], c.q[1][(n >> 3) & 7], c.q[2][n & 7]};
}

/// worleyLeafNearest over leaf c against worleyNearest at each voxel, bit for bit, on every
/// instruction set (a failure for the first difference); returns the distances compared.
size_t compareWorleyLeafWithPoints(const LeafCoords& c, int k, WorleyMetric metric,
                                   const WorleyPointProcess& process, double density)
{
    std::vector<WorleyResult> expected(kVoxels);
    for (int v = 0; v < kVoxels; ++v)
        expected[size_t(v)] = worleyNearest(voxel(c, v), k, metric, process);
    size_t compared = 0;
    for (KernelIsa isa : supportedIsas()) {
        detail::setKernelIsa(isa);
        std::vector<double> dist(size_t(k) * kVoxels);
        detail::worleyLeafNearest(c.q[0], c.q[1], c.q[2], k, metric, process, dist.data());
        for (int v = 0; v < kVoxels; ++v)
            for (int m = 0; m < k; ++m) {
                ++compared;
                if (!sameBits(dist[size_t(m * kVoxels + v)], expected[size_t(v)].distance[m])) {
                    ADD_FAILURE() << detail::kernelIsaName(isa) << " density " << density
                                  << " metric " << int(metric) << " k " << k << " voxel " << v
                                  << " order " << m;
                    return compared;
                }
            }
    }
    return compared;
}

}  // namespace

TEST(LeafKernels, ReportsTheInstructionSets)
{
    std::printf("active: %s; supported:", detail::kernelIsaName(detail::activeKernelIsa()));
    for (KernelIsa isa : supportedIsas()) std::printf(" %s", detail::kernelIsaName(isa));
    std::printf("\n");
    EXPECT_TRUE(detail::kernelIsaSupported(KernelIsa::Scalar));
    EXPECT_TRUE(detail::kernelIsaSupported(KernelIsa::Sse2));
}

TEST(LeafKernels, GridPerlinWithinOneEMinus5OfDoubleAtEveryMagnitude)
{
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::printf("magnitude  max|grid - double|  max|grid - perlin<float>|\n");
    for (int e = 0; e <= 9; ++e) {
        double maxErr = 0, maxFloat = 0;
        for (int i = 0; i < 20000; ++i) {
            const glm::dvec3 p(u(rng) * std::pow(10.0, e), u(rng) * std::pow(10.0, e),
                               u(rng) * std::pow(10.0, e));
            const double g = detail::gridPerlin(p, glm::ivec3(0));
            maxErr = std::max(maxErr, std::fabs(g - perlin<double>(p)));
            maxFloat = std::max(maxFloat, std::fabs(g - double(perlin<float>(p))));
        }
        std::printf("1e%-8d %-19.3g %.3g\n", e, maxErr, maxFloat);
        EXPECT_LE(maxErr, 1e-5) << e;
        EXPECT_LE(maxFloat, 1e-5) << e;
    }
    // Zero on the lattice, 0 for non-finite input.
    EXPECT_EQ(detail::gridPerlin(glm::dvec3(3, -7, 250), glm::ivec3(0)), 0.0f);
    EXPECT_EQ(detail::gridPerlin(glm::dvec3(std::nan(""), 0.5, 0.5), glm::ivec3(0)), 0.0f);
    EXPECT_EQ(detail::gridPerlin(glm::dvec3(0.5, INFINITY, 0.5), glm::ivec3(0)), 0.0f);
}

TEST(LeafKernels, FractalLeafEqualsPointBitForBitOnEveryPath)
{
    IsaGuard guard;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    struct Mode {
        NoiseType type;
        Compat compat;
        OctaveWeighting weighting = OctaveWeighting::Blend;
    };
    const Mode modes[] = {{NoiseType::Perlin, Compat::Default},
                          {NoiseType::FBm, Compat::Default},
                          {NoiseType::Turbulence, Compat::Default},
                          {NoiseType::Turbulence, Compat::Pbrt},
                          {NoiseType::FBm, Compat::Default, OctaveWeighting::Nyquist},
                          {NoiseType::Turbulence, Compat::Default, OctaveWeighting::Nyquist}};
    size_t compared = 0, leaves = 0;
    // Voxels per lattice cell from 1/5 (the per-voxel path) to 1000 (one cell per leaf).
    for (double cellsPerVoxel : {1e-3, 0.01, 0.13, 0.26, 0.5, 0.99, 1.0, 1.7, 5.0}) {
        for (int trial = 0; trial < 4; ++trial) {
            const double h = 0.01 * (1 + trial);
            const double frequency = cellsPerVoxel / h;
            const glm::dvec3 origin = trial == 3 ? glm::dvec3(1e6 * u(rng), -1e4 * u(rng), 3e7)
                                                 : glm::dvec3(u(rng), u(rng), -u(rng)) * 50.0;
            const LeafCoords c = leafCoords(origin, h, frequency);
            for (const Mode& mode : modes) {
                FractalParams params;
                params.maxOctaves = 3 + trial;
                params.omega = 0.4 + 0.15 * trial;
                params.seed = uint32_t(trial * 7);
                params.compat = mode.compat;
                params.weighting = mode.weighting;
                const double n = trial == 2 ? 0.0 : 1.3 + 1.1 * trial;  // 0: clamped octaves
                const detail::FractalPlan plan = detail::makeFractalPlan(mode.type, n, params);
                double point[kVoxels];
                for (int v = 0; v < kVoxels; ++v) {
                    point[v] = detail::evaluateFractalPlan(plan, voxel(c, v));
                }
                for (KernelIsa isa : supportedIsas()) {
                    detail::setKernelIsa(isa);
                    double leaf[kVoxels];
                    detail::evaluateFractalPlanLeaf(plan, c.q[0], c.q[1], c.q[2], leaf);
                    ++leaves;
                    for (int v = 0; v < kVoxels; ++v) {
                        ++compared;
                        ASSERT_TRUE(sameBits(leaf[v], point[v]))
                            << detail::kernelIsaName(isa) << " type " << int(mode.type)
                            << " cells/voxel " << cellsPerVoxel << " trial " << trial << " voxel "
                            << v << ": " << leaf[v] << " vs " << point[v];
                    }
                }
            }
        }
    }
    std::printf("%zu leaves, %zu voxels: leaf == point, bit for bit\n", leaves, compared);
}

TEST(LeafKernels, FractalPlanMatchesTheTemplatesWithinFloatRounding)
{
    // The plan is fbmOctaves<float> / turbulenceOctaves<float> with the grid kernel: the same
    // sum to within the kernels' few-ulp difference.
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-20.0, 20.0);
    double maxErr = 0;
    for (int mode = 0; mode < 3; ++mode) {
        const Compat compat = mode == 1 ? Compat::Pbrt : Compat::Default;
        for (double n : {0.0, 0.4, 1.0, 2.55, 5.0, 7.9, 8.0, 12.3}) {
            FractalParams params;
            params.compat = compat;
            if (mode == 2) params.weighting = OctaveWeighting::Nyquist;
            params.seed = 3;
            const auto fbmPlan = detail::makeFractalPlan(NoiseType::FBm, n, params);
            const auto turbPlan = detail::makeFractalPlan(NoiseType::Turbulence, n, params);
            for (int i = 0; i < 500; ++i) {
                const glm::dvec3 p(u(rng), u(rng), u(rng));
                const double e1 = std::fabs(detail::evaluateFractalPlan(fbmPlan, p) -
                                            fbmOctaves<double>(p, n, params));
                const double e2 = std::fabs(detail::evaluateFractalPlan(turbPlan, p) -
                                            turbulenceOctaves<double>(p, n, params));
                maxErr = std::max({maxErr, e1, e2});
            }
        }
    }
    std::printf("max |plan (float grid kernel) - double templates| = %.3g\n", maxErr);
    EXPECT_LE(maxErr, 1e-5);
}

TEST(LeafKernels, WorleyLeafIsTheExactPointSearch)
{
    IsaGuard guard;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t compared = 0, fallbacks = 0;
    for (double density : {0.05, 0.3, 1.0, 8.0}) {
        for (WorleyMetric metric :
             {WorleyMetric::Euclidean, WorleyMetric::Manhattan, WorleyMetric::Chebyshev}) {
            const WorleyPointProcess process(density, uint32_t(density * 10));
            for (double cubesPerVoxel : {0.01, 0.1, 0.4, 0.7, 1.0, 1.6, 2.5}) {
                const int k = 1 + int(compared / 7) % 4;
                const double h = 0.05;
                const glm::dvec3 origin = glm::dvec3(u(rng), u(rng), u(rng)) * 100.0 - 50.0;
                const LeafCoords c = leafCoords(origin, h, cubesPerVoxel / h);
                fallbacks +=
                    cubesPerVoxel > 2.0;  // wider than kMaxSpan cubes: the per-voxel search
                compared += compareWorleyLeafWithPoints(c, k, metric, process, density);
                if (HasFailure()) return;
            }
        }
    }
    std::printf("%zu distances equal to worleyNearest, bit for bit\n", compared);
}

TEST(LeafKernels, WorleyLeavesWithinACubeAreTheExactPointSearchForEveryOrder)
{
    // A leaf narrower than a cube drops, for all its voxels at once, the points that k others
    // beat everywhere (prunePoints): every order k, metric and instruction set, leaves inside one
    // cube and across cube faces, densities from a few points in the gathered box to ~100,
    // coordinates rising, falling and out of order.
    IsaGuard guard;
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t compared = 0;
    for (double density : {0.4, 1.0, 3.5})
        for (WorleyMetric metric :
             {WorleyMetric::Euclidean, WorleyMetric::Manhattan, WorleyMetric::Chebyshev})
            for (int k = 1; k <= 4; ++k)
                for (double cubesPerVoxel : {0.004, 0.03, 0.12, -0.03}) {
                    // Negative: coordinates that fall along every axis (the API allows it).
                    const WorleyPointProcess process(density, uint32_t(7 * k + int(metric)));
                    for (int trial = 0; trial < 6; ++trial) {
                        const double h = 0.05;
                        const glm::dvec3 origin = glm::dvec3(u(rng), u(rng), u(rng)) * 40.0 - 20.0;
                        LeafCoords c = leafCoords(origin, h, cubesPerVoxel / h);
                        // Every other trial out of order along x (voxels 0 and 3 swapped).
                        if (trial % 2) std::swap(c.q[0][0], c.q[0][3]);
                        compared += compareWorleyLeafWithPoints(c, k, metric, process, density);
                        if (HasFailure()) return;
                    }
                }
    std::printf("%zu distances equal to worleyNearest, bit for bit\n", compared);
}

TEST(LeafKernels, WorleyLeafAtLargeAndNonFiniteCoordinates)
{
    const WorleyPointProcess process(1.0, 4);
    for (double base : {1e12, -3e15, 8.9e18}) {
        const LeafCoords c = leafCoords(glm::dvec3(base, -base, 0.5 * base), 0.03, 1.0);
        double dist[kVoxels];
        detail::worleyLeafNearest(c.q[0], c.q[1], c.q[2], 1, WorleyMetric::Euclidean, process,
                                  dist);
        for (int v = 0; v < kVoxels; ++v) {
            ASSERT_TRUE(sameBits(
                dist[v],
                worleyNearest(voxel(c, v), 1, WorleyMetric::Euclidean, process).distance[0]))
                << base << " voxel " << v;
        }
    }
    LeafCoords c = leafCoords(glm::dvec3(0.2), 0.03, 1.0);
    c.q[1][3] = std::numeric_limits<double>::quiet_NaN();
    c.q[2][0] = INFINITY;
    double dist[kVoxels];
    detail::worleyLeafNearest(c.q[0], c.q[1], c.q[2], 1, WorleyMetric::Euclidean, process, dist);
    for (int v = 0; v < kVoxels; ++v) {
        ASSERT_TRUE(sameBits(
            dist[v], worleyNearest(voxel(c, v), 1, WorleyMetric::Euclidean, process).distance[0]));
    }
}

TEST(LeafKernels, PackLeafIsTheSameOnEveryPath)
{
    IsaGuard guard;
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    double values[kVoxels];
    for (double& v : values) v = u(rng);
    values[3] = std::numeric_limits<double>::quiet_NaN();
    values[4] = INFINITY;
    values[5] = -INFINITY;
    values[6] = 1e-4;   // float(1e-4) == cutoff: stays off
    values[7] = 1e300;  // overflows float: off
    values[8] = -0.0;
    const float cutoff = 1e-4f;
    float refBuffer[kVoxels];
    uint64_t refMask[8] = {};
    int refCount = 0;
    for (int n = 0; n < kVoxels; ++n) {
        const float v = float(values[n]);
        const bool on = v > cutoff && std::isfinite(v);
        refBuffer[n] = on ? v : 0.0f;
        refMask[n >> 6] |= uint64_t(on) << (n & 63);
        refCount += on;
    }
    for (KernelIsa isa : supportedIsas()) {
        float buffer[kVoxels];
        uint64_t mask[8];
        const int count = detail::leafKernels(isa).packLeaf(values, cutoff, buffer, mask);
        EXPECT_EQ(count, refCount) << detail::kernelIsaName(isa);
        EXPECT_EQ(std::memcmp(buffer, refBuffer, sizeof buffer), 0) << detail::kernelIsaName(isa);
        EXPECT_EQ(std::memcmp(mask, refMask, sizeof mask), 0) << detail::kernelIsaName(isa);
    }
}

TEST(LeafKernels, WorleyFieldsLeafEqualsPoint)
{
    WorleyParams params;
    params.density = 1.0;
    for (WorleyFeature feature : {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F2MinusF1}) {
        params.feature = feature;
        const FieldPtr fields[] = {
            worleyField(params, 9.0, glm::dvec3(0.3)),
            worleyFbmField(params, FractalParams{0.5, 3, 1.5, 2, Compat::Default}, 5.0,
                           glm::dvec3(-4.0))};
        for (const FieldPtr& field : fields) {
            for (double h : {1.0 / 128, 1.0 / 16}) {
                const LeafPoints leaf{glm::dvec3(0.25, 0.5, 0.125) + 0.5 * h, h};
                double out[kVoxels];
                field->evaluateLeaf(leaf, out);
                for (int v = 0; v < kVoxels; ++v) {
                    ASSERT_TRUE(sameBits(out[v], field->evaluate(leaf.point(v), h))) << v;
                }
            }
        }
    }
}

namespace {

/// A field that forwards everything but evaluateLeafAbove (so the sampler evaluates every octave).
class ExactOnly final : public Field {
public:
    explicit ExactOnly(FieldPtr f) : mF(std::move(f)) {}
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mF->evaluateLeaf(leaf, out);
    }
    Interval bound(const Box& b, double h) const override { return mF->bound(b, h); }
    double octavesUsed(double h) const override { return mF->octavesUsed(h); }

private:
    FieldPtr mF;
};

/// Samples field as the sampler does and with every threshold shortcut off (ExactOnly); expects
/// the same topology and values, and returns the exact grid.
openvdb::FloatGrid::Ptr expectSameGridAsExact(const FieldPtr& field, const SamplerSettings& s,
                                              size_t index)
{
    const auto fast = sampleField(*field, s);
    const auto exact = sampleField(ExactOnly(field), s);
    EXPECT_TRUE(fast->tree().hasSameTopology(exact->tree())) << index;
    size_t differ = 0;
    for (auto it = exact->cbeginValueOn(); it; ++it)
        differ += fast->tree().getValue(it.getCoord()) != *it;
    EXPECT_EQ(differ, 0u) << index;
    return exact;
}

}  // namespace

TEST(LeafKernels, ThresholdedLeavesStopEarlyAndKeepEveryActiveVoxel)
{
    openvdb::initialize();
    SamplerSettings s;
    s.voxelSize = 1.0 / 64;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(63));
    std::vector<FieldPtr> fields;
    for (NoiseType type : {NoiseType::FBm, NoiseType::Turbulence}) {
        FieldVolumeParams p;
        p.noise = type;
        p.fractal.octaveBias = kGridOctaveBias;
        p.low = type == NoiseType::FBm ? 0.25 : 0.55;
        p.high = p.low + 0.4;
        p.frequency = 3.0;
        fields.push_back(makeNoiseVolumeField(p, 1.0 / 64));  // low and high given
    }
    // Monotone nodes with constant operands carry the threshold down too.
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    fbm.fractal.octaveBias = 0.0;  // pbrt's rule (the default would be the grid's)
    const FieldPtr n = noiseField(fbm, 5.0);
    fields.push_back(
        clampField(mulField(addField(n, constantField(-0.2)), constantField(3.0)), 0.0, 1.0));
    fields.push_back(maxField(subField(n, constantField(0.3)), constantField(-1.0)));
    fields.push_back(minField(constantField(0.5), n));
    for (size_t f = 0; f < fields.size(); ++f) {
        const FieldPtr& field = fields[f];
        const auto exact = expectSameGridAsExact(field, s, f);
        // Some leaves did stop early, and every value they returned stays at or below the cutoff.
        int stopped = 0;
        for (int x = 0; x < 64; x += 8)
            for (int y = 0; y < 64; y += 8)
                for (int z = 0; z < 64; z += 8) {
                    const LeafPoints leaf{(glm::dvec3(x, y, z) + 0.5) * s.voxelSize, s.voxelSize};
                    double a[kVoxels], b[kVoxels];
                    field->evaluateLeaf(leaf, a);
                    field->evaluateLeafAbove(leaf, double(s.cutoff), b);
                    bool same = true;
                    for (int v = 0; v < kVoxels; ++v) {
                        if (a[v] > double(s.cutoff)) {
                            ASSERT_TRUE(sameBits(a[v], b[v])) << f << " " << v;
                        } else {
                            ASSERT_FALSE(b[v] > double(s.cutoff)) << f << " " << v;
                        }
                        same = same && sameBits(a[v], b[v]);
                    }
                    stopped += !same;
                }
        std::printf("field %zu: %llu active voxels, %d of 512 leaves differ below the cutoff\n", f,
                    (unsigned long long)exact->activeVoxelCount(), stopped);
    }
    // Below a clamp both paths give 0; the affine map underneath shows the octaves that stopped.
    NoiseSpec turb;
    turb.type = NoiseType::Turbulence;
    turb.fractal.octaveBias = 0.0;
    for (const FieldPtr& field : {affineField(noiseField(fbm, 3.0), 2.5, -0.625),
                                  affineField(noiseField(turb, 3.0), 2.5, -1.375)}) {
        int stopped = 0;
        for (int l = 0; l < 512; ++l) {
            const LeafPoints leaf{
                (glm::dvec3(l & 7, (l >> 3) & 7, l >> 6) * 8.0 + 0.5) * s.voxelSize, s.voxelSize};
            double a[kVoxels], b[kVoxels];
            field->evaluateLeaf(leaf, a);
            field->evaluateLeafAbove(leaf, double(s.cutoff), b);
            bool same = true;
            for (int v = 0; v < kVoxels; ++v) same = same && sameBits(a[v], b[v]);
            stopped += !same;
        }
        std::printf("%d of 512 leaves stopped adding octaves early\n", stopped);
        EXPECT_GT(stopped, 20);
    }
}

TEST(LeafKernels, CachedFieldIsTheField)
{
    const FieldPtr w =
        worleyFbmField(WorleyParams{}, FractalParams{0.5, 3, 1.5, 0, Compat::Default}, 12.0);
    const FieldPtr c = cachedField(w);
    const FieldPtr twice = addField(c, mulField(affineField(c, -2.0, 1.0), constantField(0.3)));
    const FieldPtr plain = addField(w, mulField(affineField(w, -2.0, 1.0), constantField(0.3)));
    for (double x : {0.0, 0.25, 0.5}) {
        const LeafPoints leaf{glm::dvec3(x, 0.5, 0.125), 1.0 / 128};
        double a[kVoxels], b[kVoxels];
        twice->evaluateLeaf(leaf, a);
        plain->evaluateLeaf(leaf, b);
        for (int v = 0; v < kVoxels; ++v) {
            ASSERT_TRUE(sameBits(a[v], b[v])) << v;
            ASSERT_TRUE(sameBits(a[v], twice->evaluate(leaf.point(v), leaf.voxelSize))) << v;
        }
    }
}

TEST(LeafKernels, NestedCachedFieldsKeepTheirOwnValues)
{
    // All cached fields of a thread share one slot: an outer cached field whose input reads an
    // inner one must still return outer = noise + inner, not the inner values twice.
    NoiseSpec spec;
    spec.type = NoiseType::FBm;
    const FieldPtr inner = cachedField(
        worleyFbmField(WorleyParams{}, FractalParams{0.5, 2, 1.5, 0, Compat::Default}, 6.0));
    const FieldPtr outer = cachedField(addField(noiseField(spec, 4.0), inner));
    const FieldPtr both = addField(outer, inner);  // outer first, then inner (a cache hit or not)
    for (double x : {0.0, 0.5}) {
        const LeafPoints leaf{glm::dvec3(x, 0.25, 0.125), 1.0 / 64};
        for (int pass = 0; pass < 2; ++pass) {  // the second pass starts from a filled slot
            double a[kVoxels], o[kVoxels];
            both->evaluateLeaf(leaf, a);
            outer->evaluateLeaf(leaf, o);
            for (int v = 0; v < kVoxels; ++v) {
                const glm::dvec3 p = leaf.point(v);
                const double want = outer->evaluate(p, leaf.voxelSize);
                ASSERT_TRUE(sameBits(o[v], want)) << "pass " << pass << " voxel " << v;
                ASSERT_TRUE(sameBits(a[v], want + inner->evaluate(p, leaf.voxelSize))) << v;
            }
        }
    }
}

TEST(LeafKernels, ArithmeticKernelsAreTheSameOnEveryPath)
{
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    double v[kVoxels], a[kVoxels], b[kVoxels], c[kVoxels], d[kVoxels];
    for (int n = 0; n < kVoxels; ++n)
        v[n] = u(rng), a[n] = u(rng), b[n] = u(rng), c[n] = u(rng), d[n] = u(rng);
    v[1] = std::numeric_limits<double>::quiet_NaN();
    v[2] = INFINITY;
    v[3] = -INFINITY;
    b[4] = a[4];    // zero range: c
    v[5] = 1e-310;  // subnormal, huge and signed zero inputs
    v[6] = 1e308;
    v[7] = -0.0;
    const auto remap = [](double x, double lo, double hi, double c0, double d0) {
        const double range = hi - lo;
        return range == 0.0 ? c0 : c0 + (x - lo) * (d0 - c0) / range;
    };
    for (KernelIsa isa : supportedIsas()) {
        const detail::LeafKernelTable& k = detail::leafKernels(isa);
        double r1[kVoxels], r2[kVoxels], r3[kVoxels], r4[kVoxels];
        std::copy(v, v + kVoxels, r1);
        std::copy(v, v + kVoxels, r2);
        std::copy(v, v + kVoxels, r3);
        std::copy(v, v + kVoxels, r4);
        k.remapArrays(r1, a, b, c, d);
        k.remapConstant(r2, 0.1, 0.7, -0.3, 1.9);
        k.remapConstant(r3, 0.5, 0.5, 0.25, 1.0);
        k.clampValues(r4, -0.5, 0.75);
        for (int n = 0; n < kVoxels; ++n) {
            ASSERT_TRUE(sameBits(r1[n], remap(v[n], a[n], b[n], c[n], d[n])))
                << detail::kernelIsaName(isa) << n;
            ASSERT_TRUE(sameBits(r2[n], remap(v[n], 0.1, 0.7, -0.3, 1.9)))
                << detail::kernelIsaName(isa) << n;
            ASSERT_TRUE(sameBits(r3[n], 0.25)) << detail::kernelIsaName(isa) << n;
        }
        // Ranges of a power of two (affine maps: 1) multiply by the exact reciprocal: still the
        // division's bits, including overflow to Inf and the subnormals. A range of 3 (whose
        // reciprocal would round 188 of these voxels differently) still divides.
        const double pow2[][4] = {
            {-1.0, 2.0, 0.5, 2.5},     {0.0, 1.0, -0.3, 1.9},      {0.25, 1.25, 0.0, -166.0},
            {1.0, -3.0, 0.5, 0.75},    {0.0, 0x1p-1000, 0.0, 1.5}, {0.0, 0x1p1000, -1.0, 1e300},
            {0.0, 0x1p1023, 0.0, 1.0}, {0.0, 0x1p-1022, 0.0, 1.0}, {0.0, 0x1p-1060, 0.0, 3.0}};
        for (const auto& m : pow2) {
            double r5[kVoxels];
            std::copy(v, v + kVoxels, r5);
            k.remapConstant(r5, m[0], m[1], m[2], m[3]);
            for (int n = 0; n < kVoxels; ++n)
                ASSERT_TRUE(sameBits(r5[n], remap(v[n], m[0], m[1], m[2], m[3])))
                    << detail::kernelIsaName(isa) << " range " << m[1] - m[0] << " voxel " << n;
        }
        for (int n = 0; n < kVoxels; ++n) {
            const double x = v[n];
            ASSERT_TRUE(sameBits(r4[n], x < -0.5        ? -0.5
                                        : x > 0.75      ? 0.75
                                        : std::isnan(x) ? -0.5
                                                        : x))
                << detail::kernelIsaName(isa) << n;
        }
    }
}

/// Field::evaluateLeafWithin reads a band by its least lo and greatest hi where each side is
/// finite throughout: the kernel against the plain scan, with the ends at every lane of the
/// first and last vectors and one NaN or infinity anywhere.
TEST(LeafKernels, BandEndsAreTheScanOnEveryPath)
{
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    std::uniform_int_distribution<int> at(0, kVoxels - 1);
    const double specials[] = {std::numeric_limits<double>::quiet_NaN(), INFINITY, -INFINITY};
    int cases = 0;
    for (int trial = 0; trial < 400; ++trial) {
        double lo[kVoxels], hi[kVoxels];
        for (int n = 0; n < kVoxels; ++n) lo[n] = u(rng), hi[n] = u(rng);
        // The extremes at a lane of the first or the last vector, or anywhere.
        const int where = trial < 16 ? (trial < 8 ? trial : kVoxels - 16 + trial) : at(rng);
        lo[where] = -7.0 - trial;
        hi[trial % 3 == 0 ? where : at(rng)] = 7.0 + trial;
        if (trial % 4 == 1) lo[at(rng)] = specials[trial % 3];
        if (trial % 4 == 2) hi[at(rng)] = specials[trial % 3];
        if (trial % 4 == 3) lo[at(rng)] = specials[trial % 3], hi[at(rng)] = specials[0];
        double least = INFINITY, greatest = -INFINITY;
        bool finiteLo = true, finiteHi = true;
        for (int n = 0; n < kVoxels; ++n) {
            finiteLo = finiteLo && std::isfinite(lo[n]);
            finiteHi = finiteHi && std::isfinite(hi[n]);
            least = std::min(least, lo[n]);
            greatest = std::max(greatest, hi[n]);
        }
        for (KernelIsa isa : supportedIsas()) {
            double ends[2];
            bool finite[2];
            detail::leafKernels(isa).bandEnds(lo, hi, ends, finite);
            ASSERT_EQ(finite[0], finiteLo) << detail::kernelIsaName(isa) << " trial " << trial;
            ASSERT_EQ(finite[1], finiteHi) << detail::kernelIsaName(isa) << " trial " << trial;
            if (finiteLo) {
                ASSERT_EQ(ends[0], least) << detail::kernelIsaName(isa) << " trial " << trial;
            }
            if (finiteHi) {
                ASSERT_EQ(ends[1], greatest) << detail::kernelIsaName(isa) << " trial " << trial;
            }
            ++cases;
        }
    }
    EXPECT_GE(cases, 400);
}

TEST(LeafKernels, FewVoxelsPerCellLeavesEqualPointBitForBitOnEveryPath)
{
    // One or two voxels per lattice cell (consecutive lattice coordinates along each axis, the
    // run paths of the kernel, including runs that end near the end of the permutation table):
    // many random leaves, FBm-3 and plain Perlin, every instruction set against the point path.
    IsaGuard guard;
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t compared = 0;
    for (double cellsPerVoxel : {0.5, 0.75, 0.985, 1.0}) {
        for (int trial = 0; trial < 150; ++trial) {
            const double h = 1.0 / 256.0;
            const glm::dvec3 origin = glm::dvec3(u(rng), u(rng), u(rng)) * 2000.0 - 1000.0;
            const LeafCoords c = leafCoords(origin, h, cellsPerVoxel / h);
            FractalParams params;
            params.maxOctaves = 3;
            params.seed = uint32_t(trial);
            const NoiseType type = trial % 2 ? NoiseType::FBm : NoiseType::Perlin;
            const detail::FractalPlan plan = detail::makeFractalPlan(type, 3.0, params);
            double point[kVoxels];
            for (int v = 0; v < kVoxels; ++v)
                point[v] = detail::evaluateFractalPlan(plan, voxel(c, v));
            for (KernelIsa isa : supportedIsas()) {
                detail::setKernelIsa(isa);
                double leaf[kVoxels];
                detail::evaluateFractalPlanLeaf(plan, c.q[0], c.q[1], c.q[2], leaf);
                for (int v = 0; v < kVoxels; ++v, ++compared) {
                    ASSERT_TRUE(sameBits(leaf[v], point[v]))
                        << detail::kernelIsaName(isa) << " cells/voxel " << cellsPerVoxel
                        << " trial " << trial << " voxel " << v << ": " << leaf[v] << " vs "
                        << point[v];
                }
            }
        }
    }
    std::printf("%zu voxels: leaf == point, bit for bit\n", compared);
}

TEST(LeafKernels, PackedLeavesAreThePointValuesPackedOnEveryPath)
{
    // Field::evaluateLeafPacked against the point values packed by hand (buffer, mask, count):
    // plain Perlin (written straight into the buffer by the kernel), FBm (evaluateLeafAbove,
    // then packLeaf), a leaf the kernel declines (coordinates beyond 2^53, one voxel at a time)
    // and cutoffs that keep all, some and none of the voxels, on every instruction set.
    IsaGuard guard;
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t packed = 0, kept = 0;
    for (const NoiseType type : {NoiseType::Perlin, NoiseType::FBm}) {
        NoiseSpec spec;
        spec.type = type;
        spec.fractal.maxOctaves = 4;
        for (const double frequency : {2.0, 128.0, 1e15}) {
            const FieldPtr field = noiseField(spec, frequency);
            for (int trial = 0; trial < 20; ++trial) {
                const double h = 1.0 / 256.0;
                const glm::dvec3 origin = glm::dvec3(u(rng), u(rng), u(rng)) * 20.0 - 10.0;
                const LeafPoints leaf{origin, h};
                for (const float cutoff : {-3.0e38f, 0.0f, 0.25f, 2.0f}) {
                    float refBuffer[kVoxels];
                    uint64_t refMask[8] = {};
                    int refCount = 0;
                    for (int n = 0; n < kVoxels; ++n) {
                        const float v = float(field->evaluate(leaf.point(n), h));
                        const bool on = v > cutoff && std::isfinite(v);
                        refBuffer[n] = on ? v : 0.0f;
                        refMask[n >> 6] |= uint64_t(on) << (n & 63);
                        refCount += on;
                    }
                    for (KernelIsa isa : supportedIsas()) {
                        detail::setKernelIsa(isa);
                        float buffer[kVoxels];
                        uint64_t mask[8];
                        std::fill(buffer, buffer + kVoxels, std::nanf(""));
                        std::fill(mask, mask + 8, ~uint64_t(0));
                        const int count = field->evaluateLeafPacked(leaf, cutoff, buffer, mask);
                        const std::string what = std::string(detail::kernelIsaName(isa)) + " " +
                                                 noiseTypeName(type) + " frequency " +
                                                 std::to_string(frequency) + " cutoff " +
                                                 std::to_string(cutoff);
                        ASSERT_EQ(count, refCount) << what;
                        ASSERT_EQ(std::memcmp(mask, refMask, sizeof mask), 0) << what;
                        ASSERT_EQ(std::memcmp(buffer, refBuffer, sizeof buffer), 0) << what;
                        ++packed;
                        kept += size_t(count);
                    }
                }
            }
        }
    }
    std::printf("%zu leaves packed, %zu voxels kept: the point values, packed\n", packed, kept);
}

TEST(LeafKernels, SumsAndReversedMapsCarryTheThresholdAndKeepEveryActiveVoxel)
{
    // A threshold on a decreasing map of a sum (a cloud's inside from its displaced distance)
    // becomes one below which the sum is kept; the sum evaluates its cheaper operand and the
    // dearer one only where the first leaves it a chance. The grid is the exact one, voxel for
    // voxel, and every leaf keeps the exact bits of every value past the threshold.
    openvdb::initialize();
    SamplerSettings s;
    s.voxelSize = 1.0 / 96;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(95));
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    WorleyParams worley;
    const FractalParams billows{0.65, 4, kGridOctaveBias, 0, Compat::Default};
    const FieldPtr distance =
        addField(addField(sphereDistanceField(glm::dvec3(0.5), 0.3),
                          affineField(worleyFbmField(worley, billows, 4.0), -0.1, 0.03)),
                 affineField(noiseField(fbm, 3.0), 0.03, 0.0));
    CloudParams animated;
    animated.fractal.time = 0.7;
    animated.wind = glm::dvec3(1.0, 0.0, 0.5);
    const std::vector<FieldPtr> fields = {
        clampField(affineField(distance, -1.0 / 0.01, 0.0), 0.0, 1.0),
        affineField(maxField(distance, affineField(coordinateField(2), -1.0, 0.3)), -2.0, 0.1),
        makeCloudField(CloudParams{}), makeCloudField(animated)};
    for (size_t f = 0; f < fields.size(); ++f) {
        const FieldPtr& field = fields[f];
        const auto exact = expectSameGridAsExact(field, s, f);
        EXPECT_GT(exact->activeVoxelCount(), 1000u) << f;
        // (The clamps map every value past the threshold to the same bound, so the values alone
        // do not show the work spared; the distance below does.)
        std::mt19937 rng{unsigned(f)};
        std::uniform_real_distribution<double> u(0.05, 0.85);
        for (int l = 0; l < 300; ++l) {
            const LeafPoints leaf{glm::dvec3(u(rng), u(rng), u(rng)), s.voxelSize};
            double a[kVoxels], b[kVoxels];
            field->evaluateLeaf(leaf, a);
            field->evaluateLeafAbove(leaf, double(s.cutoff), b);
            for (int v = 0; v < kVoxels; ++v) {
                if (a[v] > double(s.cutoff)) {
                    ASSERT_TRUE(sameBits(a[v], b[v])) << f << " leaf " << l << " voxel " << v;
                } else {
                    ASSERT_FALSE(b[v] > double(s.cutoff)) << f << " leaf " << l << " voxel " << v;
                }
            }
        }
        std::printf("field %zu: %llu active voxels, the same grid\n", f,
                    (unsigned long long)exact->activeVoxelCount());
    }
    // evaluateLeafBelow of the distance itself, at thresholds across its range: the values below
    // are exact, the others not below.
    for (double t : {-0.2, -0.05, 0.0, 0.05, 0.2}) {
        int spared = 0;
        for (int l = 0; l < 200; ++l) {
            const LeafPoints leaf{glm::dvec3(l % 7, (l / 7) % 7, l / 49) * 0.11 + 0.1, 1.0 / 128};
            double a[kVoxels], b[kVoxels];
            distance->evaluateLeaf(leaf, a);
            distance->evaluateLeafBelow(leaf, t, b);
            bool same = true;
            for (int v = 0; v < kVoxels; ++v) {
                if (a[v] < t) {
                    ASSERT_TRUE(sameBits(a[v], b[v])) << t << " leaf " << l << " voxel " << v;
                } else {
                    ASSERT_FALSE(b[v] < t) << t << " leaf " << l << " voxel " << v;
                }
                same = same && sameBits(a[v], b[v]);
            }
            spared += !same;
        }
        std::printf("below %.2f: %d of 200 leaves spared the billows\n", t, spared);
        EXPECT_GT(spared, 0) << t;
    }
}

TEST(LeafKernels, SumsWithNonFiniteOperandsKeepEveryValuePastTheThreshold)
{
    // x·∞ is ±∞, and NaN at x = 0: the cheaper operand of this sum is not finite in the leaves
    // around x = 0, where the sum cannot seek a threshold for the other operand and evaluates it
    // whole. Every value past the threshold keeps evaluateLeaf's bits, NaN and ∞ included.
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    const double inf = std::numeric_limits<double>::infinity();
    const FieldPtr wild = mulField(coordinateField(0), constantField(inf));
    const FieldPtr sum = addField(wild, noiseField(fbm, 3.0));
    const double h = 1.0 / 64;
    int nonFinite = 0;
    for (int l = 0; l < 16; ++l) {
        const LeafPoints leaf{glm::dvec3(-4 * h * (l % 3), 0.1 * l, 0.05 * l), h};
        double a[kVoxels], above[kVoxels], below[kVoxels];
        sum->evaluateLeaf(leaf, a);
        sum->evaluateLeafAbove(leaf, 0.1, above);
        sum->evaluateLeafBelow(leaf, -0.1, below);
        for (int v = 0; v < kVoxels; ++v) {
            nonFinite += !std::isfinite(a[v]);
            if (a[v] > 0.1 || std::isnan(a[v])) {
                ASSERT_TRUE(sameBits(a[v], above[v])) << "leaf " << l << " voxel " << v;
            } else {
                ASSERT_FALSE(above[v] > 0.1) << "leaf " << l << " voxel " << v;
            }
            if (a[v] < -0.1 || std::isnan(a[v])) {
                ASSERT_TRUE(sameBits(a[v], below[v])) << "leaf " << l << " voxel " << v;
            } else {
                ASSERT_FALSE(below[v] < -0.1) << "leaf " << l << " voxel " << v;
            }
        }
    }
    EXPECT_GT(nonFinite, 0);
}
