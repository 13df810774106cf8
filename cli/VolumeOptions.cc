#include "VolumeOptions.h"

#include "Commands.h"
#include "Progress.h"

#include "vdbnoise/Errors.h"

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sys/resource.h>

namespace vdbnoise::cli {

void addVolumeOptions(CLI::App& cmd, VolumeSettings& volume, VolumeOptionValues& values,
                      ReportOptions& report, const std::string& defaultOutput)
{
    volume.output = defaultOutput;
    cmd.add_option("-o,--output", volume.output, "output .vdb file")->capture_default_str();
    cmd.add_option("--res", volume.res, "voxels per axis over the unit cube, 1..65536")
        ->capture_default_str();
    cmd.add_option("--threads", volume.threads, "worker threads (0: all cores)")->capture_default_str();
    cmd.add_flag("--half", volume.half, "store floats as 16-bit halves");
    cmd.add_option("--compression", values.compression, "none|blosc|zip")
        ->check(CLI::IsMember({"none", "blosc", "zip"}))
        ->capture_default_str();
    cmd.add_option("--max-memory", values.maxMemoryGiB,
                   "refuse when the memory estimate exceeds this many GiB (0: 80% of RAM)")
        ->capture_default_str();
    cmd.add_flag("--quiet", report.quiet, "no progress bar or summary");
    cmd.add_flag("--stats", report.stats, "print what the sampler evaluated and skipped");
}

void resolveVolumeOptions(const VolumeOptionValues& values, VolumeSettings& volume)
{
    try {
        volume.compression = parseCompression(values.compression);
    } catch (const ValueError& e) {
        throw UserError(e.what());
    }
    if (!(std::isfinite(values.maxMemoryGiB) && values.maxMemoryGiB >= 0)) {
        throw UserError("--max-memory must be a number of GiB >= 0");
    }
    volume.maxMemoryGiB = values.maxMemoryGiB;
    if (volume.res < 1 || volume.res > 65536) {
        throw UserError("--res must be in [1, 65536], got " + std::to_string(volume.res));
    }
    if (volume.threads < 0) throw UserError("--threads must be >= 0");
}

void runSceneFromCli(const Scene& scene, const ReportOptions& report)
{
    try {
        validate(scene);
    } catch (const ValueError& e) {
        throw UserError(e.what());
    }
    std::unique_ptr<tbb::global_control> threads;
    if (scene.volume.threads > 0) {
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                        size_t(scene.volume.threads));
    }
    installInterruptHandler();
    ProgressBar progress(report.quiet);
    const SceneResult result = runScene(scene, &progress);
    const SamplerStats& s = result.density;
    if (report.stats) {
        std::printf("voxels in domain   %llu\n", (unsigned long long)s.voxelsInDomain);
        std::printf("voxels evaluated   %llu (%.1f%% of the domain)\n", (unsigned long long)s.voxelsEvaluated,
                    100.0 * double(s.voxelsEvaluated) / double(std::max<uint64_t>(s.voxelsInDomain, 1)));
        std::printf("voxels active      %llu\n", (unsigned long long)s.voxelsActive);
        std::printf("leaves evaluated   %llu\n", (unsigned long long)s.leavesEvaluated);
        std::printf("leaves skipped     %llu (by interval bounds)\n", (unsigned long long)s.leavesSkipped);
        std::printf("tiles              %llu\n", (unsigned long long)s.tiles);
        std::printf("octaves used       %.3f\n", s.octaves);
        std::printf("memory estimate    %.1f MiB\n", double(s.memoryEstimate) / (1 << 20));
        std::printf("sampling seconds   %.3f\n", s.seconds);
        struct rusage usage {};
        if (::getrusage(RUSAGE_SELF, &usage) == 0) {  // ru_maxrss: KiB on Linux
            std::printf("peak memory        %.1f MiB (resident, whole run)\n", double(usage.ru_maxrss) / 1024);
        }
    }
    if (!report.quiet) {
        std::fprintf(stderr, "vdbnoise: wrote %s (%llu active voxels, %.1f%% of %llu evaluated, %.2f s)\n",
                     scene.volume.output.c_str(), (unsigned long long)s.voxelsActive,
                     100.0 * double(s.voxelsEvaluated) / double(std::max<uint64_t>(s.voxelsInDomain, 1)),
                     (unsigned long long)s.voxelsInDomain, s.seconds);
    }
}

}  // namespace vdbnoise::cli
