// vdbnoise_bench, section "sparse": what the default cloud and a thresholded FBm field save by
// skipping work (docs/NOISE.md, "Sampling into sparse grids"): sampled as is, without the octave
// early-out (evaluateLeafAbove), and without interval bounds (every leaf evaluated), one thread,
// with the grids compared voxel for voxel.

#include "Bench.h"

#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <cstdio>
#include <cstring>
#include <limits>

namespace vdbnoise::bench {

namespace {

/// The field without the octave early-out: evaluateLeafAbove is the full evaluateLeaf.
class NoEarlyOut final : public Field {
public:
    explicit NoEarlyOut(FieldPtr f) : mF(std::move(f)) {}
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mF->evaluateLeaf(leaf, out);
    }
    void evaluateLeafAbove(const LeafPoints& leaf, double, double* out) const override
    {
        mF->evaluateLeaf(leaf, out);
    }
    Interval bound(const Box& box, double h) const override { return mF->bound(box, h); }
    double octavesUsed(double h) const override { return mF->octavesUsed(h); }

private:
    FieldPtr mF;
};

/// The field with no useful bound (every leaf must be evaluated), early-out kept.
class NoBounds final : public Field {
public:
    explicit NoBounds(FieldPtr f) : mF(std::move(f)) {}
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mF->evaluateLeaf(leaf, out);
    }
    void evaluateLeafAbove(const LeafPoints& leaf, double t, double* out) const override
    {
        mF->evaluateLeafAbove(leaf, t, out);
    }
    Interval bound(const Box&, double) const override
    {
        return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    }
    double octavesUsed(double h) const override { return mF->octavesUsed(h); }

private:
    FieldPtr mF;
};

/// Whether two grids have the same active voxels with the same values (bit for bit).
bool sameGrid(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b)
{
    if (a.activeVoxelCount() != b.activeVoxelCount()) return false;
    auto acc = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it) {
        float v;
        if (!acc.probeValue(it.getCoord(), v) || std::memcmp(&v, &*it, sizeof v) != 0) return false;
    }
    return true;
}

}  // namespace

void runSparse(const Options& o)
{
    std::printf("\n== sparse: one thread, sampled as is and without each saving\n");
    std::printf("%-5s %-6s %-34s %10s %10s %9s %8s  %s\n", "res", "scene", "variant", "seconds",
                "evaluated", "leaves", "ratio", "grid");
    Csv csv(
        o.out + "/sparse.csv",
        "res,scene,variant,seconds,voxels_evaluated,leaves_evaluated,ratio_to_default,same_grid");
    // The default cloud, and a thresholded FBm field (`field --noise fbm --octaves 8 --low 0.25
    // --high 0.8`: density where FBm exceeds 0.25): most leaves end below the threshold after a
    // few octaves.
    FieldVolumeParams thresholded;
    thresholded.noise = NoiseType::FBm;
    thresholded.fractal.maxOctaves = 8;
    thresholded.low = 0.25;
    thresholded.high = 0.8;
    applyFieldDefaults(thresholded, false, false);
    for (const bool isCloud : {true, false})
        for (int res : o.quick ? std::vector<int>{32} : std::vector<int>{128, 256}) {
            SamplerSettings settings;
            settings.voxelSize = 1.0 / res;
            settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
            settings.threaded = false;
            const FieldPtr cloud = isCloud ? makeCloudField(CloudParams{})
                                           : makeNoiseVolumeField(thresholded, settings.voxelSize);
            const char* scene = isCloud ? "cloud" : "fbm>.25";
            const FieldPtr variants[] = {
                cloud, std::make_shared<NoEarlyOut>(cloud), std::make_shared<NoBounds>(cloud),
                std::make_shared<NoBounds>(std::make_shared<NoEarlyOut>(cloud))};
            const char* names[] = {"default (bounds + octave early-out)", "no octave early-out",
                                   "no interval bounds", "neither"};
            openvdb::FloatGrid::Ptr reference;
            double base = 0;
            for (int v = 0; v < 4; ++v) {
                double best = 1e300;
                SamplerStats stats;
                openvdb::FloatGrid::Ptr grid;
                for (int rep = 0; rep < (o.quick ? 1 : 5); ++rep) {
                    const double t0 = now();
                    grid = sampleField(*variants[v], settings, &stats);
                    best = std::min(best, now() - t0);
                }
                if (v == 0) reference = grid, base = best;
                const bool same = sameGrid(*grid, *reference);
                std::printf("%-5d %-6s %-34s %10.3f %10llu %9llu %7.2fx  %s\n", res, scene,
                            names[v], best, (unsigned long long)stats.voxelsEvaluated,
                            (unsigned long long)stats.leavesEvaluated, best / base,
                            same ? "identical" : "DIFFERENT");
                csv.row(res, scene, names[v], best, stats.voxelsEvaluated, stats.leavesEvaluated,
                        best / base, same ? 1 : 0);
                if (!same)
                    throw std::runtime_error(std::string("sparse: ") + names[v] +
                                             " changed the grid");
            }
        }
}

}  // namespace vdbnoise::bench
