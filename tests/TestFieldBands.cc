// Field::evaluateLeafWithin: per-voxel bands carried down a field, against evaluateLeaf. Inside
// its band a value keeps evaluateLeaf's bits; outside it comes back on the same side; on every
// instruction set alike; and the Worley FBm of a cloud's billows does stop searching voxels.

#include "IsaUtil.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/scene/Scene.h"

#include <gtest/gtest.h>

#include <algorithm>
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

/// usesBands: the nodes that make more of a band than one threshold say so, up the chain, and
/// a clamp over an input that does not takes the threshold path (a band of one value at every
/// voxel built for nothing cost a dense thresholded field a sixth of its sampling), keeping
/// every value above the threshold exact and the others at or below it.
TEST(FieldBands, NodesSayWhetherTheyUseBandsAndAClampOverOneThatDoesNotKeepsTheThreshold)
{
    const std::vector<Named> fields = bandFields();
    const auto uses = [&](const std::string& name) {
        for (const Named& f : fields)
            if (f.name == name) return f.field->usesBands();
        ADD_FAILURE() << "no field " << name;
        return false;
    };
    EXPECT_TRUE(uses("worley fbm"));
    EXPECT_TRUE(uses("decreasing affine of worley fbm"));
    EXPECT_TRUE(uses("worley fbm times a weight"));
    EXPECT_TRUE(uses("displaced distance"));
    EXPECT_TRUE(uses("max of distance and a plane"));
    EXPECT_TRUE(uses("min of worley fbm and perlin fbm"));
    EXPECT_TRUE(uses("clamped inside"));
    EXPECT_TRUE(uses("sum with an infinite operand"));
    EXPECT_FALSE(uses("perlin fbm (the default path)"));
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    const FieldPtr perlin = noiseField(fbm, 4.0);
    EXPECT_FALSE(affineField(perlin, 0.8, 0.5)->usesBands());
    EXPECT_FALSE(minField(perlin, affineField(perlin, -1.0, 0.0))->usesBands());
    EXPECT_FALSE(clampField(affineField(coordinateField(0), 2.0, 0.0), 0.0, 1.0)->usesBands());
    // `field --noise fbm --low 0.25 --high 0.8`: clamp(affine(FBm)); and a map steep enough that
    // the clamp's upper end is reached.
    size_t exact = 0, clamped = 0;
    for (const FieldPtr& density :
         {clampField(affineField(perlin, 1.0 / 0.55, -0.25 / 0.55), 0.0, 1.0),
          clampField(affineField(perlin, 4.0, 0.5), 0.0, 1.0)}) {
        ASSERT_FALSE(density->usesBands());
        for (const double threshold : {1e-4, 0.1, 0.5, 0.95}) {
            for (int l = 0; l < 24; ++l) {
                const LeafPoints leaf{glm::dvec3(0.03 * l, 0.5 - 0.02 * l, 0.2 + 0.01 * l),
                                      1.0 / 128};
                double a[kVoxels], b[kVoxels];
                density->evaluateLeaf(leaf, a);
                density->evaluateLeafAbove(leaf, threshold, b);
                for (int v = 0; v < kVoxels; ++v) {
                    if (a[v] > threshold) {
                        ASSERT_TRUE(sameBits(a[v], b[v])) << threshold << " " << l << " " << v;
                        ++exact;
                        clamped += a[v] == 1.0;
                    } else {
                        ASSERT_LE(b[v], threshold) << threshold << " " << l << " " << v;
                    }
                }
            }
        }
    }
    EXPECT_GT(exact, 1000u);
    EXPECT_GT(clamped, 100u);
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

namespace {

/// An input that returns values set by hand, and for a band the extremes its contract allows:
/// a settled value as exactly its end, as ±inf, or far past its end (mode 0, 1, 2).
class HandField final : public Field {
public:
    explicit HandField(double cost) : mCost(cost) {}
    double values[kVoxels] = {};
    int mode = 0;
    double evaluate(const glm::dvec3&, double) const override { return 0.0; }
    void evaluateLeaf(const LeafPoints&, double* out) const override
    {
        std::memcpy(out, values, sizeof values);
    }
    void evaluateLeafWithin(const LeafPoints&, const LeafBand& b, double* out) const override
    {
        for (int n = 0; n < kVoxels; ++n) {
            const double x = values[n], lo = b.lo[n], hi = b.hi[n];
            if (x <= lo) {
                out[n] = mode == 1 ? -kInf : mode == 2 ? lo - std::fabs(lo) - 1.0 : lo;
            } else if (x >= hi) {
                out[n] = mode == 1 ? kInf : mode == 2 ? hi + std::fabs(hi) + 1.0 : hi;
            } else {
                out[n] = x;
            }
        }
    }
    Interval bound(const Box&, double) const override { return {-kInf, kInf}; }
    double cost() const override { return mCost; }

private:
    double mCost;
};

/// A magnitude from the subnormals to near overflow, of either sign, sometimes ±0.
double anyMagnitude(std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double k = u(rng);
    const double e = k < 0.1   ? -1074 + 60 * u(rng)
                     : k < 0.2 ? 900 + 123 * u(rng)
                               : -30 + 60 * u(rng);
    double m = std::ldexp(0.5 + 0.5 * u(rng), int(e));
    if (u(rng) < 0.5) m = -m;
    if (u(rng) < 0.03) m = u(rng) < 0.5 ? 0.0 : -0.0;
    return m;
}

}  // namespace

TEST(FieldBands, NodesKeepTheContractWhateverTheirInputsReturnPastTheEnds)
{
    // Inputs that return the extremes the contract allows, values and constants from the
    // subnormals to near overflow and ±0, ends a step from the exact values or anywhere: sums,
    // products, affine maps, other remaps (the default), clamps, max.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto y = std::make_shared<HandField>(100.0);
    const auto x = std::make_shared<HandField>(0.5);
    const LeafPoints leaf{glm::dvec3(0.0), 1.0};
    for (int iter = 0; iter < 1500; ++iter) {
        const double a = anyMagnitude(rng), b = anyMagnitude(rng), c = anyMagnitude(rng),
                     d = anyMagnitude(rng);
        const std::vector<Named> nodes = {
            {"add", addField(x, y)},
            {"add, the dear operand first", addField(y, x)},
            {"mul", mulField(x, y)},
            {"affine", affineField(y, a, c)},
            {"remap",
             remapField(y, constantField(a), constantField(b), constantField(c), constantField(d))},
            {"clamp", clampField(y, std::min(a, b), std::max(a, b))},
            {"clamp at zero", clampField(y, -0.0, u(rng) < 0.5 ? 0.0 : 1.0)},
            {"max", maxField(y, y)}};
        y->mode = iter % 3;
        for (int n = 0; n < kVoxels; ++n) {
            y->values[n] = anyMagnitude(rng);
            x->values[n] = anyMagnitude(rng);
        }
        for (const Named& node : nodes) {
            double exact[kVoxels], out[kVoxels];
            node.field->evaluateLeaf(leaf, exact);
            LeafBand band;
            for (int n = 0; n < kVoxels; ++n) {
                const double e = exact[n];
                double lo = anyMagnitude(rng), hi = anyMagnitude(rng);
                if (lo > hi) std::swap(lo, hi);
                const int kind = int(u(rng) * 3);
                if (kind == 0) lo = std::nextafter(e, -kInf);
                if (kind == 1) hi = std::nextafter(e, kInf);
                if (!(lo < hi)) hi = kInf;
                if (!std::isfinite(e)) lo = -kInf, hi = kInf;
                band.lo[n] = lo;
                band.hi[n] = hi;
            }
            node.field->evaluateLeafWithin(leaf, band, out);
            int settled = 0;
            const std::string error = checkBand(exact, out, band, settled);
            ASSERT_TRUE(error.empty())
                << node.name << ", iteration " << iter << " (a " << a << " b " << b << " c " << c
                << " d " << d << ", input mode " << y->mode << "): " << error;
        }
    }
}

TEST(FieldBands, WorleyFbmSettlesForEveryWeightBiasAndTimeAndRejectsNegativeWeights)
{
    // The settling reads an octave's least and greatest share as weight·0 and weight·1: ω from 0
    // to 1, biases that add, keep or remove octaves (the mean standing in), a drifting noise,
    // voxels from fine to a few per leaf's cube. A negative ω is refused.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const double omega : {0.0, 0.65, 1.0}) {
        for (const double bias : {0.0, 0.37, -1.4}) {
            for (const double time : {0.0, 0.9}) {
                FractalParams fractal{omega, 5, bias, 0, Compat::Default};
                fractal.time = time;
                const FieldPtr w = worleyFbmField(WorleyParams{}, fractal, 3.0);
                int settled = 0;
                for (int l = 0; l < 30; ++l) {
                    const double h = l % 3 == 0 ? 1.0 / 384 : l % 3 == 1 ? 1.0 / 40 : 1.0 / 9;
                    const LeafPoints leaf{glm::dvec3(u(rng), u(rng), u(rng)), h};
                    double a[kVoxels], out[kVoxels];
                    w->evaluateLeaf(leaf, a);
                    const double t = a[int(u(rng) * kVoxels)] + (u(rng) - 0.5) * 0.01;
                    const LeafBand band = LeafBand::uniform(t, t + 0.003 * u(rng));
                    w->evaluateLeafWithin(leaf, band, out);
                    const std::string error = checkBand(a, out, band, settled);
                    ASSERT_TRUE(error.empty()) << "omega " << omega << " bias " << bias << " time "
                                               << time << " leaf " << l << ": " << error;
                }
                if (omega > 0) {
                    EXPECT_GT(settled, 0) << omega << " " << bias << " " << time;
                }
            }
        }
    }
    for (const double omega : {-0.3, 1.5, std::nan("")}) {
        EXPECT_THROW(
            worleyFbmField(WorleyParams{}, FractalParams{omega, 5, 0.0, 0, Compat::Default}, 3.0),
            ValueError)
            << omega;
    }
}
