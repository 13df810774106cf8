// vdbnoise marble: a solid block (density 1) with pbrt's marble colour in a `color` grid.

#include "Commands.h"
#include "VolumeOptions.h"

#include <memory>

namespace vdbnoise::cli {

namespace {

struct MarbleOptions {
    VolumeSettings volume;
    MarbleVolumeParams marble;
    ReportOptions report;
};

}  // namespace

void addMarbleCommand(CLI::App& app)
{
    auto o = std::make_shared<MarbleOptions>();
    CLI::App* cmd = app.add_subcommand("marble", "write a marble block: density + Vec3 color grid");
    addVolumeOptions(*cmd, o->volume, o->report, "marble.vdb");
    addParamOptions(*cmd, o->marble);
    cmd->callback([o] { runSceneFromCli(Scene{o->volume, o->marble}, o->report); });
}

}  // namespace vdbnoise::cli
