// vdbnoise merge: joins the bricks of one volume (`--brick K/N` parts) into one file, checking
// that they come from the same scene and that none is missing or repeated (docs/FARM.md).

#include "Commands.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Merge.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbnoise::cli {

namespace {

struct MergeArgs {
    std::vector<std::string> parts;
    std::string output;
    std::string compression = "blosc";
    bool half = false;
};

}  // namespace

void addMergeCommand(CLI::App& app)
{
    auto args = std::make_shared<MergeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "merge", "join the bricks of a volume (written with --brick K/N) into one .vdb file");
    cmd->add_option("parts", args->parts, "every brick file of the volume, in any order")
        ->required();
    cmd->add_option("-o,--output", args->output, "the merged .vdb file")->required();
    cmd->add_option("--compression", args->compression, "none|blosc|zip")->capture_default_str();
    cmd->add_flag("--half", args->half, "store floats as 16-bit halves");
    cmd->callback([args] {
        WriteOptions options;
        try {
            options.compression = parseCompression(args->compression);
        } catch (const ValueError& e) {
            throw UserError(std::string("--compression: ") + e.what());
        }
        options.halfFloat = args->half;
        mergeBricks(args->parts, args->output, options);
    });
}

}  // namespace vdbnoise::cli
