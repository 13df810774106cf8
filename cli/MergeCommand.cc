// vdbnoise merge: joins the bricks of one volume (`--brick K/N` parts) into one file, checking
// that they come from the same scene and that none is missing or repeated (docs/FARM.md).

#include "Commands.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Merge.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vdbnoise::cli {

namespace {

struct MergeArgs {
    std::vector<std::string> parts;
    std::string output;
    std::string compression = "blosc";
    bool half = false;
    std::string nanoType;  // .nvdb output only
};

}  // namespace

void addMergeCommand(CLI::App& app)
{
    auto args = std::make_shared<MergeArgs>();
    CLI::App* cmd = app.add_subcommand(
        "merge",
        "join the bricks of a volume (written with --brick K/N) into one .vdb or .nvdb file");
    cmd->add_option("parts", args->parts, "every brick file of the volume, in any order")
        ->required();
    cmd->add_option("-o,--output", args->output, "the merged .vdb file (.nvdb: NanoVDB)")
        ->required();
    cmd->add_option("--compression", args->compression, "none|blosc|zip (.vdb outputs)")
        ->capture_default_str();
    cmd->add_flag("--half", args->half, "store floats as 16-bit halves");
    cmd->add_option("--nano-type", args->nanoType,
                    ".nvdb output: float|fp16|fp8|fp4|fpn (default: the scene's, else float)");
    cmd->callback([args] {
        WriteOptions options;
        try {
            options.compression = parseCompression(args->compression);
        } catch (const ValueError& e) {
            throw UserError(std::string("--compression: ") + e.what());
        }
        options.halfFloat = args->half;
        const bool nvdb = isNvdbPath(args->output);
        std::optional<NanoOptions> nano;  // unless given: the parts' scene's
        if (!args->nanoType.empty()) {
            if (!nvdb) throw UserError("--nano-type applies to .nvdb outputs only");
            try {
                nano = NanoOptions{};
                nano->type = parseNanoType(args->nanoType);
            } catch (const ValueError& e) {
                throw UserError(std::string("--nano-type: ") + e.what());
            }
        }
        // As for a volume written at once: --compression is the .vdb's (ignored for .nvdb, whose
        // encoding is --nano-type), and half floats have no place in a .nvdb.
        if (nvdb && args->half)
            throw UserError("--half applies to .vdb outputs only (for .nvdb, --nano-type fp16)");
        mergeBricks(args->parts, args->output, options, nano);
    });
}

}  // namespace vdbnoise::cli
