// vdbnoise_bench, section "cli": `vdbnoise field --noise fbm --octaves 6 --res 256 --frequency 2
// --compression none` against a naive scalar loop computing the same values into memory, with
// noise, tree building, page faults and file writing measured separately in a fresh child
// process, and `vdbnoise cloud` wall time.

#include "Bench.h"

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include "HeapTuning.h"  // cli/: the CLI's malloc settings, applied in the breakdown child too

#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <spawn.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

extern char** environ;

namespace vdbnoise::bench {

namespace {

/// Runs argv, returns wall seconds (throws on failure).
double runProcess(const std::vector<std::string>& args)
{
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const double t0 = now();
    pid_t pid;
    if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
        throw std::runtime_error("cannot run " + args[0]);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    const double t = now() - t0;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw std::runtime_error(args[0] + " failed");
    return t;
}

long minorFaults()
{
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_minflt;
}

/// Seconds per first touch of a fresh 4 KiB page (anonymous mmap, one write per page).
double pageFaultSeconds()
{
    const size_t bytes = size_t(64) << 20, page = size_t(sysconf(_SC_PAGE_SIZE));
    double best = 1e300;
    for (int run = 0; run < 3; ++run) {
        void* m = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m == MAP_FAILED) return 0;
        madvise(m, bytes, MADV_NOHUGEPAGE);
        char* c = static_cast<char*>(m);
        const double t0 = now();
        for (size_t i = 0; i < bytes; i += page) c[i] = 1;
        best = std::min(best, (now() - t0) / double(bytes / page));
        munmap(m, bytes);
    }
    return best;
}

std::string tempDir()
{
    char tmpl[] = "/tmp/vdbnoise_bench_XXXXXX";
    const char* d = mkdtemp(tmpl);
    if (!d) throw std::runtime_error("mkdtemp failed");
    return d;
}

/// The scene `vdbnoise field --noise fbm --octaves 6 --res N --frequency 2 --compression none`
/// builds (cli/FieldCommand.cc).
Scene cliScene(int res, const std::string& output)
{
    Scene scene;
    scene.volume.res = res;
    scene.volume.compression = Compression::None;
    scene.volume.output = output;
    FieldVolumeParams field;
    field.frequency = 2.0;
    field.noise = NoiseType::FBm;
    field.fractal.maxOctaves = 6;
    applyFieldDefaults(field, false, false);  // the bias the CLI gives FBm
    scene.params = field;
    return scene;
}

/// Seconds of a naive scalar loop computing the CLI's values (the FBm float point API, mapped to
/// density) into a fresh array, one thread.
double naiveFieldSeconds(int res)
{
    const Scene scene = cliScene(res, "unused.vdb");
    const double h = 1.0 / res;
    const FieldPtr field = makeNoiseVolumeField(std::get<FieldVolumeParams>(scene.params), h);
    const double n = field->octavesUsed(h);
    const FractalParams fp = std::get<FieldVolumeParams>(scene.params).fractal;
    const double naiveStart = now();
    {
        std::vector<float> values(size_t(res) * res * res);
        size_t idx = 0;
        for (int i = 0; i < res; ++i)
            for (int j = 0; j < res; ++j)
                for (int k = 0; k < res; ++k) {
                    const glm::dvec3 p = (glm::dvec3(i, j, k) + 0.5) * h * 2.0;
                    const double v = fbmOctaves<float>(p, n, fp);
                    values[idx++] = float(std::clamp((v + 0.6) / 1.2, 0.0, 1.0));
                }
        volatile float sink = values[values.size() / 3];
        (void)sink;
    }
    return now() - naiveStart;
}

/// Median wall time of reps runs of a command.
double medianWall(int reps, const std::vector<std::string>& args)
{
    std::vector<double> walls;
    for (int r = 0; r < reps; ++r) walls.push_back(runProcess(args));
    std::sort(walls.begin(), walls.end());
    return walls[walls.size() / 2];
}

/// The breakdown, from a fresh child process (`self --cli-child`), with the CLI's heap settings
/// (tuned) or glibc's defaults.
std::map<std::string, double> childBreakdown(const char* self, int res, const std::string& dir,
                                             bool tuned)
{
    std::map<std::string, double> child;
    const std::string outFile = dir + "/child.txt";
    const std::string cmd = std::string(tuned ? "" : "VDBNOISE_HEAP_TUNING=0 ") + "'" + self +
                            "' --cli-child " + std::to_string(res) + " '" + dir + "' > '" +
                            outFile + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the breakdown child failed");
    std::ifstream in(outFile);
    std::string key;
    double value;
    while (in >> key >> value) child[key] = value;
    return child;
}

/// What runCli measured.
struct CliTimes {
    int reps = 1;
    double naive = 0, cliWall = -1, cloudWall = -1;
    std::map<std::string, double> child, untuned;  // childBreakdown tuned and not
};

/// Prints the breakdown and writes cli.csv's rows.
void reportCli(const Options& o, CliTimes& t, Csv& csv)
{
    std::map<std::string, double>& child = t.child;
    std::map<std::string, double>& untuned = t.untuned;
    const double naive = t.naive, cliWall = t.cliWall, cloudWall = t.cloudWall;
    const int reps = t.reps;
    // Page faults: first touch of the sampler's memory, measured in one thread; the sampler
    // touches it from every thread, so its wall-time share is that over the thread count.
    const double threads = std::max(1u, std::thread::hardware_concurrency());
    const double faultSeconds = child["touch"];
    const double tree = std::max(0.0, child["sampler"] - child["noise"] - faultSeconds / threads);
    std::printf("naive scalar loop (1 thread, FBm float point API into memory)  %8.3f s\n", naive);
    const double speedup = cliWall > 0 ? naive / cliWall : 0.0;
    std::printf(
        "vdbnoise field, wall time of the binary (median of %d)           %8.3f s   -> %.1fx "
        "faster (target >= 20x: %s)\n",
        reps, cliWall, speedup, speedup >= 20.0 ? "met" : "missed");
    std::printf("  fresh process: noise (2 threads)                               %8.3f s\n",
                child["noise"]);
    std::printf("                 sampler (noise + tree + page faults)            %8.3f s\n",
                child["sampler"]);
    std::printf(
        "                 page faults: first touch of %.0f MiB, one thread   %8.3f s (%.0f "
        "faults)\n",
        child["memory"] / (1 << 20), faultSeconds, child["faults"]);
    std::printf("                 tree building (sampler - noise - faults/threads) %8.3f s\n",
                tree);
    const double untunedFaults = untuned["touch"];
    std::printf(
        "                 (glibc's default heap: sampler %.3f s; first touch %.3f s, %.0f faults"
        " of %.1f us)\n",
        untuned["sampler"], untunedFaults, untuned["faults"], untuned["per_fault"] * 1e6);
    std::printf("                 file writing (%.1f MiB, uncompressed, fsync)     %8.3f s\n",
                child["bytes"] / (1 << 20), child["write"]);
    std::printf("vdbnoise cloud (default, res %s), wall time                     %8.3f s\n",
                o.quick ? "32" : "128", cloudWall);
    csv.row("naive_scalar_loop", naive,
            "1 thread, fbmOctaves<float> per voxel into std::vector<float>");
    csv.row(
        "cli_field_wall", cliWall,
        "vdbnoise field --noise fbm --octaves 6 --res N --frequency 2 --compression none (median)");
    csv.row("speedup_vs_naive", cliWall > 0 ? naive / cliWall : 0.0, "ratio");
    csv.row("noise", child["noise"], "leaf evaluation only, 2 threads, fresh process");
    csv.row("sampler_total", child["sampler"], "sampleField on fresh memory, 2 threads");
    csv.row("page_faults", faultSeconds,
            "first touch of the sampler's memory, one thread (" +
                std::to_string(long(child["faults"])) + " minor faults in the sampler)");
    csv.row("tree_building", tree, "sampler - noise - page faults / threads");
    csv.row("sampler_default_heap", untuned["sampler"],
            "sampleField with glibc's default heap settings");
    csv.row("page_faults_default_heap", untunedFaults,
            "first touch with glibc's default heap (" + std::to_string(long(untuned["faults"])) +
                " minor faults in the sampler)");
    csv.row("file_writing", child["write"],
            "writeVdb uncompressed (serialise, content hash, fsync, rename)");
    csv.row("cli_cloud_wall", cloudWall, "vdbnoise cloud --res 128 (defaults, median)");
}

}  // namespace

/// The CLI's work in a fresh process (so that the leaves land on fresh pages, as in the CLI),
/// phase by phase; prints "name seconds" lines for the parent.
int cliChild(int res, const std::string& dir)
{
    vdbnoise::cli::tuneHeapForVolumes();  // as cli/main.cc does (VDBNOISE_HEAP_TUNING=0: off)
    openvdb::initialize();
    const Scene scene = cliScene(res, dir + "/child.vdb");
    const FieldPtr field =
        makeNoiseVolumeField(std::get<FieldVolumeParams>(scene.params), 1.0 / res);
    SamplerSettings settings;
    settings.voxelSize = 1.0 / res;
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(res - 1));
    // Noise alone: every leaf evaluated into one scratch array per thread (no new memory).
    std::vector<openvdb::Coord> origins;
    for (int x = 0; x < res; x += 8)
        for (int y = 0; y < res; y += 8)
            for (int z = 0; z < res; z += 8) origins.emplace_back(x, y, z);
    const auto noiseOnly = [&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size(), 8), [&](const auto& r) {
            double values[kLeafVoxels];
            for (size_t i = r.begin(); i != r.end(); ++i) {
                const openvdb::Coord& c = origins[i];
                field->evaluateLeafAbove(
                    LeafPoints{(glm::dvec3(c.x(), c.y(), c.z()) + 0.5) * settings.voxelSize,
                               settings.voxelSize},
                    double(settings.cutoff), values);
            }
        });
    };
    const double noise = bestTime(noiseOnly, 0.3);
    // The sampler once, on fresh memory, counting its page faults.
    const long f0 = minorFaults();
    const double t0 = now();
    SamplerStats stats;
    openvdb::FloatGrid::Ptr grid = sampleField(*field, settings, &stats);
    const double sampler = now() - t0;
    const long faults = minorFaults() - f0;
    // What first touching that much fresh heap costs with the same malloc settings (one thread,
    // 16 MiB blocks as the leaves come from the heap, not from separate mappings).
    double touch = 0;
    {
        std::vector<char*> blocks;
        const size_t block = size_t(16) << 20, page = size_t(sysconf(_SC_PAGE_SIZE));
        const double t2 = now();
        for (size_t done = 0; done < stats.memoryEstimate; done += block) {
            char* b = static_cast<char*>(std::malloc(block));
            for (size_t i = 0; i < block; i += page) b[i] = 1;
            blocks.push_back(b);
        }
        touch = now() - t2;
        for (char* b : blocks) std::free(b);
    }
    grid->setName("density");
    WriteOptions wo;
    wo.compression = Compression::None;
    const double t1 = now();
    writeVdb(scene.volume.output, {grid}, wo);
    const double write = now() - t1;
    struct stat st {};
    stat(scene.volume.output.c_str(), &st);
    const double perFault = pageFaultSeconds();
    std::printf(
        "noise %.6f\nsampler %.6f\nfaults %ld\nper_fault %.9f\ntouch %.6f\nmemory %lld\nwrite "
        "%.6f\nbytes %lld\n",
        noise, sampler, faults, perFault, touch, (long long)stats.memoryEstimate, write,
        (long long)st.st_size);
    return 0;
}

void runCli(const Options& o, const char* self)
{
    const int res = o.quick ? 32 : 256;
    CliTimes t;
    t.reps = o.quick ? 1 : 5;
    const std::string dir = tempDir();
    std::printf(
        "\n== cli: vdbnoise field --noise fbm --octaves 6 --res %d --frequency 2 --compression "
        "none\n",
        res);
    Csv csv(o.out + "/cli.csv", "item,seconds,note");
    t.naive = naiveFieldSeconds(res);
    // The real binary, wall time (median).
    if (!o.cli.empty()) {
        t.cliWall = medianWall(t.reps, {o.cli, "field", "--noise", "fbm", "--octaves", "6", "--res",
                                        std::to_string(res), "--frequency", "2", "--compression",
                                        "none", "--quiet", "-o", dir + "/field.vdb"});
        t.cloudWall = medianWall(t.reps, {o.cli, "cloud", "--quiet", "--res",
                                          o.quick ? "32" : "128", "-o", dir + "/cloud.vdb"});
    }
    // The breakdown, in a fresh child process, with the CLI's heap settings and without.
    t.child = childBreakdown(self, res, dir, true);
    t.untuned = childBreakdown(self, res, dir, false);
    reportCli(o, t, csv);
    if (std::system(("rm -rf '" + dir + "'").c_str()) != 0)
        std::fprintf(stderr, "cannot remove %s\n", dir.c_str());
}

}  // namespace vdbnoise::bench
