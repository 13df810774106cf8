#pragma once

// Shared by the sections of vdbnoise_bench (BenchMain.cc lists them): timing, the options, VDB
// leaves to evaluate into, naive scalar baselines, CSV output and the sections' entry points.
// No OpenVDB here: the leaves' OpenVDB types stay in BenchUtil.cc.

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"

#include <glm/vec3.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vdbnoise::bench {

using detail::KernelIsa;

/// Wall-clock seconds (steady clock).
inline double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

/// CPU time of the calling thread: single-threaded timings on a shared machine count only the
/// cycles this thread got.
inline double threadCpu()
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

/// The command line.
struct Options {
    bool quick = false;
    std::string out = "bench/results";
    std::string cli;
    std::set<std::string> sections{"kernels", "cli",   "pareto", "bias",
                                   "sparse",  "cloud", "farm",   "lod"};
};

/// VDB leaves covering [0, res)³ in index space, allocated and touched beforehand, for the
/// sampler's per-leaf work (evaluate, pack into the buffer and value mask) without the tree walk.
class LeafSet {
public:
    /// The leaves of [0, res)³, voxel size h in "world" = noise space × 1/frequency, voxel
    /// (0, 0, 0) centred at offset + h/2.
    LeafSet(int res, double h, const glm::dvec3& offset = glm::dvec3(0.0));
    ~LeafSet();

    /// Evaluates field into every leaf (single thread); returns thread CPU seconds.
    double fill(const Field& field);

    /// Voxels in all leaves.
    size_t voxels() const;

private:
    struct Leaves;
    std::unique_ptr<Leaves> mLeaves;
};

inline double nsPerVoxel(double seconds, size_t voxels)
{
    return 1e9 * seconds / double(voxels);
}

/// A naive scalar baseline: the point API voxel by voxel into a float array.
struct Naive {
    std::function<float(const glm::dvec3&)> value;  // at a noise-space point
};

/// The naive FBm-6 of the kernels section: six float octaves whatever the footprint.
Naive naiveFbm6();

/// ns per voxel (thread CPU time) of naive over a res³ grid of voxel size h at frequency.
double naiveNsPerVoxel(const Naive& naive, int res, double h, double frequency, double minSeconds);

/// A CSV file written row by row (flushed after each).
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

/// The instruction sets this machine runs, widest first.
std::vector<KernelIsa> isas();

/// OpenVDB's registration of grid types (here so that main's file needs no OpenVDB header).
void initializeOpenVdb();

/// The sections (BenchKernels.cc, BenchCli.cc, BenchPareto.cc, BenchSparse.cc).
void runKernels(const Options& o);
void runCli(const Options& o, const char* self);
/// The CLI's work in a fresh process, phase by phase (runCli starts it as `--cli-child`).
int cliChild(int res, const std::string& dir);
void runPareto(const Options& o, bool pareto, bool bias);
void runSparse(const Options& o);

/// Section "cloud": the default cloud's density histogram, boundary width and cost per --res.
void runCloud(const Options& o);

/// Section "farm" (BenchFarm.cc).
void runFarm(const Options& o);

/// Section "lod" (BenchLod.cc): the levels' cost against level 0 and their accuracy.
void runLod(const Options& o);

}  // namespace vdbnoise::bench
