// Worley nodes: Worley noise and Worley FBm, each by the leaf-coherent exact search
// (lib/include/vdbnoise/field/Field.h).

#include "vdbnoise/field/Field.h"

#include "vdbnoise/Errors.h"

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/noise/Animation.h"

#include "field/FieldMath.h"
#include "field/LeafCentres.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace vdbnoise {

namespace {

using namespace fieldmath;

class WorleyField final : public Field {
public:
    WorleyField(const WorleyParams& params, double frequency, const glm::dvec3& offset)
        : mParams(params),
          mFrequency(frequency),
          mOffset(offset),
          mProcess((validate(params), params.density), params.seed)
    {}
    double evaluate(const glm::dvec3& p, double) const override
    {
        return worley(p * mFrequency + mOffset, mParams);
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }
    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        // The leaf-coherent exact search: the same distances as worley() at each voxel.
        double q[3][kLeafDim];
        leafNoiseCoordinates(leaf, mFrequency, mOffset, q);
        const int k = worleyOrder(mParams.feature);
        double dist[kWorleyMaxOrder * kLeafVoxels];
        detail::worleyLeafNearest(q[0], q[1], q[2], k, mParams.metric, mProcess, dist, mask.words);
        for (int n = 0; n < kLeafVoxels; ++n) {
            out[n] = mParams.feature == WorleyFeature::F2MinusF1 ? dist[kLeafVoxels + n] - dist[n]
                                                                 : dist[(k - 1) * kLeafVoxels + n];
        }
    }
    Interval bound(const Box&, double) const override { return {0.0, kInf}; }

    /// A Worley search costs some ten Perlin octaves per order.
    double cost() const override { return 30.0 * double(worleyOrder(mParams.feature)); }

private:
    WorleyParams mParams;
    double mFrequency;
    glm::dvec3 mOffset;
    WorleyPointProcess mProcess;
};

class WorleyFbmField final : public Field {
public:
    WorleyFbmField(const WorleyParams& params, const FractalParams& fractal, double frequency,
                   const glm::dvec3& offset)
        : mParams(params), mFractal(fractal), mFrequency(frequency), mOffset(offset)
    {
        validate(params);
        // The bounds and the per-voxel settling read each octave's least and greatest share as
        // its weight times 0 and 1: the weights must not be negative.
        if (!(fractal.omega >= 0.0 && fractal.omega <= 1.0))
            throw ValueError("Worley FBm: omega must be in [0, 1], got " +
                             std::to_string(fractal.omega));
        mParams.feature = WorleyFeature::F1;
        for (int i = 0; i < std::clamp(fractal.maxOctaves, 0, kMaxOctaveLimit); ++i)
            mProcesses.emplace_back(mParams.density, octaveSeed(i));
        // The mean of clamp(1 − F1) stands in for octaves the voxel cannot hold; measure it once
        // on a fixed point set (deterministic).
        double sum = 0;
        const int n = 16;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k) {
                    const glm::dvec3 q((i + 0.37) * 0.61, (j + 0.71) * 0.59, (k + 0.13) * 0.67);
                    sum += octaveValue(q, 0);
                }
        mMean = sum / (n * n * n);
    }

    double evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        return evaluateAt(p * mFrequency + mOffset, octaves(voxelSize));
    }

    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        evaluateLeafMasked(leaf, LeafMask::all(), out);
    }

    void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                            double* out) const override
    {
        // evaluateAt for all voxels at once, each octave by the leaf-coherent exact search.
        LeafMask open = mask;
        double sum[kLeafVoxels];
        std::fill(sum, sum + kLeafVoxels, 0.0);
        const double total = sumOctaves(leaf, open, nullptr, sum);
        for (int v = 0; v < kLeafVoxels; ++v) out[v] = total > 0 ? sum[v] / total : mMean;
    }

    /// Octave by octave, voxel by voxel: the bound over the leaf settles the voxels it puts below
    /// the band before any search (or the whole leaf, above the band), and after each octave those
    /// the octaves still to come cannot carry into the band leave the search. The others are summed
    /// exactly as evaluateLeaf sums them. A settled voxel's sum goes on with the least each octave
    /// adds (its search leaves F1 infinite, so clamp(1 − F1) = 0), so its value ends where it was
    /// settled, below lo or above hi.
    void evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band,
                            double* out) const override
    {
        LeafMask open = LeafMask::all();
        // The bound over the leaf itself as bound() takes it (not bound()'s remembered one, which
        // may be a whole block's), with each octave's greatest value over it: the most a voxel's
        // later octaves can add.
        double highs[kMaxOctaveLimit];
        std::fill(highs, highs + kMaxOctaveLimit, 1.0);
        Box grown;
        const Interval b = latticeBound(leafBox(leaf), leaf.voxelSize, grown, highs);
        // A leaf the bound puts wholly above the band is not searched (its sums could not end
        // there on their own), as one wholly below it.
        bool allAbove = true;
        for (int n = 0; n < kLeafVoxels; ++n) allAbove = allAbove && b.lo > band.hi[n];
        if (allAbove) {
            std::fill(out, out + kLeafVoxels, b.lo);
            return;
        }
        double sum[kLeafVoxels] = {};
        detail::leafKernels().bandSettle(sum, -kInf, b.hi, 1.0, band.lo, band.hi, open.words);
        const double total = sumOctaves(leaf, open, &band, sum, highs);
        for (int v = 0; v < kLeafVoxels; ++v) out[v] = total > 0 ? sum[v] / total : mMean;
    }

    /// Not evaluated at all where the bound over the leaf keeps every value on the far side of
    /// the threshold, and octave by octave as evaluateLeafWithin.
    void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const override
    {
        evaluateLeafWithin(leaf, LeafBand::uniform(threshold, kInf), out);
    }

    void evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const override
    {
        evaluateLeafWithin(leaf, LeafBand::uniform(-kInf, threshold), out);
    }

    /// The bound over box, remembered per thread for the last box: a leaf is bounded by the
    /// sampler, then by the nodes above this one that decide whether to evaluate it, on the same
    /// box computed in other ways. The bound is taken over the box grown by a hair (so it holds
    /// over every box within that hair) and given for any box inside the grown one.
    Interval bound(const Box& box, double voxelSize) const override
    {
        struct Last {
            uint64_t id = 0;
            double voxelSize = 0;
            Box box;
            Interval value;
        };
        // Bounds over all space (a sum's range of this field) are cheap, no point search, and
        // not remembered: every box lies inside them.
        if (box.max.x - box.min.x > 1e100) return boundOver(box, voxelSize);
        thread_local Last last;
        const auto inside = [](const Box& b, const Box& outer) {
            for (int a = 0; a < 3; ++a)
                if (!(b.min[a] >= outer.min[a] && b.max[a] <= outer.max[a])) return false;
            return true;
        };
        if (last.id == mId && last.voxelSize == voxelSize && inside(box, last.box))
            return last.value;
        Box grown;
        const Interval value = latticeBound(box, voxelSize, grown);
        // A sampler block's bound serves the leaves inside it too: looser than theirs, but at
        // 256³–512³ the leaves evaluated are the same, and each saves its own (measured: keeping
        // only leaf-sized boxes made a one-thread 512³ cloud 1.05x slower).
        last = Last{mId, voxelSize, Box{grown.min, grown.max}, value};  // no lattice kept
        return value;
    }

    double octavesUsed(double voxelSize) const override { return octaves(voxelSize); }

    double cost() const override { return 30.0 * double(mFractal.maxOctaves); }
    bool usesBands() const override { return true; }

private:
    /// Adds the weighted octaves of the voxels of open to sum (the others get the least each
    /// octave adds, or any value without a band), in evaluateAt's order; returns the total
    /// weight. With a band, after each octave the voxels the rest cannot carry into it (each
    /// octave adds weight·(blend·[0, 1] + (1 − blend)·mean)) leave open; when none is left, the
    /// least of the rest is added and the search stops.
    double sumOctaves(const LeafPoints& leaf, LeafMask& open, const LeafBand* band, double* sum,
                      const double* highs = nullptr) const
    {
        const double n = octaves(leaf.voxelSize);
        double q[3][kLeafDim];
        leafNoiseCoordinates(leaf, mFrequency, mOffset, q);
        const OctaveSchedule schedule = this->schedule(n);
        Octave list[kMaxOctaveLimit];
        int count = 0;
        double total = 0;
        schedule.forEach(std::min(schedule.maxOctaves(), kMaxOctaveLimit), [&](const Octave& o) {
            list[count++] = o;
            total += o.weight;
        });
        // What the octaves after k may still add, at least and at most.
        double restLo[kMaxOctaveLimit + 1], restHi[kMaxOctaveLimit + 1];
        restLo[count] = restHi[count] = 0;
        for (int k = count; k-- > 0;) {
            const Octave& o = list[k];
            restLo[k] = restLo[k + 1] + o.weight * ((1 - o.blend) * mMean);
            const double high = highs ? highs[o.index] : 1.0;
            restHi[k] = restHi[k + 1] + o.weight * (o.blend * high + (1 - o.blend) * mMean);
        }
        double f1[kLeafVoxels];
        for (int k = 0; k < count; ++k) {
            const Octave& o = list[k];
            if (band && open.none()) {
                for (int n = 0; n < kLeafVoxels; ++n) sum[n] += restLo[k];
                break;
            }
            if (o.blend > 0) {
                double s[3][kLeafDim];
                const glm::dvec3 drift = octaveDrift(o.index);
                for (int a = 0; a < 3; ++a)
                    for (int t = 0; t < kLeafDim; ++t)
                        s[a][t] = mFractal.time != 0.0 ? (q[a][t] + drift[a]) * o.frequency
                                                       : q[a][t] * o.frequency;
                detail::worleyLeafNearest(s[0], s[1], s[2], 1, mParams.metric,
                                          mProcesses[size_t(o.index)], f1, open.words);
            }
            // sum += weight·(blend·clamp(1 − F1) + (1 − blend)·mean), as evaluateAt.
            detail::leafKernels().worleyFbmOctave(o.blend > 0 ? f1 : nullptr, o.weight, o.blend,
                                                  (1 - o.blend) * mMean, sum);
            if (band && k + 1 < count && total > 0) {
                detail::leafKernels().bandSettle(sum, restLo[k + 1], restHi[k + 1], total, band->lo,
                                                 band->hi, open.words);
            }
        }
        return total;
    }

    /// The box a bound is taken over: box grown by a hair on every side.
    static Box grownBox(const Box& box)
    {
        Box grown = box;
        for (int a = 0; a < 3; ++a) {
            const double hair = 1e-12 * (1.0 + std::fabs(box.min[a]) + std::fabs(box.max[a])) +
                                1e-9 * (box.max[a] - box.min[a]);
            grown.min[a] -= hair;
            grown.max[a] += hair;
        }
        return grown;
    }

    /// The lattice leaf (box.lattice) whose grown box holds box: box is that leaf as the sampler
    /// classifies it (the same corners, so the same grown box), or the same voxels' box computed
    /// another way, as a leaf's evaluation does (leafBox: origin + 7·voxelSize, which may differ
    /// in the last bits). The bound over the leaf's grown box then holds over box and is computed
    /// as the classification computed it, from the block search.
    static bool leafAround(const Box& box, LatticeLeaf& leaf)
    {
        LatticeLeaf near;
        if (!nearestLatticeLeaf(box, near)) return false;
        const Box g = grownBox(near.box());
        for (int a = 0; a < 3; ++a)
            if (!(box.min[a] >= g.min[a] && box.max[a] <= g.max[a])) return false;
        leaf = near;
        return true;
    }

    /// boundOver the grown box of the lattice leaf around box (or of box itself, off the
    /// lattice), which it names in grown: the bound of any box inside that, as bound() keeps it.
    Interval latticeBound(const Box& box, double voxelSize, Box& grown,
                          double* highs = nullptr) const
    {
        LatticeLeaf leaf;
        const bool onLattice = leafAround(box, leaf);
        grown = grownBox(onLattice ? leaf.box() : box);
        return boundOver(grown, voxelSize, onLattice ? &leaf : nullptr, highs);
    }

    /// The noise-space point at the centre of a (grown) box.
    glm::dvec3 noiseCentre(const Box& box) const
    {
        return (0.5 * (box.min + box.max)) * mFrequency + mOffset;
    }

    /// Octave o's point for the noise-space point q (its drift, then its frequency).
    glm::dvec3 octavePoint(const glm::dvec3& q, const Octave& o) const
    {
        return (mFractal.time != 0.0 ? q + octaveDrift(o.index) : q) * o.frequency;
    }

    /// Octave o's clamp(1 − F1) at q, the noise-space centre of a grown box. For a lattice leaf
    /// (leaf not null) from the leaf-coherent search over its block's leaf centres
    /// (LeafCentres.h; the same bits as the point search), else, or where the centres lie too
    /// far apart, by the point search.
    double centreValue(const glm::dvec3& q, const LatticeLeaf* leaf, const Octave& o,
                       double voxelSize) const
    {
        // Leaf centres more than a cube apart: the block search costs more than it saves
        // (measured on the default cloud at 512³ and 1024³, where a node's blocks are asked for
        // three quarters of their centres).
        const double spacing = double(kLeafDim) * voxelSize * mFrequency * o.frequency;
        if (!leaf || !(spacing <= 1.0) || leaf->lattice->voxelSize != voxelSize)
            return octaveValue(octavePoint(q, o), o.index);
        const VoxelLattice& l = *leaf->lattice;
        return fieldmath::leafCentreValue(
            mId, o.index, *leaf, [&](const int64_t block[3], double* values) {
                double s[3][kLeafDim];
                for (int u = 0; u < kLeafDim; ++u) {
                    const glm::dvec3 p =
                        octavePoint(noiseCentre(grownBox(diagonalLeafBox(l, block, u))), o);
                    for (int a = 0; a < 3; ++a) s[a][u] = p[a];
                }
                double f1[kLeafVoxels];
                detail::worleyLeafNearest(s[0], s[1], s[2], 1, mParams.metric,
                                          mProcesses[size_t(o.index)], f1);
                for (int n = 0; n < kLeafVoxels; ++n) values[n] = std::clamp(1.0 - f1[n], 0.0, 1.0);
            });
    }

    Interval boundOver(const Box& box, double voxelSize, const LatticeLeaf* leaf = nullptr,
                       double* highs = nullptr) const
    {
        // F1 is 1-Lipschitz in its metric (Manhattan distances are at most √3 times Euclidean
        // ones), clamp(1 − F1) too, and the time drift does not depend on position: over the box
        // octave i's value stays within L_i·r of its value at the centre (r the half diagonal,
        // L_i the frequency times λ_i) and within [0, 1]. Octaves with L_i·r ≥ 1 are [0, 1]
        // without a search; the others cost one point search at the centre (for a leaf of the
        // sampler's lattice, a share of its block's leaf-coherent search). The intervals are
        // weighted as the sum weights the values, the mean standing in past the octave count.
        const double n = octaves(voxelSize);
        const double metric = mParams.metric == WorleyMetric::Manhattan ? std::sqrt(3.0) : 1.0;
        const double r = glm::length(0.5 * (box.max - box.min));
        const glm::dvec3 q = noiseCentre(box);
        double lo = 0, hi = 0, total = 0;
        const OctaveSchedule octaves = schedule(n);
        octaves.forEach(octaves.maxOctaves(), [&](const Octave& o) {
            double a = 0.0, b = 1.0;
            const double reach = metric * mFrequency * o.frequency * r;
            if (o.blend > 0 && reach < 1.0) {
                const double v = centreValue(q, leaf, o, voxelSize);
                a = std::max(0.0, v - reach);
                b = std::min(1.0, v + reach);
            }
            lo += o.weight * (o.blend * a + (1 - o.blend) * mMean);
            hi += o.weight * (o.blend * b + (1 - o.blend) * mMean);
            total += o.weight;
            if (highs && o.index < kMaxOctaveLimit) highs[o.index] = std::min(1.0, b + 1e-9);
        });
        if (!(total > 0)) return {mMean, mMean};
        const double margin = 1e-9;  // the rounding of the sums and of the distances
        return {std::max(0.0, lo / total - margin), std::min(1.0, hi / total + margin)};
    }

    double octaves(double voxelSize) const
    {
        return octaveCount(voxelSize * mFrequency, mFractal.maxOctaves, mFractal.octaveBias);
    }

    /// The library's schedule at lacunarity 2 (exact coordinate scaling), with the default blend
    /// edges 0.3, 0.7 whatever the compat.
    OctaveSchedule schedule(double n) const
    {
        OctaveRule rule;
        rule.lacunarity = 2.0;
        return OctaveSchedule(n, mFractal.maxOctaves, mFractal.omega, rule);
    }

    /// Octave i's point process seed (each octave its own process).
    uint32_t octaveSeed(int octave) const { return mParams.seed + uint32_t(octave) * 0x9E3779B9u; }

    /// The octave's time offset (Animation.h), its directions apart from a Perlin FBm's of the
    /// same seed.
    glm::dvec3 octaveDrift(int octave) const
    {
        return octaveTimeOffset(mFractal.seed ^ 0x68E31DA4u, octave, mFractal.time);
    }

    /// clamp(1 − F1) of octave i's process: worley(q, params with the octave's seed), whose
    /// process is built once.
    double octaveValue(const glm::dvec3& q, int octave) const
    {
        return std::clamp(
            1.0 - worleyNearest(q, 1, mParams.metric, mProcesses[size_t(octave)]).distance[0], 0.0,
            1.0);
    }

    double evaluateAt(const glm::dvec3& q, double n) const
    {
        // Full octaves below floor(n), a smoothstep-faded one, then the clamped mean.
        double sum = 0, total = 0;
        const OctaveSchedule octaves = schedule(n);
        octaves.forEach(octaves.maxOctaves(), [&](const Octave& o) {
            const double v = o.blend > 0 ? octaveValue(octavePoint(q, o), o.index) : 0.0;
            sum += o.weight * (o.blend * v + (1 - o.blend) * mMean);
            total += o.weight;
        });
        return total > 0 ? sum / total : mMean;
    }

    WorleyParams mParams;
    uint64_t mId = nextFieldId();  ///< this field among all, for the per-thread bound of bound()
    std::vector<WorleyPointProcess> mProcesses;  ///< octave i's, seed octaveSeed(i)
    FractalParams mFractal;
    double mFrequency;
    glm::dvec3 mOffset;
    double mMean = 0.5;
};

}  // namespace

FieldPtr worleyField(const WorleyParams& params, double frequency, const glm::dvec3& offset)
{
    return std::make_shared<WorleyField>(params, frequency, offset);
}

FieldPtr worleyFbmField(const WorleyParams& params, const FractalParams& fractal, double frequency,
                        const glm::dvec3& offset)
{
    return std::make_shared<WorleyFbmField>(params, fractal, frequency, offset);
}

}  // namespace vdbnoise
