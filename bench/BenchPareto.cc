// Run time against error for the grid kernels (DESIGN §3–4; the Pareto front in the README).
//
// Sections (all by default; --sections a,b,... picks some):
//   kernels  ns per voxel per core, evaluated into VDB leaf buffers on a 256³ grid, for Perlin,
//            FBm-6 and Worley F1 at two frequencies (many and few voxels per lattice cell), each
//            with the ratio to a naive scalar loop (the point API per voxel into memory) run in
//            this process, for every instruction set               -> kernels.csv
//   cli      `vdbnoise field --noise fbm --octaves 6 --res 256 --frequency 2 --compression none`:
//            wall time of the real binary against a naive scalar loop computing the same values
//            into memory, with noise, tree building, page faults and file writing measured
//            separately in process; and `vdbnoise cloud` wall time    -> cli.csv
//   pareto   for Perlin, FBm, turbulence and Worley F1 and each configuration (float or double
//            kernel, SIMD or scalar, octave clamping off / pbrt's rule / biased rules, fewer
//            octaves, 1/8/27 samples per voxel): ns per voxel and the errors (a) against the double
//            kernel, (b) the alias error of DESIGN §3, (c) against a box filter of each voxel
//                                                                       -> pareto.csv
//   bias     the octave-count bias −0.5 … +2.5 for ω ∈ {0.5, 0.7, 0.85}  -> bias_search.csv
//   sparse   what the default cloud saves by skipping: sampled as is, without the octave
//            early-out (evaluateLeafAbove), and without interval bounds (every leaf evaluated),
//            one thread, with the grids compared voxel for voxel              -> sparse.csv
//
// The alias error: truth = the full-octave field (8 octaves, double kernel) sampled 4× finer per
// axis over the grid plus a margin, windowed in the margin, low-passed to the grid's Nyquist by a
// 3-D FFT (every wavenumber above it set to zero), and taken at the voxel centres; error =
// RMS(grid − truth) / RMS(truth) over the grid. Timings are single-threaded unless stated, and
// every ratio compares runs of this one process. --quick runs tiny sizes (the ctest smoke test).

#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/noise/Worley.h"
#include "vdbnoise/detail/LeafKernels.h"

#include "HeapTuning.h"  // cli/: the CLI's malloc settings, applied in the breakdown child too

#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <spawn.h>
#include <sstream>
#include <string>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace {

using namespace vdbnoise;
using detail::KernelIsa;
using LeafT = openvdb::FloatTree::LeafNodeType;

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// CPU time of the calling thread: single-threaded timings on a shared machine count only the
/// cycles this thread got.
double threadCpu()
{
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

/// Smallest time of f (by clock) over runs that together take at least minSeconds (≥ 2 runs).
template <typename F>
double bestOf(F&& f, double minSeconds, double (*clock)())
{
    double best = 1e300, total = 0;
    for (int run = 0; run < 2 || total < minSeconds; ++run) {
        const double t0 = clock();
        f();
        const double dt = clock() - t0;
        best = std::min(best, dt);
        total += dt;
        if (run > 200) break;
    }
    return best;
}

/// Wall time (threaded work, processes).
template <typename F>
double bestTime(F&& f, double minSeconds)
{
    return bestOf(f, minSeconds, now);
}

/// Thread CPU time (single-threaded kernels).
template <typename F>
double bestCpuTime(F&& f, double minSeconds)
{
    return bestOf(f, minSeconds, threadCpu);
}

struct Options {
    bool quick = false;
    std::string out = "bench/results";
    std::string cli;
    std::set<std::string> sections{"kernels", "cli", "pareto", "bias", "sparse"};
};

// -------------------------------------------------------------------------------------------------
// Writing leaves: the sampler's per-leaf work (evaluate, pack into the buffer and value mask)
// without the tree walk, on leaves allocated and touched beforehand.

struct LeafSet {
    std::vector<std::unique_ptr<LeafT>> leaves;
    std::vector<glm::dvec3> origins;  // world centre of voxel (0, 0, 0) of each leaf
    double h = 1.0;
};

/// The leaves of [0, res)³ in index space, voxel size h in "world" = noise space × 1/frequency.
LeafSet makeLeaves(int res, double h, const glm::dvec3& offset = glm::dvec3(0.0))
{
    LeafSet set;
    set.h = h;
    for (int x = 0; x < res; x += 8)
        for (int y = 0; y < res; y += 8)
            for (int z = 0; z < res; z += 8) {
                set.leaves.push_back(std::make_unique<LeafT>(openvdb::Coord(x, y, z), 0.0f, false));
                set.origins.push_back(offset + (glm::dvec3(x, y, z) + 0.5) * h);
            }
    return set;
}

/// Evaluates field into every leaf of set (single thread); returns seconds.
double fillLeaves(const Field& field, LeafSet& set)
{
    const detail::LeafKernelTable& k = detail::leafKernels();
    const double t0 = threadCpu();
    double values[kLeafVoxels];
    for (size_t i = 0; i < set.leaves.size(); ++i) {
        field.evaluateLeaf(LeafPoints{set.origins[i], set.h}, values);
        uint64_t words[8];
        LeafT& leaf = *set.leaves[i];
        k.packLeaf(values, -3.0e38f, leaf.buffer().data(), words);
        for (openvdb::Index w = 0; w < 8; ++w) leaf.getValueMask().getWord<openvdb::Index64>(w) = words[w];
    }
    return threadCpu() - t0;
}

double nsPerVoxel(double seconds, size_t voxels) { return 1e9 * seconds / double(voxels); }

// -------------------------------------------------------------------------------------------------
// Naive scalar baselines: the point API voxel by voxel into a float array.

struct Naive {
    std::function<float(const glm::dvec3&)> value;  // at a noise-space point
};

double naiveNsPerVoxel(const Naive& naive, int res, double h, double frequency, double minSeconds)
{
    std::vector<float> out(size_t(res) * res * res);
    const double t = bestCpuTime(
        [&] {
            size_t n = 0;
            for (int i = 0; i < res; ++i)
                for (int j = 0; j < res; ++j)
                    for (int k = 0; k < res; ++k) {
                        const glm::dvec3 p = (glm::dvec3(i, j, k) + 0.5) * h * frequency;
                        out[n++] = naive.value(p);
                    }
        },
        minSeconds);
    volatile float sink = out[out.size() / 2];
    (void)sink;
    return nsPerVoxel(t, out.size());
}

// -------------------------------------------------------------------------------------------------
// CSV output

class Csv {
public:
    Csv(const std::string& path, const std::string& header) : mOut(path), mPath(path)
    {
        if (!mOut) throw std::runtime_error("cannot write " + path);
        mOut << header << "\n";
    }
    template <typename... T>
    void row(const T&... v)
    {
        std::ostringstream o;
        o.precision(6);
        bool first = true;
        ((o << (first ? "" : ",") << field(v), first = false), ...);
        mOut << o.str() << "\n";
        mOut.flush();
    }
    const std::string& path() const { return mPath; }

private:
    template <typename T>
    static const T& field(const T& v)
    {
        return v;
    }
    /// Text quoted (RFC 4180) when it holds a comma or a quote.
    static std::string field(const std::string& v)
    {
        if (v.find_first_of(",\"") == std::string::npos) return v;
        std::string q = "\"";
        for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
        return q + "\"";
    }
    static std::string field(const char* v) { return field(std::string(v)); }
    template <size_t N>
    static std::string field(const char (&v)[N])
    {
        return field(std::string(v));
    }

    std::ofstream mOut;
    std::string mPath;
};

std::vector<KernelIsa> isas()
{
    std::vector<KernelIsa> v;
    for (KernelIsa isa : {KernelIsa::Avx512, KernelIsa::Avx2, KernelIsa::Sse2, KernelIsa::Scalar}) {
        if (detail::kernelIsaSupported(isa)) v.push_back(isa);
    }
    return v;
}

// -------------------------------------------------------------------------------------------------
// Section: kernels

struct KernelCase {
    std::string name, regime;
    FieldPtr field;
    Naive naive;
    double frequency;
    double octaves;
};

NoiseSpec fbmSpec(int octaves, double bias, double omega = 0.5, NoiseType type = NoiseType::FBm)
{
    NoiseSpec s;
    s.type = type;
    s.fractal.maxOctaves = octaves;
    s.fractal.octaveBias = bias;
    s.fractal.omega = omega;
    return s;
}

void runKernels(const Options& o)
{
    const int res = o.quick ? 32 : 256, naiveRes = o.quick ? 16 : 64;
    const double h = 1.0 / res, minTime = o.quick ? 0.01 : 0.3;
    std::vector<KernelCase> cases;
    const auto perlinCase = [&](double f, const char* regime) {
        NoiseSpec s;
        s.type = NoiseType::Perlin;
        cases.push_back({"perlin", regime, noiseField(s, f), {[](const glm::dvec3& p) { return perlin<float>(p); }}, f, 1});
    };
    const auto fbmCase = [&](double f, const char* regime) {
        // Six octaves whatever the footprint (bias 10 saturates the count at --octaves 6).
        const NoiseSpec s = fbmSpec(6, 10.0);
        const FractalParams fp = s.fractal;
        cases.push_back({"fbm6", regime, noiseField(s, f),
                         {[fp](const glm::dvec3& p) { return fbmOctaves<float>(p, 6.0, fp); }}, f, 6});
    };
    const auto worleyCase = [&](double f, const char* regime) {
        WorleyParams w;
        cases.push_back({"worley_f1", regime, worleyField(w, f),
                         {[w](const glm::dvec3& p) { return float(worley(p, w)); }}, f, 1});
    };
    perlinCase(2.0, "many: 128 voxels/cell");
    perlinCase(128.0, "few: 2 voxels/cell");
    fbmCase(2.0, "many: 128..4 voxels/cell");
    fbmCase(8.0, "few: 32..1 voxels/cell");
    worleyCase(4.0, "many: 64 voxels/cube");
    worleyCase(64.0, "few: 4 voxels/cube");

    Csv csv(o.out + "/kernels.csv",
            "noise,regime,frequency,octaves,isa,ns_per_voxel,naive_ns_per_voxel,speedup_vs_naive,res");
    std::printf("\n== kernels: ns/voxel/core into VDB leaves, %d^3 (naive: point API per voxel, %d^3)\n",
                res, naiveRes);
    std::printf("%-10s %-26s %-7s %10s %10s %8s  %s\n", "noise", "regime", "isa", "ns/voxel", "naive", "ratio",
                "issue target (widest isa)");
    // The targets, ns per voxel per core on the widest instruction set.
    const std::map<std::string, double> targets = {{"perlin", 0.5}, {"fbm6", 2.5}, {"worley_f1", 8.0}};
    LeafSet leaves = makeLeaves(res, h);
    const size_t voxels = leaves.leaves.size() * kLeafVoxels;
    const KernelIsa saved = detail::activeKernelIsa();
    const std::vector<KernelIsa> order = isas();  // widest first
    for (const KernelCase& c : cases) {
        const double naive = naiveNsPerVoxel(c.naive, naiveRes, h, c.frequency, minTime);
        for (KernelIsa isa : order) {
            detail::setKernelIsa(isa);
            const double t = bestCpuTime([&] { fillLeaves(*c.field, leaves); }, minTime);
            const double ns = nsPerVoxel(t, voxels);
            std::string target;
            if (isa == order.front() && targets.count(c.name)) {
                const double goal = targets.at(c.name);
                char text[64];
                std::snprintf(text, sizeof text, "<= %.1f: %s", goal, ns <= goal ? "met" : "missed");
                target = text;
            }
            std::printf("%-10s %-26s %-7s %10.3f %10.2f %7.1fx  %s\n", c.name.c_str(), c.regime.c_str(),
                        detail::kernelIsaName(isa), ns, naive, naive / ns, target.c_str());
            csv.row(c.name, c.regime, c.frequency, c.octaves, detail::kernelIsaName(isa), ns, naive,
                    naive / ns, res);
        }
    }
    detail::setKernelIsa(saved);
}

// -------------------------------------------------------------------------------------------------
// Section: cli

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
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error(args[0] + " failed");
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

/// The CLI's work in a fresh process (so that the leaves land on fresh pages, as in the CLI),
/// phase by phase; prints "name seconds" lines for the parent.
int cliChild(int res, const std::string& dir)
{
    vdbnoise::cli::tuneHeapForVolumes();  // as cli/main.cc does (VDBNOISE_HEAP_TUNING=0: off)
    openvdb::initialize();
    const Scene scene = cliScene(res, dir + "/child.vdb");
    const FieldPtr field = makeNoiseVolumeField(std::get<FieldVolumeParams>(scene.params));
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
                    LeafPoints{(glm::dvec3(c.x(), c.y(), c.z()) + 0.5) * settings.voxelSize, settings.voxelSize},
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
    std::printf("noise %.6f\nsampler %.6f\nfaults %ld\nper_fault %.9f\ntouch %.6f\nmemory %lld\nwrite %.6f\nbytes %lld\n",
                noise, sampler, faults, perFault, touch, (long long)stats.memoryEstimate, write,
                (long long)st.st_size);
    return 0;
}

void runCli(const Options& o, const char* self)
{
    const int res = o.quick ? 32 : 256;
    const int reps = o.quick ? 1 : 5;
    const std::string dir = tempDir();
    std::printf("\n== cli: vdbnoise field --noise fbm --octaves 6 --res %d --frequency 2 --compression none\n", res);
    Csv csv(o.out + "/cli.csv", "item,seconds,note");
    const Scene scene = cliScene(res, dir + "/unused.vdb");
    const FieldPtr field = makeNoiseVolumeField(std::get<FieldVolumeParams>(scene.params));
    const double h = 1.0 / res;
    const double n = field->octavesUsed(h);

    // Naive scalar loop: the same values (the FBm float point API, mapped to density) into a
    // fresh array, one thread.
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
    const double naive = now() - naiveStart;

    // The real binary, wall time (median).
    double cliWall = -1, cloudWall = -1;
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    if (!o.cli.empty()) {
        std::vector<double> walls;
        for (int r = 0; r < reps; ++r) {
            walls.push_back(runProcess({o.cli, "field", "--noise", "fbm", "--octaves", "6", "--res",
                                        std::to_string(res), "--frequency", "2", "--compression",
                                        "none", "--quiet", "-o", dir + "/field.vdb"}));
        }
        cliWall = median(walls);
        walls.clear();
        for (int r = 0; r < reps; ++r) {
            walls.push_back(runProcess({o.cli, "cloud", "--quiet", "--res", o.quick ? "32" : "128",
                                        "-o", dir + "/cloud.vdb"}));
        }
        cloudWall = median(walls);
    }

    // The breakdown, in a fresh child process, with the CLI's heap settings and without.
    const auto breakdown = [&](bool tuned) {
        std::map<std::string, double> child;
        const std::string outFile = dir + "/child.txt";
        const std::string cmd = std::string(tuned ? "" : "VDBNOISE_HEAP_TUNING=0 ") + "'" + self +
                                "' --cli-child " + std::to_string(res) + " '" + dir + "' > '" + outFile + "'";
        if (std::system(cmd.c_str()) != 0) throw std::runtime_error("the breakdown child failed");
        std::ifstream in(outFile);
        std::string key;
        double value;
        while (in >> key >> value) child[key] = value;
        return child;
    };
    std::map<std::string, double> child = breakdown(true);
    std::map<std::string, double> untuned = breakdown(false);
    // Page faults: first touch of the sampler's memory, measured in one thread; the sampler
    // touches it from every thread, so its wall-time share is that over the thread count.
    const double threads = std::max(1u, std::thread::hardware_concurrency());
    const double faultSeconds = child["touch"];
    const double tree = std::max(0.0, child["sampler"] - child["noise"] - faultSeconds / threads);
    std::printf("naive scalar loop (1 thread, FBm float point API into memory)  %8.3f s\n", naive);
    std::printf("vdbnoise field, wall time of the binary (median of %d)           %8.3f s   -> %.1fx faster\n",
                reps, cliWall, cliWall > 0 ? naive / cliWall : 0.0);
    std::printf("  fresh process: noise (2 threads)                               %8.3f s\n", child["noise"]);
    std::printf("                 sampler (noise + tree + page faults)            %8.3f s\n", child["sampler"]);
    std::printf("                 page faults: first touch of %.0f MiB, one thread   %8.3f s (%.0f faults)\n",
                child["memory"] / (1 << 20), faultSeconds, child["faults"]);
    std::printf("                 tree building (sampler - noise - faults/threads) %8.3f s\n", tree);
    const double untunedFaults = untuned["touch"];
    std::printf("                 (glibc's default heap: sampler %.3f s; first touch %.3f s, %.0f faults"
                " of %.1f us)\n",
                untuned["sampler"], untunedFaults, untuned["faults"], untuned["per_fault"] * 1e6);
    std::printf("                 file writing (%.1f MiB, uncompressed, fsync)     %8.3f s\n",
                child["bytes"] / (1 << 20), child["write"]);
    std::printf("vdbnoise cloud (default, res %s), wall time                     %8.3f s\n",
                o.quick ? "32" : "128", cloudWall);
    csv.row("naive_scalar_loop", naive, "1 thread, fbmOctaves<float> per voxel into std::vector<float>");
    csv.row("cli_field_wall", cliWall, "vdbnoise field --noise fbm --octaves 6 --res N --frequency 2 --compression none (median)");
    csv.row("speedup_vs_naive", cliWall > 0 ? naive / cliWall : 0.0, "ratio");
    csv.row("noise", child["noise"], "leaf evaluation only, 2 threads, fresh process");
    csv.row("sampler_total", child["sampler"], "sampleField on fresh memory, 2 threads");
    csv.row("page_faults", faultSeconds,
            "first touch of the sampler's memory, one thread (" + std::to_string(long(child["faults"])) +
                " minor faults in the sampler)");
    csv.row("tree_building", tree, "sampler - noise - page faults / threads");
    csv.row("sampler_default_heap", untuned["sampler"], "sampleField with glibc's default heap settings");
    csv.row("page_faults_default_heap", untunedFaults,
            "first touch with glibc's default heap (" + std::to_string(long(untuned["faults"])) +
                " minor faults in the sampler)");
    csv.row("file_writing", child["write"], "writeVdb uncompressed (serialise, content hash, fsync, rename)");
    csv.row("cli_cloud_wall", cloudWall, "vdbnoise cloud --res 128 (defaults, median)");
    if (std::system(("rm -rf '" + dir + "'").c_str()) != 0) std::fprintf(stderr, "cannot remove %s\n", dir.c_str());
}

// -------------------------------------------------------------------------------------------------
// FFT (iterative radix-2, in place) for the band-limited truth

class Fft {
public:
    explicit Fft(int n) : mN(n), mRev(size_t(n)), mTw(size_t(n / 2))
    {
        int bits = 0;
        while ((1 << bits) < n) ++bits;
        for (int i = 0; i < n; ++i) {
            int r = 0;
            for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
            mRev[size_t(i)] = r;
        }
        for (int i = 0; i < n / 2; ++i) mTw[size_t(i)] = std::polar(1.0, -2.0 * M_PI * i / n);
    }

    void operator()(std::complex<double>* a, bool inverse) const
    {
        for (int i = 0; i < mN; ++i)
            if (i < mRev[size_t(i)]) std::swap(a[i], a[mRev[size_t(i)]]);
        for (int len = 2; len <= mN; len <<= 1) {
            const int step = mN / len;
            for (int i = 0; i < mN; i += len) {
                for (int j = 0; j < len / 2; ++j) {
                    std::complex<double> w = mTw[size_t(j * step)];
                    if (inverse) w = std::conj(w);
                    const std::complex<double> u = a[i + j], v = a[i + j + len / 2] * w;
                    a[i + j] = u + v;
                    a[i + j + len / 2] = u - v;
                }
            }
        }
        if (inverse)
            for (int i = 0; i < mN; ++i) a[i] /= double(mN);
    }

private:
    int mN;
    std::vector<int> mRev;
    std::vector<std::complex<double>> mTw;
};

/// 3-D FFT of an n³ array (x slowest, z fastest), lines threaded.
void fft3(std::vector<std::complex<double>>& data, int n, bool inverse)
{
    const Fft fft(n);
    const size_t N = size_t(n);
    for (int axis = 0; axis < 3; ++axis) {
        const size_t stride = axis == 0 ? N * N : axis == 1 ? N : 1;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, N * N, 64), [&](const auto& r) {
            std::vector<std::complex<double>> line(N);
            for (size_t l = r.begin(); l != r.end(); ++l) {
                // The line's other two indices.
                const size_t a = l / N, b = l % N;
                size_t base;
                if (axis == 0) base = a * N + b;
                else if (axis == 1) base = a * N * N + b;
                else base = (a * N + b) * N;
                for (size_t i = 0; i < N; ++i) line[i] = data[base + i * stride];
                fft(line.data(), inverse);
                for (size_t i = 0; i < N; ++i) data[base + i * stride] = line[i];
            }
        });
    }
}

// -------------------------------------------------------------------------------------------------
// Section: pareto / bias

/// A scenario: a noise over a G³ grid of voxel size `footprint` in noise space.
struct Scenario {
    std::string mode;  // perlin, fbm, turbulence, worley_f1
    double omega = 0.5;
    double footprint = 1.0 / 16;
    int maxOctaves = 8;
};

/// The geometry of the error grids.
struct ErrorGrid {
    int G = 32;       // voxels per axis of the measured grid
    int M = 16;       // margin voxels per side for the FFT
    int fine = 4;     // truth samples per voxel and axis
    glm::dvec3 x0{10.37, -3.61, 5.13};  // noise-space centre of voxel (0, 0, 0)
    int n() const { return fine * (G + 2 * M); }
};

/// The truth of a scenario: ideally band-limited and box-filtered values at the G³ voxels.
struct Truth {
    std::vector<double> lowpass, box;
    double rms = 0;
};

/// The full-octave field of a scenario (every octave up to maxOctaves, whatever the footprint),
/// on the float grid kernel (within 2.5e-6 of the double kernel, far below any alias error).
FieldPtr fullField(const Scenario& s)
{
    if (s.mode == "worley_f1") return worleyField(WorleyParams{}, 1.0);
    NoiseSpec spec;
    spec.type = s.mode == "perlin" ? NoiseType::Perlin : s.mode == "fbm" ? NoiseType::FBm : NoiseType::Turbulence;
    spec.fractal.omega = s.omega;
    spec.fractal.maxOctaves = s.maxOctaves;
    spec.fractal.octaveBias = 1000.0;
    return noiseField(spec, 1.0);
}

Truth makeTruth(const Scenario& s, const ErrorGrid& g)
{
    const int n = g.n();
    const size_t N = size_t(n);
    const double d = s.footprint / g.fine;  // fine spacing
    const glm::dvec3 start = g.x0 - double(g.M) * s.footprint;
    std::vector<std::complex<double>> data(N * N * N);
    const FieldPtr field = fullField(s);
    const size_t L = N / 8;  // fine leaves per axis
    tbb::parallel_for(tbb::blocked_range<size_t>(0, L * L * L, 4), [&](const auto& r) {
        double values[kLeafVoxels];
        for (size_t l = r.begin(); l != r.end(); ++l) {
            const size_t a = 8 * (l / (L * L)), b = 8 * ((l / L) % L), c = 8 * (l % L);
            field->evaluateLeaf(LeafPoints{start + d * glm::dvec3(double(a), double(b), double(c)), d}, values);
            for (int v = 0; v < kLeafVoxels; ++v) {
                data[((a + size_t(v >> 6)) * N + b + size_t((v >> 3) & 7)) * N + c + size_t(v & 7)] = values[v];
            }
        }
    });
    Truth t;
    const size_t G = size_t(g.G);
    t.box.resize(G * G * G);
    t.lowpass.resize(G * G * G);
    const auto centre = [&](size_t v) { return size_t(g.fine) * (size_t(g.M) + v); };
    // Box filter of each voxel: trapezoid rule over the fine samples spanning it.
    const int half = g.fine / 2;
    for (size_t a = 0; a < G; ++a)
        for (size_t b = 0; b < G; ++b)
            for (size_t c = 0; c < G; ++c) {
                double sum = 0, wsum = 0;
                for (int u = -half; u <= half; ++u)
                    for (int v = -half; v <= half; ++v)
                        for (int w = -half; w <= half; ++w) {
                            const double wt = (std::abs(u) == half ? 0.5 : 1.0) * (std::abs(v) == half ? 0.5 : 1.0) *
                                              (std::abs(w) == half ? 0.5 : 1.0);
                            sum += wt * data[((centre(a) + u) * N + centre(b) + v) * N + centre(c) + w].real();
                            wsum += wt;
                        }
                t.box[(a * G + b) * G + c] = sum / wsum;
            }
    // Window the margin (mean removed, raised cosine over its outer half) so the periodic FFT
    // sees no jump at the box edge, then zero every wavenumber above the grid's Nyquist.
    double mean = 0;
    for (const auto& v : data) mean += v.real();
    mean /= double(data.size());
    std::vector<double> win(N);
    const double taper = 0.5 * g.M * g.fine;
    for (size_t i = 0; i < N; ++i) {
        const double e = std::min(double(i), double(N - 1 - i));
        win[i] = e >= taper ? 1.0 : 0.5 - 0.5 * std::cos(M_PI * e / taper);
    }
    for (size_t i = 0; i < N; ++i)
        for (size_t j = 0; j < N; ++j)
            for (size_t k = 0; k < N; ++k) {
                auto& v = data[(i * N + j) * N + k];
                v = (v.real() - mean) * win[i] * win[j] * win[k];
            }
    fft3(data, n, false);
    const int nyquist = n / (2 * g.fine);  // the grid's Nyquist in fine wavenumber units
    const auto wave = [&](size_t i) { return int(i) <= n / 2 ? int(i) : int(i) - n; };
    for (size_t i = 0; i < N; ++i)
        for (size_t j = 0; j < N; ++j)
            for (size_t k = 0; k < N; ++k) {
                if (std::abs(wave(i)) > nyquist || std::abs(wave(j)) > nyquist || std::abs(wave(k)) > nyquist) {
                    data[(i * N + j) * N + k] = 0.0;
                }
            }
    fft3(data, n, true);
    double ss = 0;
    for (size_t a = 0; a < G; ++a)
        for (size_t b = 0; b < G; ++b)
            for (size_t c = 0; c < G; ++c) {
                const double v = data[(centre(a) * N + centre(b)) * N + centre(c)].real() + mean;
                t.lowpass[(a * G + b) * G + c] = v;
                ss += v * v;
            }
    t.rms = std::sqrt(ss / double(G * G * G));
    return t;
}

/// One way to make the grid.
struct Config {
    std::string family, label;
    Precision precision = Precision::Float;
    KernelIsa isa = KernelIsa::Avx512;
    double bias = kGridOctaveBias;
    int octaves = 8;           // maxOctaves
    bool clampOff = false;     // every octave up to `octaves`, whatever the footprint
    int supersample = 1;       // samples per voxel and axis
    bool pointApi = false;     // Worley: the per-voxel search instead of the leaf search
    bool isDefault = false;
};

/// The field a configuration samples (noise space = world, frequency 1).
FieldPtr configField(const Scenario& s, const Config& c)
{
    if (s.mode == "worley_f1") {
        const FieldPtr w = worleyField(WorleyParams{}, 1.0);
        if (!c.pointApi) return w;
        // The per-voxel search (Field's default evaluateLeaf).
        struct PointWorley final : Field {
            FieldPtr inner;
            double evaluate(const glm::dvec3& p, double h) const override { return inner->evaluate(p, h); }
            Interval bound(const Box& b, double h) const override { return inner->bound(b, h); }
        };
        auto p = std::make_shared<PointWorley>();
        p->inner = w;
        return p;
    }
    NoiseSpec spec;
    spec.type = s.mode == "perlin" ? NoiseType::Perlin : s.mode == "fbm" ? NoiseType::FBm : NoiseType::Turbulence;
    spec.fractal.omega = s.omega;
    spec.fractal.maxOctaves = c.octaves;
    spec.fractal.octaveBias = c.clampOff ? 1000.0 : c.bias;
    return noiseField(spec, 1.0, glm::dvec3(0.0), c.precision);
}

/// Mean of s³ samples per voxel: the subsamples of a leaf's voxels form s³ leaves of spacing
/// h/s, each sample evaluated with the octave count of its own footprint h/s.
class SupersampleField final : public Field {
public:
    SupersampleField(FieldPtr inner, int s) : mInner(std::move(inner)), mS(s) {}
    double evaluate(const glm::dvec3& p, double h) const override
    {
        double sum = 0;
        for (int a = 0; a < mS; ++a)
            for (int b = 0; b < mS; ++b)
                for (int c = 0; c < mS; ++c) {
                    const glm::dvec3 o = (glm::dvec3(a, b, c) + 0.5) / double(mS) - 0.5;
                    sum += mInner->evaluate(p + h * o, h / mS);
                }
        return sum / (mS * mS * mS);
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        const double hs = leaf.voxelSize / mS;
        const glm::dvec3 fine0 = leaf.origin - 0.5 * leaf.voxelSize + 0.5 * hs;
        std::fill(out, out + kLeafVoxels, 0.0);
        double values[kLeafVoxels];
        int coarse[8 * 3];
        for (int f = 0; f < 8 * mS; ++f) coarse[f] = f / mS;
        for (int u = 0; u < mS; ++u)
            for (int v = 0; v < mS; ++v)
                for (int w = 0; w < mS; ++w) {
                    mInner->evaluateLeaf(LeafPoints{fine0 + 8.0 * hs * glm::dvec3(u, v, w), hs}, values);
                    for (int n = 0; n < kLeafVoxels; ++n) {
                        const int i = coarse[8 * u + (n >> 6)], j = coarse[8 * v + ((n >> 3) & 7)],
                                  k = coarse[8 * w + (n & 7)];
                        out[64 * i + 8 * j + k] += values[n];
                    }
                }
        const double inv = 1.0 / (mS * mS * mS);
        for (int n = 0; n < kLeafVoxels; ++n) out[n] *= inv;
    }
    Interval bound(const Box& box, double h) const override { return mInner->bound(box, h / mS); }

private:
    FieldPtr mInner;
    int mS;
};

FieldPtr withSupersampling(FieldPtr f, int s) { return s == 1 ? f : std::make_shared<SupersampleField>(f, s); }

/// Values of a field at the G³ voxels x0 + i·h (G a multiple of 8).
std::vector<double> sampleGrid(const Field& field, const glm::dvec3& x0, double h, int G)
{
    const size_t NG = size_t(G);
    std::vector<double> out(NG * NG * NG);
    double values[kLeafVoxels];
    for (int x = 0; x < G; x += 8)
        for (int y = 0; y < G; y += 8)
            for (int z = 0; z < G; z += 8) {
                field.evaluateLeaf(LeafPoints{x0 + h * glm::dvec3(x, y, z), h}, values);
                for (int n = 0; n < kLeafVoxels; ++n) {
                    out[(size_t(x + (n >> 6)) * NG + size_t(y + ((n >> 3) & 7))) * NG + size_t(z + (n & 7))] = values[n];
                }
            }
    return out;
}

/// ns per voxel (thread CPU time) of a field into VDB leaves of a (timeRes)³ grid.
double fieldNs(const Field& field, double h, int timeRes, double minTime)
{
    LeafSet leaves = makeLeaves(timeRes, h, glm::dvec3(0.3));
    const double t = bestCpuTime([&] { fillLeaves(field, leaves); }, minTime);
    return nsPerVoxel(t, leaves.leaves.size() * kLeafVoxels);
}

double rmsDiff(const std::vector<double>& a, const std::vector<double>& b)
{
    double ss = 0;
    for (size_t i = 0; i < a.size(); ++i) ss += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(ss / double(a.size()));
}

double maxDiff(const std::vector<double>& a, const std::vector<double>& b)
{
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
    return m;
}

std::vector<Config> configsFor(const Scenario& s, KernelIsa widest)
{
    std::vector<Config> v;
    const auto add = [&](Config c) {
        if (c.isa == KernelIsa::Avx512) c.isa = widest;
        v.push_back(c);
    };
    // The CLI's defaults: float kernel, the widest instruction set, the grid bias of the mode.
    const double defaultBias =
        gridOctaveBias(s.mode == "turbulence" ? NoiseType::Turbulence : NoiseType::FBm);
    Config def;
    def.family = "default";
    def.label = "float simd";
    def.isa = widest;
    def.bias = defaultBias;
    def.isDefault = true;
    // The default with one thing changed (the caller sets it).
    const auto variant = [&](const char* family, const std::string& label) {
        Config c = def;
        c.isDefault = false;
        c.family = family;
        c.label = label;
        return c;
    };
    const bool worley = s.mode == "worley_f1";
    add(def);
    if (!worley) {
        Config c = variant("double", "double kernel");
        c.precision = Precision::Double;
        add(c);
    }
    Config c = variant("scalar", "float scalar isa");
    c.isa = KernelIsa::Scalar;
    add(c);
    if (worley) {
        c = variant("point", "per-voxel search");
        c.pointApi = true;
        add(c);
    }
    for (int ss : {2, 3}) {
        c = variant("supersample", std::to_string(ss * ss * ss) + " samples");
        c.supersample = ss;
        add(c);
    }
    if (worley || s.mode == "perlin") return v;
    c = variant("clamp_off", "8 octaves (no clamping)");
    c.clampOff = true;
    add(c);
    for (double bias : {-0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5}) {
        if (bias == defaultBias) continue;
        char label[64];
        std::snprintf(label, sizeof label, "bias %+.1f", bias);
        c = variant(bias == 0.0 ? "pbrt" : "bias", label);
        c.bias = bias;
        add(c);
    }
    for (int k = 1; k <= 7; ++k) {
        c = variant("fewer_octaves", std::to_string(k) + " octaves");
        c.octaves = k;
        c.clampOff = true;
        add(c);
    }
    return v;
}

void runPareto(const Options& o, bool pareto, bool bias)
{
    ErrorGrid g;
    if (o.quick) {
        g.G = 16;
        g.M = 8;
    }
    const int timeRes = o.quick ? 16 : 64;
    const double minTime = o.quick ? 0.005 : 0.15;
    const KernelIsa saved = detail::activeKernelIsa(), widest = isas().front();
    std::unique_ptr<Csv> paretoCsv, biasCsv;
    if (pareto) {
        paretoCsv = std::make_unique<Csv>(
            o.out + "/pareto.csv",
            "mode,omega,footprint,family,label,precision,isa,bias,octaves,supersample,ns_per_voxel,"
            "err_vs_double_max,err_vs_double_rms,alias_err,box_err,is_default,on_front");
    }
    if (bias) {
        biasCsv = std::make_unique<Csv>(o.out + "/bias_search.csv",
                                        "mode,omega,footprint,bias,octaves,alias_err,box_err");
    }

    std::vector<Scenario> scenarios;
    for (const char* mode : {"fbm", "turbulence"})
        for (double omega : {0.5, 0.7, 0.85})
            for (double fp : {1.0 / 16, 1.0 / 64}) {
                if (o.quick && (omega != 0.5 || fp != 1.0 / 16)) continue;
                if (std::string(mode) == "turbulence" && !bias && omega != 0.5) continue;
                scenarios.push_back({mode, omega, fp, 8});
            }
    if (pareto) {
        for (double fp : {1.0 / 16, 1.0 / 64}) {
            if (o.quick && fp != 1.0 / 16) continue;
            scenarios.push_back({"perlin", 0.5, fp, 1});
            scenarios.push_back({"worley_f1", 0.5, fp, 1});
        }
    }

    std::printf("\n== pareto/bias: %d^3 grids, truth %d^3 (4x finer, margin %d voxels), alias error = "
                "RMS(grid - lowpassed truth)/RMS(truth)\n", g.G, g.n(), g.M);
    for (const Scenario& s : scenarios) {
        const double t0 = now();
        const Truth truth = makeTruth(s, g);
        std::printf("-- %s omega %.2f footprint 1/%g (truth %.1f s)\n", s.mode.c_str(), s.omega,
                    1.0 / s.footprint, now() - t0);
        const auto errors = [&](const std::vector<double>& v, double& alias, double& box) {
            alias = rmsDiff(v, truth.lowpass) / truth.rms;
            box = rmsDiff(v, truth.box) / truth.rms;
        };
        const bool noiseMode = s.mode == "fbm" || s.mode == "turbulence";
        if (bias && noiseMode) {
            detail::setKernelIsa(widest);
            std::printf("   bias:");
            for (int b2 = -1; b2 <= 5; ++b2) {
                Config c;
                c.bias = 0.5 * b2;
                const FieldPtr f = configField(s, c);
                double alias, box;
                errors(sampleGrid(*f, g.x0, s.footprint, g.G), alias, box);
                const double n = octaveCount(s.footprint, s.maxOctaves, c.bias);
                std::printf(" %+.1f->%.4f", c.bias, alias);
                biasCsv->row(s.mode, s.omega, s.footprint, c.bias, n, alias, box);
            }
            std::printf("\n");
        }
        if (!pareto || (s.mode == "turbulence" && s.omega != 0.5) ||
            (s.mode == "fbm" && s.omega != 0.5 && s.footprint != 1.0 / 64)) {
            continue;
        }
        struct Row {
            Config c;
            double ns, errMax, errRms, alias, box, n;
        };
        std::vector<Row> rows;
        std::map<std::string, std::vector<double>> doubleValues;  // per (octaves, bias, ss) key
        for (const Config& c : configsFor(s, widest)) {
            detail::setKernelIsa(c.isa);
            const FieldPtr f = withSupersampling(configField(s, c), c.supersample);
            const std::vector<double> v = sampleGrid(*f, g.x0, s.footprint, g.G);
            Row r{c, fieldNs(*f, s.footprint, timeRes, minTime), 0, 0, 0, 0, 0};
            errors(v, r.alias, r.box);
            r.n = s.mode == "perlin" || s.mode == "worley_f1"
                      ? 1.0
                      : octaveCount(s.footprint / c.supersample, c.octaves, c.clampOff ? 1000.0 : c.bias);
            if (noiseMode || s.mode == "perlin") {
                Config dc = c;
                dc.precision = Precision::Double;
                const std::vector<double> dv =
                    sampleGrid(*withSupersampling(configField(s, dc), dc.supersample), g.x0, s.footprint, g.G);
                r.errMax = maxDiff(v, dv);
                r.errRms = rmsDiff(v, dv);
            }
            rows.push_back(r);
        }
        // The Pareto front: no other row is at least as fast and at least as accurate.
        for (const Row& r : rows) {
            bool dominated = false;
            for (const Row& q : rows) {
                if (&q == &r) continue;
                if (q.ns <= r.ns && q.alias <= r.alias && (q.ns < r.ns || q.alias < r.alias)) dominated = true;
            }
            std::printf("   %-14s %-24s %-7s n=%-5.2f %8.2f ns/voxel  alias %.4f  box %.4f  vs double %.2g%s%s\n",
                        r.c.family.c_str(), r.c.label.c_str(), detail::kernelIsaName(r.c.isa), r.n, r.ns,
                        r.alias, r.box, r.errMax, dominated ? "" : "  [front]", r.c.isDefault ? "  <- default" : "");
            paretoCsv->row(s.mode, s.omega, s.footprint, r.c.family, r.c.label,
                           r.c.precision == Precision::Double ? "double" : "float", detail::kernelIsaName(r.c.isa),
                           r.c.bias, r.n, r.c.supersample * r.c.supersample * r.c.supersample, r.ns, r.errMax,
                           r.errRms, r.alias, r.box, r.c.isDefault ? 1 : 0, dominated ? 0 : 1);
        }
    }
    detail::setKernelIsa(saved);
}

}  // namespace

// -------------------------------------------------------------------------------------------------
// Sparse savings: the default cloud with and without each way of skipping work.

/// The field without the octave early-out: evaluateLeafAbove is the full evaluateLeaf.
class NoEarlyOut final : public Field {
public:
    explicit NoEarlyOut(FieldPtr f) : mF(std::move(f)) {}
    double evaluate(const glm::dvec3& p, double h) const override { return mF->evaluate(p, h); }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override { mF->evaluateLeaf(leaf, out); }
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
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override { mF->evaluateLeaf(leaf, out); }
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

void runSparse(const Options& o)
{
    std::printf("\n== sparse: one thread, sampled as is and without each saving\n");
    std::printf("%-5s %-6s %-34s %10s %10s %9s %8s  %s\n", "res", "scene", "variant", "seconds", "evaluated",
                "leaves", "ratio", "grid");
    Csv csv(o.out + "/sparse.csv",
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
        const FieldPtr cloud = isCloud ? makeCloudField(CloudParams{}) : makeNoiseVolumeField(thresholded);
        const char* scene = isCloud ? "cloud" : "fbm>.25";
        const FieldPtr variants[] = {cloud, std::make_shared<NoEarlyOut>(cloud), std::make_shared<NoBounds>(cloud),
                                     std::make_shared<NoBounds>(std::make_shared<NoEarlyOut>(cloud))};
        const char* names[] = {"default (bounds + octave early-out)", "no octave early-out", "no interval bounds",
                               "neither"};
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
            std::printf("%-5d %-6s %-34s %10.3f %10llu %9llu %7.2fx  %s\n", res, scene, names[v], best,
                        (unsigned long long)stats.voxelsEvaluated, (unsigned long long)stats.leavesEvaluated,
                        best / base, same ? "identical" : "DIFFERENT");
            csv.row(res, scene, names[v], best, stats.voxelsEvaluated, stats.leavesEvaluated, best / base,
                    same ? 1 : 0);
            if (!same) throw std::runtime_error(std::string("sparse: ") + names[v] + " changed the grid");
        }
    }
}

int main(int argc, char** argv)
{
    Options o;
#ifdef VDBNOISE_CLI
    o.cli = VDBNOISE_CLI;
#endif
    if (argc == 4 && std::string(argv[1]) == "--cli-child") return cliChild(std::atoi(argv[2]), argv[3]);
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--quick") {
            o.quick = true;
        } else if (a == "--out" && i + 1 < argc) {
            o.out = argv[++i];
        } else if (a == "--cli" && i + 1 < argc) {
            o.cli = argv[++i];
        } else if (a == "--sections" && i + 1 < argc) {
            o.sections.clear();
            std::stringstream ss(argv[++i]);
            for (std::string s; std::getline(ss, s, ',');) o.sections.insert(s);
        } else {
            std::fprintf(stderr,
                         "usage: %s [--quick] [--out DIR] [--cli PATH] [--sections kernels,cli,pareto,bias,sparse]\n",
                         argv[0]);
            return 2;
        }
    }
    openvdb::initialize();
    mkdir(o.out.c_str(), 0755);
#if defined(__clang__)
    const std::string compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
    const std::string compiler = "gcc " __VERSION__;
#else
    const std::string compiler = "unknown compiler";
#endif
    std::printf("vdbnoise_bench: kernels %s (widest supported), %u hardware threads, %s%s\n",
                detail::kernelIsaName(detail::activeKernelIsa()), std::thread::hardware_concurrency(),
                compiler.c_str(), o.quick ? ", quick" : "");
    try {
        const double t0 = now();
        if (o.sections.count("kernels")) runKernels(o);
        if (o.sections.count("cli")) runCli(o, argv[0]);
        if (o.sections.count("pareto") || o.sections.count("bias")) {
            runPareto(o, o.sections.count("pareto") > 0, o.sections.count("bias") > 0);
        }
        if (o.sections.count("sparse")) runSparse(o);
        std::printf("\nvdbnoise_bench: done in %.1f s; CSVs in %s\n", now() - t0, o.out.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdbnoise_bench: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
