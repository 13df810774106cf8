// Section "cloud": what can be measured of the default cloud's look (issue: clouds an artist would
// keep) — the density histogram of its active voxels and the width of its boundary in voxels —
// and how its cost grows with --res (time, active voxels, tiles). The look itself is judged on
// renders (README); these numbers say whether the interior is dense and the edge sharp.

#include "Bench.h"

#include "scene/CloudRecipe.h"  // the recipe's stages (lib/src, private)

#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdbnoise::bench {

namespace {

struct CloudLook {
    uint64_t histogram[10] = {};  ///< active voxels per tenth of the peak density
    uint64_t active = 0;
    double boundaryWidth = 0;  ///< voxels with 0.05 < d/peak < 0.95 per face of the d ≥ ½ region
};

CloudLook measureLook(const openvdb::FloatGrid& grid, double peak)
{
    CloudLook look;
    uint64_t transition = 0, faces = 0;
    auto acc = grid.getConstAccessor();
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const double d = *it / peak;
        const uint64_t n = it.getVoxelCount();
        look.active += n;
        look.histogram[std::min(9, int(d * 10))] += n;
        if (d > 0.05 && d < 0.95) transition += n;
        if (!it.isVoxelValue() || d < 0.5) continue;
        const openvdb::Coord c = it.getCoord();
        for (int a = 0; a < 3; ++a)
            for (int s = -1; s <= 1; s += 2) {
                openvdb::Coord q = c;
                q[a] += s;
                if (acc.getValue(q) / peak < 0.5) ++faces;
            }
    }
    look.boundaryWidth = faces ? double(transition) / double(faces) : 0.0;
    return look;
}

}  // namespace

namespace {

/// A number after `label` in text (0 when absent).
double statValue(const std::string& text, const std::string& label)
{
    const size_t at = text.find(label);
    return at == std::string::npos ? 0.0 : std::atof(text.c_str() + at + label.size());
}

/// The default cloud's cost stage by stage, one thread: the sampler's whole run against each of
/// the recipe's noises and its shape evaluated alone on the leaves the grid keeps, and writing.
void runCloudProfile(const Options& o)
{
    const int res = o.quick ? 64 : 256;
    SamplerSettings s;
    s.voxelSize = 1.0 / res;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
    s.threaded = false;
    const CloudParams params;
    const FieldPtr cloud = makeCloudField(params);
    SamplerStats stats;
    openvdb::FloatGrid::Ptr grid;
    const double sampler =
        bestCpuTime([&] { grid = sampleField(*cloud, s, &stats); }, o.quick ? 0 : 1.0);
    std::vector<glm::dvec3> origins;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord c = leaf->origin();  // its first voxel's centre, as the sampler has it
        origins.push_back((glm::dvec3(c.x(), c.y(), c.z()) + 0.5) * s.voxelSize);
    }
    const double voxels = double(origins.size()) * kLeafVoxels;
    // The stages as the recipe builds them (CloudRecipe.cc, default parameters, seed 0).
    WorleyParams worley;
    const FractalParams billowFractal{params.billowOmega, params.billowOctaves, kGridOctaveBias, 0,
                                      Compat::Default};
    const FractalParams detailFractal{0.5, 3, kGridOctaveBias, 7, Compat::Default};
    NoiseSpec warp;
    warp.type = NoiseType::FBm;
    warp.fractal = params.fractal;
    struct Stage {
        const char* name;
        FieldPtr field;
    };
    const Stage stages[] = {
        {"shape distance (8 spheres)", recipe::cumulusShape(0.6 + 0.5 * params.coverage).distance},
        {"billows: Worley F1 FBm",
         worleyFbmField(worley, billowFractal, params.billowFrequency, glm::dvec3(17.3))},
        {"warp: Perlin FBm", noiseField(warp, params.frequency)},
        {"erosion detail: Worley F1 FBm",
         worleyFbmField(worley, detailFractal, params.detailFrequency, glm::dvec3(-41.7))},
        {"the whole recipe (evaluateLeafAbove)", cloud}};
    std::printf(
        "\ncloud profile at %d^3, one thread: the sampler evaluated %llu leaves (%llu kept), "
        "%.3f s in all\n",
        res, (unsigned long long)stats.leavesEvaluated, (unsigned long long)origins.size(),
        sampler);
    Csv csv(o.out + "/cloud_profile.csv", "stage,seconds,ns_per_voxel_of_kept_leaves");
    double values[kLeafVoxels];
    for (const Stage& stage : stages) {
        const double t = bestCpuTime(
            [&] {
                for (const glm::dvec3& origin : origins)
                    stage.field->evaluateLeafAbove(LeafPoints{origin, s.voxelSize},
                                                   double(s.cutoff), values);
            },
            o.quick ? 0 : 0.5);
        std::printf("  %-38s %8.3f s %8.1f ns/voxel\n", stage.name, t, 1e9 * t / voxels);
        csv.row(stage.name, t, 1e9 * t / voxels);
    }
    const std::string out = o.out + "/profile-tmp.vdb";
    const double write = bestTime([&] { writeVdb(out, {grid}, WriteOptions{}); }, 0.0);
    std::remove(out.c_str());
    std::printf("  %-38s %8.3f s\n", "writing the .vdb (blosc)", write);
    csv.row("write", write, 1e9 * write / voxels);
    std::printf(
        "  (the rest of the sampler's time: the leaves it evaluated and dropped, bounds, "
        "tree building)\n");
}

/// `vdbnoise cloud ARGS --quiet --stats` through the real binary: wall seconds and the output.
double runCloudCli(const Options& o, const std::string& args, std::string& text)
{
    const std::string command = o.cli + " cloud --quiet --stats " + args;
    const auto start = std::chrono::steady_clock::now();
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) throw std::runtime_error("cannot run " + command);
    text.clear();
    char buffer[512];
    while (fgets(buffer, sizeof buffer, pipe)) text += buffer;
    if (pclose(pipe) != 0) throw std::runtime_error("failed: " + command);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The first row: the default cloud's time per active voxel written (one thread,
/// --res 384, whole process) against a naive scalar FBm-6 sample (the point API per voxel into
/// memory, as the kernels section's baseline), at many and at few voxels per cell.
void runCloudPerVoxel(const Options& o)
{
    const int res = o.quick ? 48 : 384;
    const std::string out = o.out + "/per-voxel-tmp.vdb";
    std::string text;
    // Round by round, the cloud and then both baselines, each keeping its best: a host whose
    // speed drifts during the section moves all three alike (measured apart, the ratio moved
    // by up to 0.05 between runs).
    double wall = 1e300, many = 1e300, few = 1e300;
    const Naive naive = naiveFbm6();
    const double minTime = o.quick ? 0.01 : 0.1;
    const int side = o.quick ? 16 : 64;
    for (int round = 0; round < (o.quick ? 1 : 5); ++round) {
        wall = std::min(
            wall,
            runCloudCli(o, "--threads 1 --res " + std::to_string(res) + " -o '" + out + "'", text));
        many = std::min(many, naiveNsPerVoxel(naive, side, 1.0 / 256, 2.0, minTime));
        few = std::min(few, naiveNsPerVoxel(naive, side, 1.0 / 256, 8.0, minTime));
    }
    std::remove(out.c_str());
    const double active = std::max(statValue(text, "voxels active"), 1.0);
    const double ns = 1e9 * wall / active;
    const double worst = ns / std::min(many, few);
    std::printf(
        "\ncloud per active voxel: `vdbnoise cloud --threads 1 --res %d` %.3f s wall for %.0f "
        "active "
        "voxels = %.1f ns each;\n  naive scalar FBm-6 sample %.1f ns (many voxels/cell), %.1f ns "
        "(few): %.3fx / %.3fx (target <= 0.25x: %s)\n",
        res, wall, active, ns, many, few, ns / many, ns / few, worst <= 0.25 ? "met" : "missed");
    Csv csv(o.out + "/cloud_per_voxel.csv",
            "res,wall_seconds,active_voxels,ns_per_active,naive_fbm6_many_ns,naive_fbm6_few_ns,"
            "ratio_many,ratio_few");
    csv.row(res, wall, active, ns, many, few, ns / many, ns / few);
}

/// How the default cloud's cost grows with --res, through the real binary (2 threads): wall
/// time, sampling time, active voxels and peak resident memory from `--stats`.
void runCloudGrowth(const Options& o)
{
    if (o.cli.empty()) return;
    std::printf("\ncloud growth: `vdbnoise cloud --res R --stats`, 2 threads, whole process\n");
    std::printf("%6s %10s %10s %14s %14s %12s %10s\n", "res", "wall s", "sample s", "active",
                "domain", "ns/active", "peak MiB");
    Csv csv(o.out + "/cloud_growth.csv",
            "res,wall_seconds,sampling_seconds,active_voxels,domain_voxels,ns_per_active,"
            "peak_mib");
    const std::string out = o.out + "/growth-tmp.vdb";
    for (int res : o.quick ? std::vector<int>{32, 64} : std::vector<int>{128, 256, 512, 1024}) {
        // The row (1024³) the median of three runs, on a machine whose speed varies.
        const int runs = res == 1024 ? 3 : 1;
        std::vector<std::pair<double, std::string>> results;
        for (int run = 0; run < runs; ++run) {
            std::string runText;
            const double t = runCloudCli(
                o, "--threads 2 --res " + std::to_string(res) + " -o '" + out + "'", runText);
            results.emplace_back(t, runText);
        }
        std::sort(results.begin(), results.end());
        const double wall = results[results.size() / 2].first;
        const std::string& text = results[results.size() / 2].second;
        const double active = statValue(text, "voxels active"),
                     domain = statValue(text, "voxels in domain"),
                     sampling = statValue(text, "sampling seconds"),
                     peak = statValue(text, "peak memory");
        std::printf("%6d %10.3f %10.3f %14.0f %14.0f %12.1f %10.1f\n", res, wall, sampling, active,
                    domain, 1e9 * wall / std::max(active, 1.0), peak);
        csv.row(res, wall, sampling, active, domain, 1e9 * wall / std::max(active, 1.0), peak);
        if (res == 1024) {
            std::printf(
                "default cloud --res 1024, 2 threads: %.2f s wall, median of %d (runs %.2f to "
                "%.2f s; target <= 3 s: %s)\n",
                wall, runs, results.front().first, results.back().first,
                wall <= 3.0 ? "met" : "missed");
        }
    }
    std::remove(out.c_str());
    runCloudPerVoxel(o);
}

}  // namespace

void runCloud(const Options& o)
{
    std::printf(
        "\n== cloud: the default cloud (vdbnoise cloud), sampled in this process, all threads\n");
    Csv csv(o.out + "/cloud.csv",
            "res,seconds,active_voxels,tiles,leaves_evaluated,boundary_width_voxels,"
            "hist_0,hist_1,hist_2,hist_3,hist_4,hist_5,hist_6,hist_7,hist_8,hist_9");
    std::printf("%6s %9s %12s %8s %9s %10s  %s\n", "res", "seconds", "active", "tiles", "leaves",
                "edge vox", "histogram of density/peak (tenths, % of active voxels)");
    const std::vector<int> resolutions =
        o.quick ? std::vector<int>{64, 128} : std::vector<int>{128, 256, 512};
    for (int res : resolutions) {
        const CloudParams params;
        const FieldPtr field = makeCloudField(params);
        SamplerSettings s;
        s.voxelSize = 1.0 / res;
        s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
        SamplerStats stats;
        openvdb::FloatGrid::Ptr grid;
        const double seconds =
            bestTime([&] { grid = sampleField(*field, s, &stats); }, o.quick ? 0 : 1.0);
        const CloudLook look = measureLook(*grid, params.density);
        std::printf("%6d %9.3f %12llu %8llu %9llu %10.2f ", res, seconds,
                    (unsigned long long)look.active, (unsigned long long)stats.tiles,
                    (unsigned long long)stats.leavesEvaluated, look.boundaryWidth);
        for (uint64_t h : look.histogram)
            std::printf(" %4.1f", 100.0 * double(h) / double(look.active));
        std::printf("\n");
        csv.row(res, seconds, look.active, stats.tiles, stats.leavesEvaluated, look.boundaryWidth,
                look.histogram[0], look.histogram[1], look.histogram[2], look.histogram[3],
                look.histogram[4], look.histogram[5], look.histogram[6], look.histogram[7],
                look.histogram[8], look.histogram[9]);
    }
    std::printf(
        "(edge vox: voxels between 5%% and 95%% of the peak per face of the half-peak region: the\n"
        " boundary's thickness in voxels; histogram: a dense interior puts most voxels in the last "
        "tenth)\n");

    // A frame of an animation (every fractal evolving, the wind moving the noise) against the
    // still cloud, sampled alike in this process; the target is at most 1.3x.
    const int res = o.quick ? 64 : 256;
    SamplerSettings s;
    s.voxelSize = 1.0 / res;
    s.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
    CloudParams still, frame;
    frame.fractal.time = 17.0 / 24.0;  // frame 17 at 24 fps
    frame.wind = glm::dvec3(2.0, 0.0, 0.0);
    const FieldPtr stillField = makeCloudField(still), frameField = makeCloudField(frame);
    const double a = bestTime([&] { sampleField(*stillField, s); }, o.quick ? 0 : 1.0);
    const double b = bestTime([&] { sampleField(*frameField, s); }, o.quick ? 0 : 1.0);
    std::printf(
        "animation: frame 17 (wind 2,0,0 m/s) %.3f s, still %.3f s at %d^3: %.2fx the "
        "still cloud (target <= 1.3x)\n",
        b, a, res, b / a);
    Csv frames(o.out + "/cloud_frame.csv", "res,still_seconds,frame_seconds,ratio");
    frames.row(res, a, b, b / a);
    runCloudProfile(o);
    runCloudGrowth(o);
}

}  // namespace vdbnoise::bench
