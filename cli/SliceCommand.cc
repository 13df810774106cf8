// vdbnoise slice: one axis-aligned plane of a .vdb file as an OpenEXR image (docs/CLI.md,
// Commands and Files).

#include "Commands.h"

#include "vdbnoise/vdb/Slice.h"

#include <iostream>
#include <memory>

namespace vdbnoise::cli {

namespace {

struct SliceArgs {
    std::string input;
    std::string output;
    std::string grid = "density";
    std::string axis = "z";
    int index = 0;
    double world = 0.0;
    bool png = false;
    CLI::Option* indexOption = nullptr;
    CLI::Option* worldOption = nullptr;
};

void runSlice(const SliceArgs& args)
{
    SliceOptions options;
    options.axis = parseSliceAxis(args.axis);
    if (args.indexOption->count() > 0) options.index = args.index;
    if (args.worldOption->count() > 0) options.world = args.world;
    options.grid = args.grid;
    options.png = args.png;
    const SliceResult result = writeSlice(args.input, args.output, options);
    std::cout << describeSlice(result) << std::endl;
}

}  // namespace

void addSliceCommand(CLI::App& app)
{
    auto args = std::make_shared<SliceArgs>();
    CLI::App* cmd =
        app.add_subcommand("slice",
                           "write an axis-aligned slice of a .vdb or .nvdb file as an OpenEXR "
                           "image (one float channel "
                           "per scalar grid, NAME.R/G/B per vector grid, metadata as attributes)");
    cmd->add_option("input", args->input, "the .vdb or .nvdb file to slice")->required();
    cmd->add_option("-o,--output", args->output, "the .exr file to write")->required();
    cmd->add_option("--grid", args->grid, "grid name, or 'all' for every scalar and vector grid")
        ->capture_default_str();
    cmd->add_option("--axis", args->axis,
                    "axis the slice is perpendicular to; image axes: z: x right, y up; "
                    "y: x right, z up; x: y right, z up")
        ->check(CLI::IsMember({"x", "y", "z"}))
        ->capture_default_str();
    args->indexOption =
        cmd->add_option("--index", args->index,
                        "voxel index of the slice along the axis (default: the middle of "
                        "the active bounding box)");
    args->worldOption =
        cmd->add_option("--world", args->world, "world coordinate of the slice along the axis");
    args->indexOption->excludes(args->worldOption);
    cmd->add_flag("--png", args->png,
                  "also write an 8-bit preview PNG beside the EXR (OUT.png), mapped linearly from "
                  "the slice's min/max");
    cmd->callback([args] { runSlice(*args); });
}

}  // namespace vdbnoise::cli
