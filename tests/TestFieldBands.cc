// Field::evaluateLeafWithin: per-voxel bands carried down a field, against evaluateLeaf. Inside
// its band a value keeps evaluateLeaf's bits; outside it comes back on the same side; on every
// instruction set alike; and the Worley FBm of a cloud's billows does stop searching voxels.

#include "IsaUtil.h"

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/scene/Scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace vdbnoise;
using test::IsaGuard;
using test::supportedIsas;

namespace {

constexpr int kVoxels = 512;
constexpr double kInf = std::numeric_limits<double>::infinity();

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Named {
    std::string name;
    FieldPtr field;
    /// Whether settled values show in the output: a clamp maps them to its ends, which are the
    /// exact values there too, and a Perlin FBm or an infinite sum settles nothing.
    bool shows = true;
};

/// The cloud's own chain and the nodes that carry a band, each alone.
std::vector<Named> bandFields()
{
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    const FractalParams billows{0.65, 5, kGridOctaveBias, 0, Compat::Default};
    const FieldPtr worley = worleyFbmField(WorleyParams{}, billows, 3.0);
    const FieldPtr perlin = noiseField(fbm, 3.0);
    const FieldPtr z = coordinateField(2);
    const FieldPtr weight = clampField(affineField(z, 2.0, 0.25), 0.0, 1.0);  // [0, 1]
    const FieldPtr distance =
        addField(addField(sphereDistanceField(glm::dvec3(0.5), 0.3),
                          mulField(affineField(worley, -0.24, 0.084), weight)),
                 affineField(perlin, 0.03, 0.0));
    CloudParams animated;
    animated.fractal.time = 0.7;
    animated.wind = glm::dvec3(1.0, 0.0, 0.5);
    return {
        {"worley fbm", worley},
        {"decreasing affine of worley fbm", affineField(worley, -3.0, 1.0)},
        {"worley fbm times a weight", mulField(worley, weight)},
        {"worley fbm times a signed field", mulField(worley, affineField(z, 4.0, -2.0))},
        {"displaced distance", distance},
        {"max of distance and a plane", maxField(distance, affineField(z, -1.0, 0.3))},
        {"min of worley fbm and perlin fbm", minField(worley, perlin)},
        {"clamped inside", clampField(affineField(distance, -1.0 / 0.006, 0.0), 0.0, 1.0), false},
        {"perlin fbm (the default path)", perlin, false},
        {"sum with an infinite operand", addField(worley, constantField(kInf)), false},
        {"default cloud", makeCloudField(CloudParams{}), false},
        {"animated cloud", makeCloudField(animated), false},
    };
}

/// Bands around the exact values a: a random mix of values inside, below and above their band,
/// one-sided and whole-line bands, and ends that are not numbers.
LeafBand randomBand(const double* a, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int kind = int(u(rng) * 4);
    const double spread = std::pow(10.0, -3.0 * u(rng));
    LeafBand band;
    for (int v = 0; v < kVoxels; ++v) {
        const double centre = (std::isfinite(a[v]) ? a[v] : 0.0) + spread * (u(rng) - 0.5) * 4.0;
        const double width = spread * u(rng);
        band.lo[v] = centre - width;
        band.hi[v] = centre + width;
        if (kind == 1) band.hi[v] = kInf;
        if (kind == 2) band.lo[v] = -kInf;
        if (kind == 3 && u(rng) < 0.05) (u(rng) < 0.5 ? band.lo[v] : band.hi[v]) = std::nan("");
    }
    return band;
}

/// Whether out keeps the band's contract against the exact values a (a message when not).
std::string checkBand(const double* a, const double* out, const LeafBand& band, int& settled)
{
    for (int v = 0; v < kVoxels; ++v) {
        const double lo = band.lo[v], hi = band.hi[v];
        const bool below = a[v] <= lo, above = a[v] >= hi;
        if (!below && !above) {
            if (!sameBits(a[v], out[v])) return "voxel " + std::to_string(v) + " inside changed";
        } else if (below && !(out[v] <= lo)) {
            return "voxel " + std::to_string(v) + " below came back above its low end";
        } else if (above && !below && !(out[v] >= hi)) {
            return "voxel " + std::to_string(v) + " above came back below its high end";
        }
        settled += !sameBits(a[v], out[v]);
    }
    return {};
}

}  // namespace

TEST(FieldBands, EveryNodeKeepsTheBandAndTheSideOfEveryOtherValue)
{
    IsaGuard guard;
    const std::vector<Named> fields = bandFields();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const Named& f : fields) {
        std::mt19937_64 rng(7);
        int settled = 0;
        for (int l = 0; l < 60; ++l) {
            const double h = l % 2 ? 1.0 / 384 : 1.0 / 96;
            const LeafPoints leaf{glm::dvec3(u(rng), u(rng), u(rng)) * 0.9 + 0.05, h};
            double a[kVoxels];
            f.field->evaluateLeaf(leaf, a);
            const LeafBand band = randomBand(a, rng);
            std::vector<double> first;
            for (const detail::KernelIsa isa : supportedIsas()) {
                detail::setKernelIsa(isa);
                double out[kVoxels];
                f.field->evaluateLeafWithin(leaf, band, out);
                const std::string error = checkBand(a, out, band, settled);
                ASSERT_TRUE(error.empty()) << f.name << ", leaf " << l << ": " << error;
                // Every instruction set returns the same values, settled ones included.
                if (first.empty()) {
                    first.assign(out, out + kVoxels);
                } else {
                    for (int v = 0; v < kVoxels; ++v) {
                        ASSERT_TRUE(sameBits(first[size_t(v)], out[v])) << f.name << " " << v;
                    }
                }
            }
        }
        std::printf("%-36s %7d voxel values settled outside their band\n", f.name.c_str(), settled);
        if (f.shows) {
            EXPECT_GT(settled, 0) << f.name;
        }
    }
}

TEST(FieldBands, TheWholeLineIsEvaluateLeafBitForBit)
{
    const LeafBand everything = LeafBand::uniform(-kInf, kInf);
    for (const Named& f : bandFields()) {
        for (int l = 0; l < 20; ++l) {
            const LeafPoints leaf{glm::dvec3(0.1 + 0.04 * l, 0.5, 0.3 + 0.02 * l), 1.0 / 256};
            double a[kVoxels], b[kVoxels];
            f.field->evaluateLeaf(leaf, a);
            f.field->evaluateLeafWithin(leaf, everything, b);
            for (int v = 0; v < kVoxels; ++v) {
                ASSERT_TRUE(sameBits(a[v], b[v])) << f.name << " " << v;
            }
        }
    }
}

TEST(FieldBands, WorleyFbmStopsSearchingWhereTheRestCannotReachTheBand)
{
    // Bands as thin as a cloud's boundary, in the middle of the billows' range and near its ends:
    // the voxels whose first octaves already put them far from it are settled, the octaves after
    // are not searched for them, and their values end beyond the band; those near it stay exact.
    // At the coarse voxel the last octaves are the mean (the count is clamped), which a settled
    // voxel's value still adds.
    const FractalParams billows{0.65, 5, kGridOctaveBias, 0, Compat::Default};
    const FieldPtr worley = worleyFbmField(WorleyParams{}, billows, 3.0);
    for (const double h : {1.0 / 384, 1.0 / 16}) {
        for (const double lo : {0.2, 0.5, 0.75}) {
            int settled = 0, exactInside = 0;
            const LeafBand band = LeafBand::uniform(lo, lo + 0.02);
            for (int l = 0; l < 100; ++l) {
                const LeafPoints leaf{glm::dvec3(0.013 * l, 0.3, 0.7 - 0.005 * l), h};
                double a[kVoxels], b[kVoxels];
                worley->evaluateLeaf(leaf, a);
                worley->evaluateLeafWithin(leaf, band, b);
                const std::string error = checkBand(a, b, band, settled);
                ASSERT_TRUE(error.empty())
                    << "h " << h << " lo " << lo << " leaf " << l << ": " << error;
                for (int v = 0; v < kVoxels; ++v) exactInside += a[v] > lo && a[v] < lo + 0.02;
            }
            std::printf("voxel %.4f, band (%.2f, %.2f): %d voxels settled, %d inside exact\n", h,
                        lo, lo + 0.02, settled, exactInside);
            EXPECT_GT(settled, h < 0.01 ? 100 * kVoxels / 4 : 1000);
        }
    }
}
