// Section "lod": level-of-detail pyramids (docs/CLI.md, --lod) — what levels 0–4 cost together
// against level 0 alone, for the default cloud and a dense FBm, and how accurate each directly
// sampled level is against OpenVDB's vdb_lod run on our level 0.
//
// Cost: each level sampled alone, one thread (thread CPU time, best of rounds), with the leaves the
// sampler evaluated and the leaves the grid keeps. The kept leaves say what perfect bounds would
// leave to evaluate: a cloud's interior is tiles, so its leaves lie on its surface and a level
// holds about a quarter of the leaves of the one below (a dense volume: an eighth).

#include "Bench.h"

#include "LodTruth.h"
#include "scene/CloudRecipe.h"  // makeCloudField (lib/src, private)

#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Lod.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace vdbnoise::bench {

namespace {

constexpr double kLodCostTarget = 1.2;

struct LevelCost {
    int level = 0;
    double voxelSize = 0, octaves = 0, seconds = 0;
    uint64_t evaluated = 0, kept = 0, active = 0;
};

SamplerSettings unitCube(int res)
{
    SamplerSettings s;
    s.voxelSize = 1.0 / res;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
    s.threaded = false;
    return s;
}

/// Levels 0..last of field sampled one at a time on one thread, round after round (each level
/// once per round, at least three rounds and minSeconds of level 0 in all), the best time of each:
/// a machine whose speed drifts slows every level alike, not one level's whole measurement.
std::vector<LevelCost> levelCosts(const Field& field, const SamplerSettings& level0, int last,
                                  double minSeconds)
{
    std::vector<LevelCost> levels(size_t(last + 1));
    double levelZero = 0;
    for (int round = 0; round < 3 || levelZero < minSeconds; ++round) {
        for (int k = 0; k <= last; ++k) {
            const SamplerSettings s = lodLevelSettings(level0, k);
            SamplerStats stats;
            openvdb::FloatGrid::Ptr grid;
            const double t0 = threadCpu();
            grid = sampleField(field, s, &stats);
            const double t = threadCpu() - t0;
            LevelCost& c = levels[size_t(k)];
            if (round == 0 || t < c.seconds) c.seconds = t;
            if (k == 0) levelZero += t;
            c.level = k;
            c.voxelSize = s.voxelSize;
            c.octaves = field.octavesUsed(s.voxelSize);
            c.evaluated = stats.leavesEvaluated;
            c.kept = grid->tree().leafCount();
            c.active = grid->activeVoxelCount();
        }
        if (round > 50) break;
    }
    return levels;
}

void printCost(const std::string& name, int res, const std::vector<LevelCost>& levels, Csv& csv)
{
    std::printf("\n%s, --res %d, levels 0-%d, one thread:\n", name.c_str(), res,
                int(levels.size()) - 1);
    std::printf("%6s %8s %8s %10s %10s %10s %14s\n", "level", "voxel", "octaves", "seconds",
                "evaluated", "kept", "active voxels");
    double seconds = 0, kept = 0;
    for (const LevelCost& l : levels) {
        std::printf("%6d  1/%-5.0f %8.3f %10.4f %10llu %10llu %14llu\n", l.level, 1.0 / l.voxelSize,
                    l.octaves, l.seconds, (unsigned long long)l.evaluated,
                    (unsigned long long)l.kept, (unsigned long long)l.active);
        csv.row(name, res, l.level, l.voxelSize, l.octaves, l.seconds, l.evaluated, l.kept,
                l.active);
        seconds += l.seconds;
        kept += double(l.kept);
    }
    const double ratio = seconds / levels[0].seconds;
    std::printf(
        "levels together %.4f s = %.3fx level 0 alone (target <= %.1fx: %s); the levels' kept "
        "leaves are %.3fx level 0's (the cost with perfect bounds)\n",
        seconds, ratio, kLodCostTarget, ratio <= kLodCostTarget ? "met" : "missed",
        kept / double(levels[0].kept));
    if (levels.size() > 1 && levels[1].seconds > 0) {
        // Level K at --res R is level 0 at --res R/2^K (its voxel size and octaves), so the
        // levels cost about 1 + 1/g + 1/g² + … level 0 for a cost that grows g× per halving of
        // the voxel: at most 1.2× needs g ≥ 6 (a surface's cost grows 4×, a volume's 8×).
        std::printf("  the cost grows %.2fx from level 1 to level 0 (1.2x needs >= 6x)\n",
                    levels[0].seconds / levels[1].seconds);
    }
}

/// The accuracy table of the README: alias error per level, sampled directly against vdb_lod's
/// level made from our level 0, with the time of each.
void runLodAccuracy(const Options& o)
{
    const FieldPtr field =
        noiseField(spectral::lodFbmSpec(kGridOctaveBias), spectral::kLodFrequency);
    SamplerSettings s = unitCube(spectral::LodTruth::kRes);
    s.cutoff = -1e30f;  // dense: every voxel active, as the truth
    const double minTime = o.quick ? 0 : 0.3;
    std::vector<openvdb::FloatGrid::Ptr> ours;
    std::vector<double> oursSeconds;
    for (int k = 0; k <= 2; ++k) {
        const SamplerSettings sk = lodLevelSettings(s, k);
        openvdb::FloatGrid::Ptr grid;
        oursSeconds.push_back(bestCpuTime([&] { grid = sampleField(*field, sk); }, minTime));
        ours.push_back(grid);
    }

    // vdb_lod (libopenvdb-tools) from our level 0, named "density" as the CLI writes it.
    const std::string dir = o.out + "/lod-tmp";
    if (std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str()) != 0)
        throw std::runtime_error("cannot make " + dir);
    auto level0 = ours[0]->deepCopy();
    level0->setName("density");
    writeVdb(dir + "/level0.vdb", {level0}, WriteOptions{});
    const std::string command =
        "vdb_lod '" + dir + "/level0.vdb' '" + dir + "/lod.vdb' -range 0-2 > /dev/null 2>&1";
    const double t0 = now();
    const bool haveLod = std::system(command.c_str()) == 0;
    const double lodSeconds = now() - t0;
    std::vector<openvdb::FloatGrid::Ptr> theirs(3);
    if (haveLod) {
        openvdb::io::File file(dir + "/lod.vdb");
        file.open();
        for (int k = 0; k <= 2; ++k)
            theirs[size_t(k)] =
                openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(lodGridName("density", k)));
        file.close();
    }
    if (std::system(("rm -rf '" + dir + "'").c_str()) != 0)
        throw std::runtime_error("cannot remove " + dir);

    const spectral::LodTruth truth;
    std::printf(
        "\nalias error per level (64^3 FBm, omega 0.5, footprint 1/16 at level 0; RMS against the "
        "full-octave\nfield low-passed to the level's Nyquist, middle half of the box); time of "
        "each level sampled directly, one thread\n");
    std::printf("%6s %8s %8s %10s %12s %10s\n", "level", "voxel", "octaves", "direct", "direct s",
                "vdb_lod");
    Csv csv(o.out + "/lod_accuracy.csv",
            "level,voxel_size,octaves,direct_error,direct_seconds,"
            "vdb_lod_error,vdb_lod_seconds_levels_0_2");
    bool better = true;
    for (int k = 0; k <= 2; ++k) {
        const auto lowpass = truth.lowpass(k);
        const double h = ours[size_t(k)]->voxelSize()[0];
        const double mine = spectral::lodAliasError(*ours[size_t(k)], k, lowpass, truth.mean);
        const double them =
            haveLod ? spectral::lodAliasError(*theirs[size_t(k)], k, lowpass, truth.mean) : -1;
        if (haveLod && k > 0) better = better && mine <= them;
        std::printf("%6d  1/%-5.0f %8.3f %10.4f %12.5f %10.4f\n", k, 1.0 / h, field->octavesUsed(h),
                    mine, oursSeconds[size_t(k)], them);
        csv.row(k, h, field->octavesUsed(h), mine, oursSeconds[size_t(k)], them, lodSeconds);
    }
    if (haveLod) {
        std::printf(
            "vdb_lod levels 0-2 from level 0: %.3f s (its process, reading and writing the "
            "files); every coarse level sampled directly at least as accurate: %s\n",
            lodSeconds, better ? "met" : "missed");
    } else {
        std::printf("vdb_lod not found (Debian libopenvdb-tools): its column is -1\n");
    }
}

}  // namespace

void runLod(const Options& o)
{
    std::printf("\n== lod: LOD pyramids sampled level by level (vdbnoise --lod 0-4)\n");
    Csv csv(o.out + "/lod_cost.csv",
            "volume,res,level,voxel_size,octaves,seconds,leaves_evaluated,leaves_kept,"
            "active_voxels");
    const double minTime = o.quick ? 0 : 0.5;
    const FieldPtr cloud = makeCloudField(CloudParams{});
    for (int res : o.quick ? std::vector<int>{64} : std::vector<int>{256, 512}) {
        printCost("default cloud", res, levelCosts(*cloud, unitCube(res), o.quick ? 2 : 4, minTime),
                  csv);
    }
    NoiseSpec fbm = spectral::lodFbmSpec(kGridOctaveBias);
    const FieldPtr dense = noiseField(fbm, spectral::kLodFrequency);
    const int res = o.quick ? 32 : 256;
    SamplerSettings s = unitCube(res);
    s.cutoff = -1e30f;
    printCost("dense FBm (every voxel active)", res,
              levelCosts(*dense, s, o.quick ? 2 : 4, minTime), csv);
    runLodAccuracy(o);
}

}  // namespace vdbnoise::bench
