#include "VolumeOptions.h"

#include "Commands.h"
#include "Progress.h"

#include "vdbnoise/Errors.h"

#include <sys/resource.h>
#include <algorithm>
#include <cstdio>

namespace vdbnoise::cli {

void addVolumeOptions(CLI::App& cmd, VolumeSettings& volume, ReportOptions& report,
                      const std::string& defaultOutput)
{
    volume.output = defaultOutput;
    addParamOptions(cmd, volume);
    cmd.add_flag("--quiet", report.quiet, "no progress bar or summary");
    cmd.add_flag("--stats", report.stats, "print what the sampler evaluated and skipped");
}

void runSceneFromCli(const Scene& scene, const ReportOptions& report, bool fromFile)
{
    try {
        validate(scene);
    } catch (const ParamError& e) {
        if (fromFile || e.flag().empty()) throw UserError(e.what());
        throw UserError(e.flag().substr(e.flag().rfind(',') + 1) + " " + e.problem());
    } catch (const ValueError& e) {
        throw UserError(e.what());
    }
    // runScene keeps to scene.volume.threads itself (a task arena, more threads than cores too).
    installInterruptHandler();
    ProgressBar progress(report.quiet);
    SceneResult result;
    try {
        result = runScene(scene, &progress);
    } catch (const ValueError& e) {
        // The library describes the limit; the options that move it are the command line's.
        const std::string what = e.what();
        if (what.rfind("memory estimate", 0) != 0) throw;
        throw UserError(what.substr(0, what.find(" (")) + " (lower --res or raise --max-memory)");
    }
    const SamplerStats& s = result.density;
    if (report.stats) {
        std::printf("voxels in domain   %llu\n", (unsigned long long)s.voxelsInDomain);
        std::printf(
            "voxels evaluated   %llu (%.1f%% of the domain)\n",
            (unsigned long long)s.voxelsEvaluated,
            100.0 * double(s.voxelsEvaluated) / double(std::max<uint64_t>(s.voxelsInDomain, 1)));
        std::printf("voxels active      %llu\n", (unsigned long long)s.voxelsActive);
        std::printf("leaves evaluated   %llu\n", (unsigned long long)s.leavesEvaluated);
        std::printf("leaves skipped     %llu (by interval bounds)\n",
                    (unsigned long long)s.leavesSkipped);
        std::printf("leaves uniform     %llu (evaluated to one value: tiles)\n",
                    (unsigned long long)s.leavesUniform);
        std::printf("tiles              %llu (by interval bounds)\n", (unsigned long long)s.tiles);
        std::printf("octaves used       %.3f\n", s.octaves);
        std::printf("memory estimate    %.1f MiB\n", double(s.memoryEstimate) / (1 << 20));
        std::printf("sampling seconds   %.3f\n", s.seconds);
        struct rusage usage {};
        if (::getrusage(RUSAGE_SELF, &usage) == 0) {  // ru_maxrss: KiB on Linux
            std::printf("peak memory        %.1f MiB (resident, whole run)\n",
                        double(usage.ru_maxrss) / 1024);
        }
    }
    if (!report.quiet) {
        std::fprintf(
            stderr, "vdbnoise: wrote %s (%llu active voxels, %.1f%% of %llu evaluated, %.2f s)\n",
            scene.volume.output.c_str(), (unsigned long long)s.voxelsActive,
            100.0 * double(s.voxelsEvaluated) / double(std::max<uint64_t>(s.voxelsInDomain, 1)),
            (unsigned long long)s.voxelsInDomain, s.seconds);
    }
}

}  // namespace vdbnoise::cli
