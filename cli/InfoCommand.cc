// vdbnoise info: the grids of a .vdb file, their bounds, value statistics and our metadata.

#include "Commands.h"

#include "vdbnoise/vdb/VdbFile.h"

#include <iostream>
#include <memory>

namespace vdbnoise::cli {

namespace {

struct InfoArgs {
    std::string input;
    bool json = false;
};

void runInfo(const InfoArgs& args) {
    const std::vector<GridInfo> grids = inspectVdb(args.input);
    if (args.json) {
        std::cout << gridInfoJson(args.input, grids) << std::endl;
    } else {
        std::cout << gridInfoText(args.input, grids) << std::flush;
    }
    if (!std::cout) throw UserError("could not write to standard output");
}

}  // namespace

void addInfoCommand(CLI::App& app) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand(
        "info",
        "describe the grids of a .vdb file: types, class, voxel size, active voxels, "
        "bounds, min/max/mean, memory and vdbnoise metadata");
    cmd->add_option("input", args->input, "the .vdb file")->required();
    cmd->add_flag("--json", args->json, "print JSON instead of text");
    cmd->callback([args] { runInfo(*args); });
}

}  // namespace vdbnoise::cli
