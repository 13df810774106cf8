// Masked leaf evaluation (Field::evaluateLeafMasked): the voxels of the mask hold the bits the
// point API gives, whatever the mask (empty, one voxel, scattered, whole rows, all), for the
// Worley search itself, the fields built on it, the per-leaf cache and the cloud; and a mask never
// lets a cache serve voxels it did not compute.

#include "IsaUtil.h"

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/scene/Scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace vdbnoise;

namespace {

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Masks of every kind: none, one voxel, scattered voxels at several densities, whole rows of 8,
/// one z slab, a corner block, a diagonal sheet, and all.
std::vector<LeafMask> masks(uint32_t seed)
{
    std::mt19937 rng(seed);
    std::vector<LeafMask> out(1);  // empty
    LeafMask one;
    one.set(int(rng() % kLeafVoxels));
    out.push_back(one);
    for (double p : {0.02, 0.2, 0.7}) {
        LeafMask m;
        std::bernoulli_distribution keep(p);
        for (int n = 0; n < kLeafVoxels; ++n)
            if (keep(rng)) m.set(n);
        out.push_back(m);
    }
    LeafMask rows, slab;
    for (int r = 0; r < 64; ++r)
        if (rng() % 3 == 0)
            for (int t = 0; t < 8; ++t) rows.set(8 * r + t);
    for (int n = 0; n < kLeafVoxels; ++n)
        if ((n & 7) == 5) slab.set(n);
    out.push_back(rows);
    out.push_back(slab);
    // A corner block and a thin diagonal sheet (a boundary's voxels): the search's box spans
    // only their cubes, smaller than the leaf's on every axis or on none.
    LeafMask corner, sheet;
    for (int n = 0; n < kLeafVoxels; ++n) {
        const int i = n >> 6, j = (n >> 3) & 7, k = n & 7;
        if (i >= 5 && j < 2 && k >= 6) corner.set(n);
        if (i + j + k == 10 || i + j + k == 11) sheet.set(n);
    }
    out.push_back(corner);
    out.push_back(sheet);
    out.push_back(LeafMask::all());
    return out;
}

/// Whether some value of the leaf is neither 0 nor 1 (past a cloud's or a clamp's saturation).
bool hasPartial(const Field& f, const LeafPoints& leaf)
{
    double out[kLeafVoxels];
    f.evaluateLeaf(leaf, out);
    for (const double v : out)
        if (v != 0.0 && v != 1.0) return true;
    return false;
}

/// Every voxel of every mask equals the point API, over leaves at several voxel sizes that hold
/// values other than 0 and 1 (a cloud's surface).
void expectMaskedEqualsPoints(const Field& f, const char* name, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.05, 0.85);
    size_t compared = 0, leaves = 0;
    for (double h : {1.0 / 512, 1.0 / 128, 1.0 / 32}) {
        for (int l = 0, tries = 0; l < 6 && tries < 4000; ++tries) {
            const LeafPoints leaf{glm::dvec3(u(rng), u(rng), u(rng)), h};
            if (!hasPartial(f, leaf)) continue;
            ++l;
            ++leaves;
            for (const LeafMask& mask : masks(seed + uint32_t(tries))) {
                double out[kLeafVoxels];
                f.evaluateLeafMasked(leaf, mask, out);
                for (int n = 0; n < kLeafVoxels; ++n) {
                    if (!mask.test(n)) continue;
                    ++compared;
                    ASSERT_TRUE(sameBits(out[n], f.evaluate(leaf.point(n), h)))
                        << name << " h " << h << " leaf " << l << " voxel " << n;
                }
            }
        }
    }
    std::printf("%s: %zu masked voxels of %zu leaves equal to the point API\n", name, compared,
                leaves);
    EXPECT_EQ(leaves, 18u) << name << ": too few leaves with values other than 0 and 1";
}

/// The masked voxels of dist (k orders) against worleyNearest, bit for bit; the number compared.
size_t compareMasked(const double (&q)[3][kLeafDim], int k, WorleyMetric metric,
                     const WorleyPointProcess& process, const LeafMask& mask,
                     const std::vector<double>& dist)
{
    size_t compared = 0;
    for (int n = 0; n < kLeafVoxels; ++n) {
        bool rowWanted = false;
        for (int t = n & ~7; t < (n & ~7) + 8; ++t) rowWanted = rowWanted || mask.test(t);
        if (!rowWanted) {
            // A row of 8 with no voxel in the mask is skipped and left infinite.
            for (int m = 0; m < k; ++m, ++compared) {
                if (dist[size_t(m * kLeafVoxels + n)] != std::numeric_limits<double>::infinity()) {
                    ADD_FAILURE() << "voxel " << n << " of a row not wanted, order " << m;
                    return compared;
                }
            }
            continue;
        }
        if (!mask.test(n)) continue;
        const WorleyResult r = worleyNearest(
            glm::dvec3(q[0][n >> 6], q[1][(n >> 3) & 7], q[2][n & 7]), k, metric, process);
        for (int m = 0; m < k; ++m, ++compared) {
            if (!sameBits(dist[size_t(m * kLeafVoxels + n)], r.distance[m])) {
                ADD_FAILURE() << "voxel " << n << " order " << m;
                return compared;
            }
        }
    }
    return compared;
}

}  // namespace

TEST(MaskedLeaves, WorleySearchOverAMaskIsTheExactPointSearch)
{
    // Every instruction set: rows go in pairs where both are wanted, alone where one is.
    test::IsaGuard guard;
    size_t compared = 0;
    for (double density : {0.05, 1.0, 8.0}) {
        const WorleyPointProcess process(density, 5);
        for (WorleyMetric metric :
             {WorleyMetric::Euclidean, WorleyMetric::Manhattan, WorleyMetric::Chebyshev}) {
            for (double cubesPerVoxel : {0.05, 0.7, 2.5}) {  // 2.5: the per-voxel fallback
                for (int k = 1; k <= 4; k += 3) {
                    double q[3][kLeafDim];
                    for (int a = 0; a < 3; ++a)
                        for (int t = 0; t < kLeafDim; ++t)
                            q[a][t] = (0.3 * a - 7.1 + t) * cubesPerVoxel;
                    for (const LeafMask& mask : masks(uint32_t(k * 7 + int(density)))) {
                        std::vector<double> dist(size_t(k) * kLeafVoxels);
                        for (detail::KernelIsa isa : test::supportedIsas()) {
                            detail::setKernelIsa(isa);
                            // What an instruction set leaves unwritten shows (NaN).
                            std::fill(dist.begin(), dist.end(),
                                      std::numeric_limits<double>::quiet_NaN());
                            detail::worleyLeafNearest(q[0], q[1], q[2], k, metric, process,
                                                      dist.data(), mask.words);
                            compared += compareMasked(q, k, metric, process, mask, dist);
                            ASSERT_FALSE(HasFailure())
                                << detail::kernelIsaName(isa) << " density " << density
                                << " metric " << int(metric) << " cubes/voxel " << cubesPerVoxel
                                << " k " << k;
                        }
                    }
                }
            }
        }
    }
    std::printf("%zu masked distances equal to worleyNearest, bit for bit\n", compared);
}

TEST(MaskedLeaves, AMaskOverPlanesFarApartIsTheExactPointSearch)
{
    // Planes from −9e18 to 9e18 cubes (the search's coordinate limit): the masked voxels' own
    // planes are near each other, the leaf's are not; whatever the search does with the others
    // (no integer overflow under UBSan), the masked voxels get the point search's distances.
    const WorleyPointProcess process(1.0, 5);
    double q[3][kLeafDim];
    for (int a = 0; a < 3; ++a)
        for (int t = 0; t < kLeafDim; ++t) q[a][t] = t < 6 ? 0.3 * t + a : -9e18 + 2.5e18 * t;
    LeafMask near;
    for (int n = 0; n < kLeafVoxels; ++n)
        if ((n >> 6) < 6 && ((n >> 3) & 7) < 6 && (n & 7) < 6 && n % 5 == 0) near.set(n);
    for (const LeafMask& mask : {near, LeafMask::all()}) {
        std::vector<double> dist(kLeafVoxels);
        detail::worleyLeafNearest(q[0], q[1], q[2], 1, WorleyMetric::Euclidean, process,
                                  dist.data(), mask.words);
        EXPECT_GT(compareMasked(q, 1, WorleyMetric::Euclidean, process, mask, dist), 0u);
    }
}

TEST(MaskedLeaves, FieldsOverAMaskEqualThePointApi)
{
    WorleyParams f2;
    f2.feature = WorleyFeature::F2MinusF1;
    const FieldPtr worley = worleyField(f2, 9.0, glm::dvec3(0.3));
    const FieldPtr fbm =
        worleyFbmField(WorleyParams{}, FractalParams{0.5, 4, 1.5, 2, Compat::Default}, 5.0);
    const FieldPtr cached = cachedField(fbm);
    // The erosion's shape: one cached detail read twice, clamped and remapped.
    const FieldPtr mixed = clampField(
        addField(cached, mulField(affineField(cached, -2.0, 1.0), coordinateField(2))), 0.0, 1.0);
    const FieldPtr eroded = erodeField(
        clampField(affineField(sphereDistanceField(glm::dvec3(0.5), 0.3), -20.0, 0.0), 0.0, 1.0),
        clampField(mulField(mixed, constantField(0.4)), 0.0, 0.999));
    CloudParams animated;
    animated.fractal.time = 0.4;
    animated.wind = glm::dvec3(0.5, 0.0, 0.2);
    expectMaskedEqualsPoints(*worley, "Worley F2-F1", 1);
    expectMaskedEqualsPoints(*fbm, "Worley FBm", 2);
    expectMaskedEqualsPoints(*mixed, "cached detail mix", 3);
    expectMaskedEqualsPoints(*eroded, "erosion", 4);
    expectMaskedEqualsPoints(*makeCloudField(CloudParams{}), "default cloud", 5);
    expectMaskedEqualsPoints(*makeCloudField(animated), "animated cloud", 6);
}

TEST(MaskedLeaves, ACacheFilledOverAMaskServesNoOtherVoxel)
{
    const FieldPtr cached = cachedField(
        worleyFbmField(WorleyParams{}, FractalParams{0.5, 3, 1.5, 0, Compat::Default}, 12.0));
    const LeafPoints leaf{glm::dvec3(0.25, 0.5, 0.125), 1.0 / 128};
    LeafMask half;  // every other row of 8: the search skips the others
    for (int n = 0; n < kLeafVoxels; ++n)
        if (((n >> 3) & 1) == 0) half.set(n);
    double a[kLeafVoxels], b[kLeafVoxels];
    cached->evaluateLeafMasked(leaf, half, a);  // fills the slot for half the rows only
    cached->evaluateLeafMasked(leaf, half, b);  // served from the slot
    cached->evaluateLeaf(leaf, a);              // needs every voxel: evaluated again
    for (int n = 0; n < kLeafVoxels; ++n) {
        const double want = cached->evaluate(leaf.point(n), leaf.voxelSize);
        ASSERT_TRUE(sameBits(a[n], want)) << n;
        if (half.test(n)) {
            ASSERT_TRUE(sameBits(b[n], want)) << n;
        }
    }
}
