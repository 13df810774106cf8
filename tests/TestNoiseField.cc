// noiseField does what it says: Worley through it is worleyField's leaf-coherent search (worley()
// at every voxel, bit for bit).

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <typeinfo>

using namespace vdbnoise;

namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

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
