// The field nodes of the cumulus recipe: sphere distance and erosion. Values against direct
// formulas, leaf evaluation bit-identical to point evaluation, bounds conservative over random
// boxes (dense sampling), and the exact bounds that let a saturated interior become tiles.

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace vdbnoise;

namespace {

void expectLeafEqualsPoints(const Field& f, const LeafPoints& leaf)
{
    double out[kLeafVoxels];
    f.evaluateLeaf(leaf, out);
    for (int n = 0; n < kLeafVoxels; ++n) {
        const double v = f.evaluate(leaf.point(n), leaf.voxelSize);
        ASSERT_EQ(std::memcmp(&v, &out[n], sizeof v), 0)
            << "voxel " << n << ": " << v << " vs " << out[n];
    }
}

/// The cloud's billows (inverted Worley F1 FBm, five octaves) with another metric, time and seed.
FieldPtr billowsLike(WorleyMetric metric, double time, uint32_t seed)
{
    WorleyParams w;
    w.metric = metric;
    w.seed = seed;
    FractalParams fractal{0.65, 5, kGridOctaveBias, seed, Compat::Default};
    fractal.time = time;
    return worleyFbmField(w, fractal, 3.0, glm::dvec3(17.3));
}

void expectBoundsConservative(const Field& f, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.2, 1.2), w(0.001, 0.4);
    for (int trial = 0; trial < 200; ++trial) {
        Box box;
        for (int a = 0; a < 3; ++a) {
            box.min[a] = u(rng);
            box.max[a] = box.min[a] + w(rng);
        }
        const Interval b = f.bound(box, 1.0 / 64);
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; j <= 8; ++j)
                for (int k = 0; k <= 8; ++k) {
                    const glm::dvec3 p = box.min + (box.max - box.min) * glm::dvec3(i, j, k) / 8.0;
                    const double v = f.evaluate(p, 1.0 / 64);
                    ASSERT_GE(v, b.lo) << "trial " << trial;
                    ASSERT_LE(v, b.hi) << "trial " << trial;
                }
    }
}

}  // namespace

TEST(CloudNodes, SphereDistanceIsTheEuclideanDistanceMinusTheRadius)
{
    const glm::dvec3 c(0.4, 0.5, 0.45);
    const FieldPtr f = sphereDistanceField(c, 0.3);
    EXPECT_DOUBLE_EQ(f->evaluate(c, 0.01), -0.3);
    EXPECT_DOUBLE_EQ(f->evaluate(glm::dvec3(0.4, 0.5, 1.05), 0.01), 0.3);
    EXPECT_NEAR(f->evaluate(glm::dvec3(0.0), 0.01), std::sqrt(0.16 + 0.25 + 0.2025) - 0.3, 1e-15);
    expectLeafEqualsPoints(*f, LeafPoints{glm::dvec3(0.1, 0.2, 0.3), 1.0 / 64});
    expectBoundsConservative(*f, 1);
    EXPECT_THROW(sphereDistanceField(c, -1.0), ValueError);
    EXPECT_THROW(sphereDistanceField(glm::dvec3(NAN, 0, 0), 1.0), ValueError);
}

TEST(CloudNodes, ErodeRemovesThinDensityAndKeepsTheSaturatedInterior)
{
    const FieldPtr a = constantField(0.4);
    EXPECT_DOUBLE_EQ(erodeField(constantField(0.7), a)->evaluate(glm::dvec3(0.0), 0.01), 0.5);
    EXPECT_DOUBLE_EQ(erodeField(constantField(0.3), a)->evaluate(glm::dvec3(0.0), 0.01), 0.0);
    EXPECT_DOUBLE_EQ(erodeField(constantField(1.0), a)->evaluate(glm::dvec3(0.0), 0.01), 1.0);
    EXPECT_DOUBLE_EQ(erodeField(constantField(0.0), a)->evaluate(glm::dvec3(0.0), 0.01), 0.0);
    EXPECT_DOUBLE_EQ(
        erodeField(constantField(0.7), constantField(1.0))->evaluate(glm::dvec3(0.0), 0.01), 0.0);

    // A density that saturates inside a sphere, eroded by noise: interior bound exactly [1, 1].
    const FieldPtr density =
        clampField(affineField(sphereDistanceField(glm::dvec3(0.5), 0.35), -20.0, 0.0), 0.0, 1.0);
    WorleyParams w;
    const FieldPtr detail = affineField(worleyField(w, 8.0), 0.5, 0.0);
    const FieldPtr eroded = erodeField(density, clampField(detail, 0.0, 0.9));
    const Interval inside = eroded->bound(Box{glm::dvec3(0.45), glm::dvec3(0.55)}, 1.0 / 64);
    EXPECT_EQ(inside.lo, 1.0);
    EXPECT_EQ(inside.hi, 1.0);
    const Interval outside = eroded->bound(Box{glm::dvec3(0.95), glm::dvec3(1.0)}, 1.0 / 64);
    EXPECT_EQ(outside.lo, 0.0);
    EXPECT_EQ(outside.hi, 0.0);
    expectLeafEqualsPoints(*eroded, LeafPoints{glm::dvec3(0.1, 0.2, 0.3), 1.0 / 32});
    expectLeafEqualsPoints(*eroded, LeafPoints{glm::dvec3(0.45), 1.0 / 128});
    expectBoundsConservative(*eroded, 2);
    // Every case of the leaf's erosion against the point's: densities below 0, partial and
    // from 1 up (along x), amounts below 0, partial and from 1 up (along y).
    const FieldPtr ramps = erodeField(affineField(coordinateField(0), 2.0, -0.5),
                                      affineField(coordinateField(1), 2.0, -0.5));
    for (const double o : {0.0, 0.25, 0.5, 0.75})
        expectLeafEqualsPoints(*ramps, LeafPoints{glm::dvec3(o, 0.75 - o, 0.1), 1.0 / 16});
}

TEST(CloudNodes, WorleyFbmBoundsHoldDenseSamplesAndAreTightOnSmallBoxes)
{
    // The Lipschitz bound of the billows (inverted Worley F1 FBm): every metric, still and
    // animated, boxes from a fraction of a voxel to a few cells, sampled 9³ each.
    for (WorleyMetric metric :
         {WorleyMetric::Euclidean, WorleyMetric::Manhattan, WorleyMetric::Chebyshev})
        for (double time : {0.0, 2.5}) {
            const FieldPtr f = billowsLike(metric, time, 3);
            std::mt19937 rng(7);
            std::uniform_real_distribution<double> u(-0.5, 1.5), width(0.0005, 0.05);
            double widths = 0;
            for (int trial = 0; trial < 300; ++trial) {
                Box box;
                for (int a = 0; a < 3; ++a) {
                    box.min[a] = u(rng);
                    box.max[a] = box.min[a] + width(rng);
                }
                const double h = trial % 2 ? 1.0 / 256 : 1.0 / 64;
                const Interval b = f->bound(box, h);
                widths += b.hi - b.lo;
                for (int i = 0; i <= 8; ++i)
                    for (int j = 0; j <= 8; ++j)
                        for (int k = 0; k <= 8; ++k) {
                            const glm::dvec3 p =
                                box.min + (box.max - box.min) * glm::dvec3(i, j, k) / 8.0;
                            const double v = f->evaluate(p, h);
                            ASSERT_GE(v, b.lo) << "metric " << int(metric) << " trial " << trial;
                            ASSERT_LE(v, b.hi) << "metric " << int(metric) << " trial " << trial;
                        }
            }
            std::printf("metric %d, time %.1f: mean bound width %.3f over boxes up to 0.05\n",
                        int(metric), time, widths / 300);
            EXPECT_LT(widths / 300, 0.75) << "the bound should be tighter than [0, 1]";
        }
}

namespace {

/// Every bound of f over leaf boxes that name their lattice equals, bit for bit, the bound of the
/// same box without it: leaves of several blocks (negative indices too), boxes off the leaf grid,
/// lattices whose leaf spacing lies on both sides of the block searches' limits.
void expectLatticeBoundsAsWithout(const Field& f, const std::string& what)
{
    struct Case {
        glm::dvec3 origin;
        double h;
    };
    const Case cases[] = {{glm::dvec3(0.0), 1.0 / 1024},
                          {glm::dvec3(-0.31, 0.17, -1.2), 1.0 / 512},
                          {glm::dvec3(0.5, -0.25, 0.125), 1.0 / 128}};
    for (const Case& c : cases) {
        const VoxelLattice lattice{c.origin, c.h};
        std::mt19937 rng(11);
        std::uniform_int_distribution<int> leaf(-24, 23), shift(0, 7);
        std::vector<Box> boxes;
        for (int trial = 0; trial < 400; ++trial) {
            // Every fourth box off the leaf grid (shifted or one voxel short).
            const int off = trial % 4 == 3 ? shift(rng) : 0;
            Box box;
            for (int a = 0; a < 3; ++a) {
                const int64_t first = 8 * int64_t(leaf(rng)) + (a == 0 ? off : 0);
                box.min[a] = lattice.centre(first, a);
                box.max[a] = lattice.centre(first + 7 - (off == 7 ? 1 : 0), a);
            }
            boxes.push_back(box);
        }
        // All plain bounds first, then all lattice ones: no box of one pass can reuse the other
        // pass's last bound.
        std::vector<Interval> plain;
        for (const Box& b : boxes) plain.push_back(f.bound(b, c.h));
        for (size_t i = 0; i < boxes.size(); ++i) {
            Box b = boxes[i];
            b.lattice = &lattice;
            const Interval v = f.bound(b, c.h);
            ASSERT_EQ(std::memcmp(&v, &plain[i], sizeof v), 0)
                << what << " h " << c.h << " box " << i << ": [" << v.lo << ", " << v.hi << "] vs ["
                << plain[i].lo << ", " << plain[i].hi << "]";
        }
    }
}

}  // namespace

TEST(CloudNodes, WorleyFbmBoundsOfLatticeLeavesAreThoseOfThePointSearch)
{
    // A lattice leaf takes its octaves' centre values from a block search over the centres of
    // its 8³-leaf block: every metric, still and animated.
    for (WorleyMetric metric :
         {WorleyMetric::Euclidean, WorleyMetric::Manhattan, WorleyMetric::Chebyshev})
        for (double time : {0.0, 2.5}) {
            expectLatticeBoundsAsWithout(*billowsLike(metric, time, 5),
                                         "worley fbm, metric " + std::to_string(int(metric)) +
                                             ", time " + std::to_string(time));
        }
}

TEST(CloudNodes, WorleyFbmBoundsOfEvaluatedLeavesAreTheirLatticeLeafsAndHoldTheirValues)
{
    // The box a leaf's evaluation bounds (lib/src/field/FieldMath.h, leafBox).
    const auto evaluatedBox = [](const LeafPoints& l) {
        return Box{l.origin, l.origin + double(kLeafDim - 1) * l.voxelSize, l.lattice};
    };
    // A leaf's evaluation bounds the box of its LeafPoints (origin + 7·voxelSize, which may
    // differ in the last bits from the lattice's centres) with the sampler's lattice as a hint:
    // the bound is the exact lattice leaf's, bit for bit, and holds every value of the leaf.
    const FieldPtr f = billowsLike(WorleyMetric::Euclidean, 0.0, 5);
    int apart = 0;  // boxes that are not their lattice leaf's bit for bit: the case tested
    for (const double h : {1.0 / 1024, 1.0 / 384, 1.0 / 128}) {
        const VoxelLattice lattice{glm::dvec3(-0.31, 0.17, -1.2), h};
        std::mt19937 rng(3);
        std::uniform_int_distribution<int> leafIndex(-24, 23);
        std::vector<Box> exact;
        std::vector<LeafPoints> leaves;
        int lastBitsApart = 0;
        for (int trial = 0; trial < 300; ++trial) {
            Box box;
            for (int a = 0; a < 3; ++a) {
                const int64_t first = 8 * int64_t(leafIndex(rng));
                box.min[a] = lattice.centre(first, a);
                box.max[a] = lattice.centre(first + 7, a);
            }
            exact.push_back(box);
            leaves.push_back(LeafPoints{box.min, h, &lattice});
            lastBitsApart += evaluatedBox(leaves.back()).max != box.max;
        }
        std::vector<Interval> plain;  // all plain bounds first: no reuse of the last bound
        for (const Box& b : exact) plain.push_back(f->bound(b, h));
        for (size_t i = 0; i < leaves.size(); ++i) {
            const Interval v = f->bound(evaluatedBox(leaves[i]), h);
            ASSERT_EQ(std::memcmp(&v, &plain[i], sizeof v), 0) << "h " << h << " leaf " << i;
            double values[kLeafVoxels];
            f->evaluateLeaf(leaves[i], values);
            for (double x : values) ASSERT_TRUE(x >= v.lo && x <= v.hi) << x;
        }
        std::printf("h %g: %d of %zu evaluated leaf boxes differ from their lattice leaf's\n", h,
                    lastBitsApart, leaves.size());
        apart += lastBitsApart;
    }
    EXPECT_GT(apart, 100);
}

TEST(CloudNodes, UnionsAndCutsEvaluateOnlyTheOperandThatDecidesYetEqualPoints)
{
    // A union of eight spheres cut flat by a plane (min and max nodes whose operands' bounds
    // separate on most leaves): every leaf equals the point evaluation bit for bit, wherever it
    // lies against the spheres, the plane and their boundaries.
    FieldPtr u;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> c(0.25, 0.75), r(0.08, 0.2);
    for (int i = 0; i < 8; ++i) {
        const FieldPtr s = sphereDistanceField(glm::dvec3(c(rng), c(rng), c(rng)), r(rng));
        u = u ? minField(u, s) : s;
    }
    const FieldPtr cut = maxField(u, affineField(coordinateField(2), -1.0, 0.4));
    std::uniform_real_distribution<double> o(-0.1, 1.0);
    for (int i = 0; i < 300; ++i) {
        const LeafPoints leaf{glm::dvec3(o(rng), o(rng), o(rng)), i % 2 ? 1.0 / 64 : 1.0 / 512};
        expectLeafEqualsPoints(*u, leaf);
        expectLeafEqualsPoints(*cut, leaf);
    }
}

namespace {

/// An operand that counts its leaf evaluations and bounds (a chain's operands are its own).
class CountingField final : public Field {
public:
    explicit CountingField(FieldPtr f) : mF(std::move(f)) {}
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        ++leaves;
        mF->evaluateLeafMasked(leaf, mask, out);
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }
    Interval bound(const Box& box, double h) const override
    {
        ++bounds;
        return mF->bound(box, h);
    }
    mutable long leaves = 0, bounds = 0;

private:
    FieldPtr mF;
};

}  // namespace

TEST(CloudNodes, ChainsOfMinAndMaxBoundEachOperandOnceAndEvaluateOnlyThoseThatCanDecide)
{
    // Twelve spheres in a min chain, with two equal constants among them (ties, and operands
    // whose bounds touch the least high exactly), and the same operands negated in a max chain:
    // every leaf equals the point evaluation bit for bit, each operand is bounded once per leaf
    // (not once per nested node) and most operands are not evaluated.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> c(0.2, 0.8), r(0.05, 0.15);
    std::vector<std::shared_ptr<CountingField>> ops;
    for (int i = 0; i < 14; ++i) {
        const FieldPtr f = i == 4 || i == 9
                               ? constantField(0.02)
                               : sphereDistanceField(glm::dvec3(c(rng), c(rng), c(rng)), r(rng));
        ops.push_back(std::make_shared<CountingField>(f));
    }
    FieldPtr lowest, highest;
    for (const auto& f : ops) {
        lowest = lowest ? minField(lowest, f) : FieldPtr(f);
        const FieldPtr negated = affineField(f, -1.0, 0.0);
        highest = highest ? maxField(highest, negated) : negated;
    }
    std::uniform_real_distribution<double> o(0.0, 0.95);
    const int count = 200;
    long evaluated = 0;
    for (int i = 0; i < count; ++i) {
        const LeafPoints leaf{glm::dvec3(o(rng), o(rng), o(rng)), i % 2 ? 1.0 / 64 : 1.0 / 512};
        for (const auto& f : ops) f->leaves = f->bounds = 0;
        double out[kLeafVoxels];
        lowest->evaluateLeaf(leaf, out);
        for (const auto& f : ops) {
            ASSERT_EQ(f->bounds, 1) << "leaf " << i;
            evaluated += f->leaves;
        }
        expectLeafEqualsPoints(*lowest, leaf);
        expectLeafEqualsPoints(*highest, leaf);
    }
    // An operand that may be NaN keeps the others (std::min(NaN, x) is NaN, std::min(x, NaN) x):
    // a review's case, where dropping the 5 made the NaN the fold's first operand.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const bool isMin : {true, false}) {
        const auto op = [&](FieldPtr a, FieldPtr b) {
            return isMin ? minField(std::move(a), std::move(b))
                         : maxField(std::move(a), std::move(b));
        };
        const FieldPtr withNan = op(op(constantField(isMin ? 5.0 : -5.0), constantField(nan)),
                                    constantField(isMin ? -1.0 : 1.0));
        expectLeafEqualsPoints(*withNan, LeafPoints{glm::dvec3(0.25), 1.0 / 64});
    }
    std::printf("min chain of 14: %.2f operands evaluated per leaf\n", double(evaluated) / count);
    EXPECT_LT(evaluated, 4 * count);
}

TEST(CloudNodes, BoundsForACareIntervalHoldEveryValueAndSkipWorkOutsideIt)
{
    // boundIn may stop early once every value lies past care (a sum leaves its billows
    // unbounded where the shape alone is beyond their reach), but must still hold every value.
    WorleyParams worley;
    const FractalParams billows{0.65, 4, 1.5, 0, Compat::Default};
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    const FieldPtr distance =
        addField(addField(sphereDistanceField(glm::dvec3(0.5), 0.3),
                          affineField(worleyFbmField(worley, billows, 4.0), -0.1, 0.03)),
                 affineField(noiseField(fbm, 3.0), 0.03, 0.0));
    const FieldPtr cloud = erodeField(
        clampField(affineField(maxField(distance, affineField(coordinateField(2), -1.0, 0.2)),
                               -1.0 / 0.02, 0.0),
                   0.0, 1.0),
        clampField(affineField(worleyFbmField(worley, billows, 20.0), 0.5, 0.0), 0.0, 0.999));
    // The cloud with the sampler's care and others; its distance with the boundary's care (the
    // distances the clamp tells apart), where the sum's shortcut shows as a wider bound.
    const std::pair<FieldPtr, Interval> cases[] = {{cloud, {0.0, INFINITY}},
                                                   {cloud, {0.2, 0.6}},
                                                   {cloud, {-INFINITY, 0.5}},
                                                   {distance, {-0.02, 0.0}}};
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-0.2, 1.2), w(0.001, 0.3);
    int wider = 0, boxes = 0;
    for (const auto& [field, care] : cases) {
        for (int trial = 0; trial < 150; ++trial, ++boxes) {
            Box box;
            for (int a = 0; a < 3; ++a) {
                box.min[a] = u(rng);
                box.max[a] = box.min[a] + w(rng);
            }
            const Interval b = field->boundIn(box, 1.0 / 64, care);
            const Interval exact = field->bound(box, 1.0 / 64);
            wider += b.lo < exact.lo || b.hi > exact.hi;
            for (int i = 0; i <= 6; ++i)
                for (int j = 0; j <= 6; ++j)
                    for (int k = 0; k <= 6; ++k) {
                        const glm::dvec3 p =
                            box.min + (box.max - box.min) * glm::dvec3(i, j, k) / 6.0;
                        const double v = field->evaluate(p, 1.0 / 64);
                        ASSERT_GE(v, b.lo) << "care " << care.lo << " trial " << trial;
                        ASSERT_LE(v, b.hi) << "care " << care.lo << " trial " << trial;
                    }
        }
    }
    std::printf("%d of %d boxes bounded more widely (work skipped past care)\n", wider, boxes);
    EXPECT_GT(wider, 0);
}
