// vdbnoise cloud: a cloud density volume (Perlin-Worley, shape mask, coverage, erosion).

#include "Commands.h"
#include "VolumeOptions.h"

#include <memory>

namespace vdbnoise::cli {

namespace {

struct CloudOptions {
    VolumeSettings volume;
    CloudParams cloud;
    ReportOptions report;
};

}  // namespace

void addCloudCommand(CLI::App& app)
{
    auto o = std::make_shared<CloudOptions>();
    CLI::App* cmd =
        app.add_subcommand("cloud", "write a cloud density volume (.vdb) for renderers");
    addVolumeOptions(*cmd, o->volume, o->report, "cloud.vdb");
    addParamOptions(*cmd, o->cloud);
    cmd->callback([o] { runSceneFromCli(Scene{o->volume, o->cloud}, o->report); });
}

}  // namespace vdbnoise::cli
