// vdbnoise_bench: run time against error for the grid kernels (docs/NOISE.md, "Octave clamping in
// grids", "Sampling into sparse grids" and "Alias error"; the Pareto front in the README).
//
// Sections (all by default; --sections a,b,... picks some):
//   kernels  ns per voxel per core, evaluated into VDB leaf buffers on a 256³ grid, for Perlin,
//            FBm-6 and Worley F1 at two frequencies (many and few voxels per lattice cell), each
//            with the ratio to a naive scalar loop (the point API per voxel into memory) run in
//            this process, for every instruction set               -> kernels.csv
//   cloud    the default cloud's density histogram and boundary width in voxels, and its cost
//            (time, active voxels, tiles) per --res                      -> cloud.csv
//            with its stage profile, its growth to --res 1024 (target 3 s) and its time per
//            active voxel against a naive FBm-6 sample (target 0.25x)
//                               -> cloud_profile.csv, cloud_growth.csv, cloud_per_voxel.csv
//   cli      `vdbnoise field --noise fbm --octaves 6 --res 256 --frequency 2 --compression none`:
//            wall time of the real binary against a naive scalar loop computing the same values
//            into memory, with noise, tree building, page faults and file writing measured
//            separately in process; and `vdbnoise cloud` wall time    -> cli.csv
//   pareto   for Perlin, FBm, turbulence and Worley F1 and each configuration (float or double
//            kernel, SIMD or scalar, octave clamping off / pbrt's rule / biased rules, fewer
//            octaves, 1/8/27 samples per voxel): ns per voxel and the errors (a) against the double
//            kernel, (b) the alias error (AliasError.h), (c) against a box filter of each voxel
//                                                                       -> pareto.csv
//   bias     the octave-count bias −0.5 … +2.5 for ω ∈ {0.5, 0.7, 0.85}  -> bias_search.csv
//   sparse   what the default cloud saves by skipping: sampled as is, without the octave
//            early-out (evaluateLeafAbove), and without interval bounds (every leaf evaluated),
//            one thread, with the grids compared voxel for voxel              -> sparse.csv
//   farm     `vdbnoise cloudscape --res 1024` in one process against 1, 2, 4, 8 bricks run two
//            at a time and merged, and a model of the time on M machines      -> farm.csv
//   lod      LOD levels 0-4 each sampled alone against level 0 (default cloud, dense FBm; target
//            1.2x), and each level's alias error against vdb_lod's     -> lod_cost.csv,
//                                                                          lod_accuracy.csv
//
// The alias error: truth = the full-octave field (8 octaves, double kernel) sampled 4× finer per
// axis over the grid plus a margin, windowed in the margin, low-passed to the grid's Nyquist by a
// 3-D FFT (every wavenumber above it set to zero), and taken at the voxel centres; error =
// RMS(grid − truth) / RMS(truth) over the grid. Timings are single-threaded unless stated, and
// every ratio compares runs of this one process. --quick runs tiny sizes (the ctest smoke test).
//
// Files: Bench.h (shared helpers), BenchKernels.cc, BenchCli.cc, BenchPareto.cc with
// AliasError.cc (pareto and bias), BenchSparse.cc, BenchCloud.cc, BenchFarm.cc, BenchLod.cc; this
// file parses the command line.

#include "Bench.h"

#include <sys/stat.h>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>

using namespace vdbnoise::bench;

int main(int argc, char** argv)
{
    Options o;
#ifdef VDBNOISE_CLI
    o.cli = VDBNOISE_CLI;
#endif
    if (argc == 4 && std::string(argv[1]) == "--cli-child")
        return cliChild(std::atoi(argv[2]), argv[3]);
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
                         "usage: %s [--quick] [--out DIR] [--cli PATH] [--sections "
                         "kernels,cli,pareto,bias,sparse,cloud,farm,lod]\n",
                         argv[0]);
            return 2;
        }
    }
    initializeOpenVdb();
    mkdir(o.out.c_str(), 0755);
#if defined(__clang__)
    const std::string compiler = "clang " __clang_version__;
#elif defined(__GNUC__)
    const std::string compiler = "gcc " __VERSION__;
#else
    const std::string compiler = "unknown compiler";
#endif
    std::printf("vdbnoise_bench: kernels %s (widest supported), %u hardware threads, %s%s\n",
                vdbnoise::detail::kernelIsaName(vdbnoise::detail::activeKernelIsa()),
                std::thread::hardware_concurrency(), compiler.c_str(), o.quick ? ", quick" : "");
    try {
        const double t0 = now();
        if (o.sections.count("kernels")) runKernels(o);
        if (o.sections.count("cli")) runCli(o, argv[0]);
        if (o.sections.count("pareto") || o.sections.count("bias")) {
            runPareto(o, o.sections.count("pareto") > 0, o.sections.count("bias") > 0);
        }
        if (o.sections.count("sparse")) runSparse(o);
        if (o.sections.count("cloud")) runCloud(o);
        if (o.sections.count("farm")) runFarm(o);
        if (o.sections.count("lod")) runLod(o);
        std::printf("\nvdbnoise_bench: done in %.1f s; CSVs in %s\n", now() - t0, o.out.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdbnoise_bench: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
