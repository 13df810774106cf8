// vdbnoise info: the grids of a .vdb or .nvdb file, their bounds, value statistics and our
// metadata.

#include "Commands.h"

#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <iostream>
#include <memory>

namespace vdbnoise::cli {

namespace {

struct InfoArgs {
    std::string input;
    bool json = false;
};

/// The grids of a .nvdb file (by name or by magic number), validated and described like a
/// .vdb's: the value type is NanoVDB's ("fp8", "vec3f", ...), the memory its buffer's size.
std::vector<GridInfo> inspectNvdb(const std::string& path)
{
    const std::vector<NanoGridInfo> nano = readNvdbInfo(path);
    const openvdb::GridPtrVecPtr grids = readNvdb(path);
    std::vector<GridInfo> infos;
    for (size_t i = 0; i < grids->size() && i < nano.size(); ++i) {
        GridInfo info = inspectGrid(*(*grids)[i]);
        info.valueType = nano[i].valueType;
        info.memoryBytes = nano[i].bytes;
        infos.push_back(std::move(info));
    }
    return infos;
}

void runInfo(const InfoArgs& args)
{
    const bool nano = readsAsNvdb(args.input);
    const std::vector<GridInfo> grids = nano ? inspectNvdb(args.input) : inspectVdb(args.input);
    if (args.json) {
        std::cout << gridInfoJson(args.input, grids) << std::endl;
    } else {
        std::cout << gridInfoText(args.input, grids) << std::flush;
    }
    if (!std::cout) throw UserError("could not write to standard output");
}

}  // namespace

void addInfoCommand(CLI::App& app)
{
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand(
        "info",
        "describe the grids of a .vdb or .nvdb file: types, class, voxel size, active voxels, "
        "bounds, min/max/mean, memory and vdbnoise metadata");
    cmd->add_option("input", args->input, "the .vdb or .nvdb file")->required();
    cmd->add_flag("--json", args->json, "print JSON instead of text");
    cmd->callback([args] { runInfo(*args); });
}

}  // namespace vdbnoise::cli
