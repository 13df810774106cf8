// noiseField does what it says: Worley through it is worleyField's leaf-coherent search (worley()
// at every voxel, bit for bit), and a NoiseSpec's automatic octave bias is the grid default in
// grids and pbrt's 0 at points, while an explicit bias stays as given.

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Gradient.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <typeinfo>
#include <vector>

using namespace vdbnoise;

namespace {

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

constexpr WorleyMetric kMetrics[] = {WorleyMetric::Euclidean, WorleyMetric::Manhattan,
                                     WorleyMetric::Chebyshev};
constexpr WorleyFeature kFeatures[] = {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F3,
                                       WorleyFeature::F4, WorleyFeature::F2MinusF1};

// Leaves near and far from the origin, on both sides, with small and large voxels.
const LeafPoints kLeaves[] = {
    {glm::dvec3(0.0), 1.0 / 64},
    {glm::dvec3(-0.75, 0.3125, 1.5), 1.0 / 128},
    {glm::dvec3(123.4, -56.7, 8.9), 0.05},
    {glm::dvec3(-1e4, 2e4, -3e4), 0.37},
};

}  // namespace

TEST(NoiseField, WorleyIsTheLeafSearchAndWorleyAtEveryVoxel)
{
    const double frequency = 3.0;
    const glm::dvec3 offset(0.25, -1.5, 7.0);
    size_t voxels = 0;
    for (WorleyMetric metric : kMetrics)
        for (WorleyFeature feature : kFeatures)
            for (double density : {0.3, 1.0, 4.0}) {
                NoiseSpec spec;
                spec.type = NoiseType::Worley;
                spec.worley = WorleyParams{density, metric, feature, 17};
                const FieldPtr leafSearch = worleyField(spec.worley, frequency, offset);
                for (Precision precision : {Precision::Float, Precision::Double}) {
                    const FieldPtr field = noiseField(spec, frequency, offset, precision);
                    // The same node as worleyField, so the same leaf-coherent search and speed.
                    const Field &node = *field, &leafNode = *leafSearch;
                    EXPECT_EQ(typeid(node), typeid(leafNode));
                    EXPECT_EQ(field->octavesUsed(0.01), -1.0);
                    for (const LeafPoints& leaf : kLeaves) {
                        double got[kLeafVoxels], want[kLeafVoxels];
                        field->evaluateLeaf(leaf, got);
                        leafSearch->evaluateLeaf(leaf, want);
                        for (int n = 0; n < kLeafVoxels; ++n, ++voxels) {
                            const glm::dvec3 p = leaf.point(n);
                            const double point = worley(p * frequency + offset, spec.worley);
                            ASSERT_TRUE(sameBits(got[n], want[n])) << n;
                            ASSERT_TRUE(sameBits(got[n], point)) << n;
                            ASSERT_TRUE(sameBits(field->evaluate(p, leaf.voxelSize), point)) << n;
                        }
                    }
                }
            }
    EXPECT_EQ(voxels, size_t(3 * 5 * 3 * 2 * 4 * kLeafVoxels));
}

TEST(NoiseField, WorleyIsValidatedLikeEveryNoise)
{
    NoiseSpec spec;
    spec.type = NoiseType::Worley;
    EXPECT_NO_THROW(noiseField(spec, 2.0));
    EXPECT_THROW(noiseField(spec, 0.0), ValueError);
    EXPECT_THROW(noiseField(spec, std::numeric_limits<double>::quiet_NaN()), ValueError);
    spec.worley.density = 0.0;
    EXPECT_THROW(noiseField(spec, 2.0), ValueError);
}

TEST(NoiseField, DefaultOctaveBiasIsTheGridDefaultInGridsAndZeroAtPoints)
{
    // Footprint 1/64 · 4 = 1/16: pbrt's count is 3, so biases 0, 0.5 and 1.5 give 3, 3.5, 4.5.
    const double frequency = 4.0, h = 1.0 / 64;
    const LeafPoints leaf{glm::dvec3(0.1, -0.2, 0.3), h};
    const glm::dvec3 footprint(h * frequency, 0.0, 0.0), zero(0.0);
    struct Case {
        NoiseType type;
        double gridBias;
    };
    for (const Case& c : {Case{NoiseType::FBm, 1.5}, Case{NoiseType::Turbulence, 0.5},
                          Case{NoiseType::Wrinkled, 0.5}}) {
        NoiseSpec automatic;
        automatic.type = c.type;
        ASSERT_TRUE(isAutoOctaveBias(automatic.fractal.octaveBias));
        EXPECT_NO_THROW(validate(automatic));
        EXPECT_EQ(gridOctaveBias(c.type), c.gridBias);
        EXPECT_EQ(resolvedOctaveBias(automatic, /*inGrid=*/true), c.gridBias);
        EXPECT_EQ(resolvedOctaveBias(automatic, /*inGrid=*/false), 0.0);
        NoiseSpec grid = automatic, zeroBias = automatic;
        grid.fractal.octaveBias = c.gridBias;
        zeroBias.fractal.octaveBias = 0.0;
        const int octaves = automatic.fractal.maxOctaves;
        for (Precision precision : {Precision::Float, Precision::Double}) {
            const FieldPtr fAuto = noiseField(automatic, frequency, {}, precision);
            const FieldPtr fGrid = noiseField(grid, frequency, {}, precision);
            const FieldPtr fZero = noiseField(zeroBias, frequency, {}, precision);
            EXPECT_EQ(fAuto->octavesUsed(h), octaveCount(h * frequency, octaves, c.gridBias));
            EXPECT_EQ(fZero->octavesUsed(h), octaveCount(h * frequency, octaves, 0.0));
            EXPECT_EQ(fZero->octavesUsed(h), 3.0);
            EXPECT_EQ(fAuto->octavesUsed(h), 3.0 + c.gridBias);
            double a[kLeafVoxels], g[kLeafVoxels], z[kLeafVoxels];
            fAuto->evaluateLeaf(leaf, a);
            fGrid->evaluateLeaf(leaf, g);
            fZero->evaluateLeaf(leaf, z);
            int differ = 0;
            for (int n = 0; n < kLeafVoxels; ++n) {
                ASSERT_TRUE(sameBits(a[n], g[n])) << n;
                ASSERT_TRUE(sameBits(fAuto->evaluate(leaf.point(n), h), g[n])) << n;
                differ += !sameBits(a[n], z[n]);
            }
            EXPECT_GT(differ, kLeafVoxels / 2) << noiseTypeName(c.type);
        }
        // At points the automatic bias is pbrt's 0; an explicit 0 stays 0 in grids too.
        for (int n = 0; n < kLeafVoxels; n += 37) {
            const glm::dvec3 q = leaf.point(n) * frequency;
            double atAuto = -1, atZero = -2;
            evaluate(automatic, q, footprint, zero, Precision::Double, &atAuto);
            evaluate(zeroBias, q, footprint, zero, Precision::Double, &atZero);
            EXPECT_TRUE(sameBits(atAuto, atZero)) << n;
            const FieldPtr exactZero = noiseField(zeroBias, frequency, {}, Precision::Double);
            EXPECT_TRUE(sameBits(exactZero->evaluate(leaf.point(n), h), atZero)) << n;
        }
    }
}

TEST(NoiseField, ExplicitOctaveBiasIsKept)
{
    NoiseSpec spec;
    spec.type = NoiseType::Turbulence;
    for (double bias : {0.0, -0.5, 1.5, 2.25}) {
        spec.fractal.octaveBias = bias;
        EXPECT_EQ(resolvedOctaveBias(spec, true), bias);
        EXPECT_EQ(resolvedOctaveBias(spec, false), bias);
        EXPECT_EQ(noiseField(spec, 4.0)->octavesUsed(1.0 / 64), octaveCount(1.0 / 16, 8, bias));
    }
    spec.fractal.octaveBias = std::numeric_limits<double>::infinity();
    EXPECT_THROW(validate(spec), ValueError);
    EXPECT_THROW(noiseField(spec, 4.0), ValueError);
}

TEST(NoiseField, SlopeBoundsHoldDenseSamplesAndAreTightOnSmallBoxes)
{
    // The Lipschitz bound of Perlin, FBm and turbulence over a box (kPerlinAxisSlope): every
    // value sampled 9³ in the box and at random points lies in it, still and animated, from a
    // fraction of a voxel to a few cells; small boxes get a bound well inside the range.
    int tightCases = 0;
    for (NoiseType type : {NoiseType::Perlin, NoiseType::FBm, NoiseType::Turbulence})
        for (double time : {0.0, 2.5})
            for (double frequency : {3.0, 40.0}) {
                NoiseSpec spec;
                spec.type = type;
                spec.fractal.omega = type == NoiseType::FBm ? 0.7 : 0.5;
                spec.fractal.time = time;
                spec.fractal.seed = 5;
                const FieldPtr f = noiseField(spec, frequency, glm::dvec3(0.37, -2.1, 8.9));
                std::mt19937 rng(11);
                std::uniform_real_distribution<double> u(-2.0, 3.0), unit(0.0, 1.0);
                double relative = 0;
                int boxes = 0;
                for (int trial = 0; trial < 200; ++trial) {
                    // Widths from 1/10 000 to 1/4 of a unit, log-uniform.
                    const double width = 0.25 * std::pow(2500.0, -unit(rng));
                    Box box;
                    for (int a = 0; a < 3; ++a) {
                        box.min[a] = u(rng);
                        box.max[a] = box.min[a] + width * (0.5 + unit(rng));
                    }
                    const double h = trial % 2 ? 1.0 / 512 : 1.0 / 64;
                    const Interval b = f->bound(box, h);
                    const Interval all = f->bound(Box{glm::dvec3(-1e6), glm::dvec3(1e6)}, h);
                    const auto check = [&](const glm::dvec3& p) {
                        const double v = f->evaluate(p, h);
                        ASSERT_GE(v, b.lo) << int(type) << " trial " << trial;
                        ASSERT_LE(v, b.hi) << int(type) << " trial " << trial;
                    };
                    for (int i = 0; i <= 8; ++i)
                        for (int j = 0; j <= 8; ++j)
                            for (int k = 0; k <= 8; ++k)
                                check(box.min + (box.max - box.min) * glm::dvec3(i, j, k) / 8.0);
                    for (int r = 0; r < 100; ++r)
                        check(box.min +
                              (box.max - box.min) * glm::dvec3(unit(rng), unit(rng), unit(rng)));
                    // Tightness where the box is small against the finest octave: the
                    // coarse grid's few octaves, a hundredth of a cell.
                    if (h == 1.0 / 64 && width * frequency < 0.01 && all.hi - all.lo > 1e-3) {
                        relative += (b.hi - b.lo) / (all.hi - all.lo);
                        ++boxes;
                    }
                }
                if (boxes == 0) continue;  // no octaves at this footprint: (nearly) a constant
                ++tightCases;
                std::printf(
                    "type %d, time %.1f, frequency %g: boxes under 1/100 cell (h 1/64) "
                    "get %.3f of the range\n",
                    int(type), time, frequency, relative / boxes);
                EXPECT_LT(relative / boxes, 0.5) << "type " << int(type);
            }
    EXPECT_EQ(tightCases, 8);  // all but FBm and turbulence at frequency 40, constants there
}

namespace {

/// f's bound over the box of half width `half` along axis (1e-7 across) around c must hold the
/// values at the box's two ends; returns how far they lie from the value at c.
double endsAgainstBound(const Field& f, const glm::dvec3& c, int axis, double half)
{
    glm::dvec3 extent(1e-7);
    extent[axis] = half;
    const Interval b = f.bound(Box{c - extent, c + extent}, 1.0 / 1024);
    double moved = 0;
    for (const double s : {-1.0, 1.0}) {
        glm::dvec3 end = c;
        end[axis] += s * half;
        const double v = f.evaluate(end, 1.0 / 1024);
        EXPECT_GE(v, b.lo) << "axis " << axis << " at " << c.x << ", " << c.y << ", " << c.z;
        EXPECT_LE(v, b.hi) << "axis " << axis << " at " << c.x << ", " << c.y << ", " << c.z;
        moved = std::max(moved, std::fabs(v - f.evaluate(c, 1.0 / 1024)));
    }
    return moved;
}

/// Perlin alone as a field: frequency 1, no offset.
FieldPtr perlinField()
{
    NoiseSpec spec;
    spec.type = NoiseType::Perlin;
    return noiseField(spec, 1.0, glm::dvec3(0.0));
}

/// fn(c, Perlin's value and gradient at c, in double) at 10⁵ points c drawn from [0, 64)³.
template <typename Fn>
void atRandomPoints(uint64_t seed, Fn&& fn)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 64.0);
    for (int i = 0; i < 100000; ++i) {
        const glm::dvec3 c(u(rng), u(rng), u(rng));
        fn(c, perlinWithGradient<double>(c));
    }
}

}  // namespace

TEST(NoiseField, PerlinBoxBoundsHoldWhereTheNoiseIsSteepest)
{
    // Thin boxes along the axis of the steepest slopes found at 10⁵ points (above 2.4): the
    // values at their ends move by up to about 2.7 times the half width, within the bound
    // (kPerlinAxisSlope·‖Δq‖₁ around the centre); a reach of half that would not hold.
    const FieldPtr f = perlinField();
    int steep = 0;
    double widest = 0;
    atRandomPoints(7, [&](const glm::dvec3& c, const auto& vg) {
        for (int a = 0; a < 3; ++a) {
            if (std::fabs(vg.gradient[a]) < 2.4) continue;
            ++steep;
            widest = std::max(widest, endsAgainstBound(*f, c, a, 0.004) / 0.004);
        }
    });
    std::printf("%d steep points: the ends of their boxes moved up to %.3f times the half width\n",
                steep, widest);
    EXPECT_GT(steep, 20);
    EXPECT_GT(widest, 0.5 * kPerlinAxisSlope);
}

TEST(NoiseField, PerlinBoxBoundsHoldWhereTheNoiseCurvesMost)
{
    // Second derivatives by central differences of the analytic gradient at 10⁵ points stay
    // within the proven curvatures; and thin boxes along an axis where the slope is nearly 0 and
    // the curvature large (there Taylor's remainder is the whole bound) hold their ends, which
    // move by more than a quarter of the remainder would allow.
    const FieldPtr f = perlinField();
    constexpr double e = 1e-5, half = 0.05;
    double most[2] = {0, 0}, deepest = 0;
    int flat = 0;
    atRandomPoints(9, [&](const glm::dvec3& c, const auto& vg) {
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 step(0.0);
            step[a] = e;
            const glm::dvec3 d = (perlinWithGradient<double>(c + step).gradient -
                                  perlinWithGradient<double>(c - step).gradient) /
                                 (2 * e);
            for (int b = 0; b < 3; ++b)
                most[a == b ? 0 : 1] = std::max(most[a == b ? 0 : 1], std::fabs(d[b]));
            if (!(std::fabs(vg.gradient[a]) < 0.05 && std::fabs(d[a]) > 6.0)) continue;
            ++flat;
            deepest = std::max(deepest, endsAgainstBound(*f, c, a, half) / (half * half));
        }
    });
    std::printf(
        "largest |d2N/dxa2| %.3f, |d2N/dxadxb| %.3f (proven %.1f, %.1f); %d flat, curved "
        "points: their ends moved up to %.3f times the half width squared\n",
        most[0], most[1], kPerlinAxisCurvature, kPerlinCrossCurvature, flat, deepest);
    EXPECT_LE(most[0], kPerlinAxisCurvature);
    EXPECT_LE(most[1], kPerlinCrossCurvature);
    EXPECT_GT(flat, 20);
    EXPECT_GT(deepest, 0.25 * 0.5 * kPerlinAxisCurvature);
}

TEST(NoiseField, LeafBoundsHoldAtHugeCoordinates)
{
    // Far from the origin the kernel's coordinates are rounded (p·frequency + offset, then
    // shift and λ) by more than a leaf's voxel spacing: the bound's extents grow by that. Two
    // leaves a review found outside the tight bounds, then leaves at offsets 1e6 to 1e12 for
    // each fractal, still and animated, against evaluateLeaf.
    const auto leafHolds = [](const NoiseSpec& spec, double frequency, const glm::dvec3& offset,
                              double h, const glm::dvec3& origin) {
        const FieldPtr f = noiseField(spec, frequency, offset);
        const Interval b = f->bound(Box{origin, origin + 7.0 * h}, h);
        double out[kLeafVoxels];
        f->evaluateLeaf(LeafPoints{origin, h, nullptr}, out);
        int outside = 0;
        for (const double v : out) outside += v < b.lo || v > b.hi;
        return outside;
    };
    NoiseSpec perlin;
    perlin.type = NoiseType::Perlin;
    perlin.fractal.seed = 737285352;
    EXPECT_EQ(leafHolds(perlin, 1.0258961730169198,
                        {1000000000000.074, 1000000000000.6147, 1000000000000.0187}, 1.0 / 4096,
                        {0.1282958984375, 0.1798095703125, 0.1903076171875}),
              0);
    NoiseSpec turbulence;
    turbulence.type = NoiseType::Turbulence;
    turbulence.fractal.omega = 0.91921542215178098;
    turbulence.fractal.maxOctaves = 22;
    turbulence.fractal.seed = 1135413540;
    EXPECT_EQ(leafHolds(turbulence, 1.5449571717193231e-05,
                        {1000000000.0035605, 1000000000.6422212, 1000000000.4125187}, 1.0 / 4096,
                        {-0.1007080078125, 0.0823974609375, -0.0201416015625}),
              0);
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int leaves = 0, outside = 0;
    for (NoiseType type : {NoiseType::Perlin, NoiseType::FBm, NoiseType::Turbulence})
        for (const double far : {1e6, 1e9, 1e12})
            for (int i = 0; i < 60; ++i) {
                NoiseSpec spec;
                spec.type = type;
                spec.fractal.omega = 0.3 + 0.65 * unit(rng);
                spec.fractal.maxOctaves = 1 + int(30 * unit(rng));
                spec.fractal.seed = uint32_t(rng());
                spec.fractal.time = i % 3 == 0 ? 10 * unit(rng) : 0.0;
                const double frequency = std::pow(10.0, -5 + 6 * unit(rng));
                const glm::dvec3 offset =
                    far * glm::dvec3(1 + unit(rng), 1 + unit(rng), 1 + unit(rng));
                const double h = std::pow(2.0, -4 - int(9 * unit(rng)));
                outside += leafHolds(spec, frequency, offset, h,
                                     glm::dvec3(unit(rng), unit(rng), unit(rng)) - 0.5);
                ++leaves;
            }
    std::printf("%d leaves at offsets 1e6 to 1e12: %d voxels outside their bounds\n", leaves,
                outside);
    EXPECT_EQ(outside, 0);
}

TEST(NoiseField, PerlinSlopeStaysBelowTheProvenAxisBound)
{
    // kPerlinAxisSlope against the analytic gradient at 10⁶ points: the proof's constant holds,
    // and it is within a factor 2.5 of the steepest slope found (so a looser constant would show).
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 256.0);
    double steepest = 0;
    for (int i = 0; i < 1000000; ++i) {
        const auto vg = perlinWithGradient<double>(glm::dvec3(u(rng), u(rng), u(rng)));
        for (int a = 0; a < 3; ++a) steepest = std::max(steepest, std::fabs(vg.gradient[a]));
    }
    std::printf("steepest |dN/dx_a| over 10^6 points: %.4f (proven bound %.3f)\n", steepest,
                kPerlinAxisSlope);
    EXPECT_LE(steepest, kPerlinAxisSlope);
    EXPECT_GT(steepest, kPerlinAxisSlope / 2.5);
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A closed interval, for the proof below (round-to-nearest ends: each operation errs by far
/// less than the margin the proof keeps).
struct Span {
    double lo, hi;
};
Span operator+(Span a, Span b)
{
    return {a.lo + b.lo, a.hi + b.hi};
}
Span operator-(Span a)
{
    return {-a.hi, -a.lo};
}
Span operator*(Span a, Span b)
{
    const double p = a.lo * b.lo, q = a.lo * b.hi, r = a.hi * b.lo, s = a.hi * b.hi;
    return {std::min(std::min(p, q), std::min(r, s)), std::max(std::max(p, q), std::max(r, s))};
}

/// An upper bound of |∂^k N| (k[a] derivatives along axis a, at most two in all) over the
/// sub-cube [lo, lo + side]³ of a lattice cell, for any gradients at its eight corners. In a
/// cell N = Σ_c W_c·(g_c·d_c), W_c = w_x·w_y·w_z with w = 1 − fade(u) or fade(u), d_c = p − c,
/// so ∂^k N = Σ_c T_c(g_c): T_c(g) = Π_a w_a^(k_a)·(g·d_c) + Σ_a k_a·w_a^(k_a − 1)·Π_{b≠a}
/// w_b^(k_b)·g_a (g·d is linear). The corners' gradients are hashed independently, so the
/// steepest sum takes each corner's extreme T_c: Σ_c max_g T_c(g) and −Σ_c min_g T_c(g),
/// enclosed here by interval arithmetic over the sub-cube (fade rises on [0, 1]; fade′ =
/// 30t²(1 − t)² rises to 15/8 at 1/2 and falls; fade″ = 60t(1 − t)(1 − 2t) has its extremes at
/// (3 ± √3)/6).
double derivativeOverCube(const double lo[3], double side, const int k[3],
                          const std::vector<glm::ivec3>& gradients)
{
    const auto f0 = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
    const auto f1 = [](double t) { return 30 * t * t * (1 - t) * (1 - t); };
    const auto f2 = [](double t) { return 60 * t * (1 - t) * (1 - 2 * t); };
    // w[a][side][m]: the m-th derivative of axis a's weight for the corner on that side.
    Span w[3][2][3];
    for (int a = 0; a < 3; ++a) {
        const double s0 = lo[a], s1 = lo[a] + side;
        const Span d0{f0(s0), f0(s1)};
        const Span d1 = s1 <= 0.5   ? Span{f1(s0), f1(s1)}
                        : s0 >= 0.5 ? Span{f1(s1), f1(s0)}
                                    : Span{std::min(f1(s0), f1(s1)), 15.0 / 8};
        Span d2{std::min(f2(s0), f2(s1)), std::max(f2(s0), f2(s1))};
        for (const double e : {(3 - std::sqrt(3.0)) / 6, (3 + std::sqrt(3.0)) / 6})
            if (e > s0 && e < s1) d2 = {std::min(d2.lo, f2(e)), std::max(d2.hi, f2(e))};
        w[a][1][0] = d0, w[a][1][1] = d1, w[a][1][2] = d2;
        w[a][0][0] = {1 - d0.hi, 1 - d0.lo}, w[a][0][1] = -d1, w[a][0][2] = -d2;
    }
    double most = 0, least = 0;
    for (int c = 0; c < 8; ++c) {
        const int corner[3] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
        Span d[3], all{1, 1}, lowered[3] = {{1, 1}, {1, 1}, {1, 1}};
        for (int a = 0; a < 3; ++a) {
            d[a] = {lo[a] - corner[a], lo[a] + side - corner[a]};
            all = all * w[a][corner[a]][k[a]];
            // Π with axis a's derivative one lower (only where k[a] ≥ 1).
            for (int b = 0; b < 3; ++b)
                lowered[b] = lowered[b] * w[a][corner[a]][a == b ? std::max(k[a] - 1, 0) : k[a]];
        }
        double hi = -kInfinity, low = kInfinity;
        for (const glm::ivec3& g : gradients) {
            Span dot{0, 0};
            for (int a = 0; a < 3; ++a)
                if (g[a] != 0) dot = dot + (g[a] > 0 ? d[a] : -d[a]);
            Span t = all * dot;
            for (int a = 0; a < 3; ++a)
                if (k[a] > 0 && g[a] != 0) {
                    const Span term = Span{double(k[a]), double(k[a])} * lowered[a];
                    t = t + (g[a] > 0 ? term : -term);
                }
            hi = std::max(hi, t.hi);
            low = std::min(low, t.lo);
        }
        most += hi;
        least += low;
    }
    return std::max(most, -least);
}

}  // namespace

TEST(NoiseField, PerlinDerivativeBoundsAreProvedByIntervalsOverTheCell)
{
    // The proof of kPerlinAxisSlope, kPerlinAxisCurvature and kPerlinCrossCurvature: pbrt's
    // sixteen gradient cases (twelve edge directions, two components ±1), then branch and bound
    // over the cell [0, 1]³ for each derivative: a sub-cube whose enclosure stays below the
    // constant (with 1e-9 to spare for the enclosure's own rounding) is done, any other is split
    // in eight, down to 1/2^12.
    std::vector<glm::ivec3> gradients;
    for (int h = 0; h < 16; ++h) {
        glm::ivec3 g(0);
        const int u = h < 8 || h == 12 || h == 13 ? 0 : 1;
        const int v = h < 4 || h == 12 || h == 13 ? 1 : 2;
        g[u] += (h & 1) ? -1 : 1;
        g[v] += (h & 2) ? -1 : 1;
        ASSERT_EQ(std::abs(g.x) + std::abs(g.y) + std::abs(g.z), 2) << h;
        ASSERT_NE(u, v) << h;
        gradients.push_back(g);
    }
    // Every one of the twelve edge directions occurs (the four repeated cases add none).
    std::vector<glm::ivec3> distinct;
    for (const glm::ivec3& g : gradients)
        if (std::find(distinct.begin(), distinct.end(), g) == distinct.end()) distinct.push_back(g);
    ASSERT_EQ(distinct.size(), 12u);
    struct Case {
        int k[3];
        double bound;
        const char* name;
    };
    const Case cases[] = {{{1, 0, 0}, kPerlinAxisSlope, "dN/dx"},
                          {{0, 1, 0}, kPerlinAxisSlope, "dN/dy"},
                          {{0, 0, 1}, kPerlinAxisSlope, "dN/dz"},
                          {{2, 0, 0}, kPerlinAxisCurvature, "d2N/dx2"},
                          {{0, 2, 0}, kPerlinAxisCurvature, "d2N/dy2"},
                          {{0, 0, 2}, kPerlinAxisCurvature, "d2N/dz2"},
                          {{1, 1, 0}, kPerlinCrossCurvature, "d2N/dxdy"},
                          {{1, 0, 1}, kPerlinCrossCurvature, "d2N/dxdz"},
                          {{0, 1, 1}, kPerlinCrossCurvature, "d2N/dydz"}};
    for (const Case& c : cases) {
        struct Cube {
            double lo[3];
            double side;
        };
        std::vector<Cube> todo;
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k) todo.push_back({{i / 8.0, j / 8.0, k / 8.0}, 1 / 8.0});
        size_t cubes = 0;
        double steepestCentre = 0;
        while (!todo.empty()) {
            const Cube q = todo.back();
            todo.pop_back();
            ++cubes;
            const double bound = derivativeOverCube(q.lo, q.side, c.k, gradients);
            if (bound + 1e-9 <= c.bound) continue;
            ASSERT_GT(q.side, 0x1p-12)
                << c.name << ": the bound " << bound << " is not below " << c.bound << " at ("
                << q.lo[0] << ", " << q.lo[1] << ", " << q.lo[2] << ")";
            const double centre[3] = {q.lo[0] + q.side / 2, q.lo[1] + q.side / 2,
                                      q.lo[2] + q.side / 2};
            steepestCentre =
                std::max(steepestCentre, derivativeOverCube(centre, 0.0, c.k, gradients));
            const double h = q.side / 2;
            for (int n = 0; n < 8; ++n)
                todo.push_back(
                    {{q.lo[0] + (n & 1) * h, q.lo[1] + ((n >> 1) & 1) * h, q.lo[2] + (n >> 2) * h},
                     h});
        }
        std::printf(
            "|%s| <= %.3f proved over %zu sub-cubes (the most at a split cube's centre "
            "%.4f)\n",
            c.name, c.bound, cubes, steepestCentre);
    }
}
