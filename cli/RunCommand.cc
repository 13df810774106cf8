// vdbnoise run SCENE.json: any volume command described by a file.

#include "Commands.h"
#include "VolumeOptions.h"

#include "vdbnoise/Errors.h"

#include <sys/stat.h>
#include <fstream>
#include <memory>
#include <sstream>

namespace vdbnoise::cli {

namespace {

struct RunOptions {
    std::string path;
    std::string output;
    std::string brick;
    ReportOptions report;
};

std::string readSceneFile(const std::string& path)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw UserError("cannot open scene '" + path + "': no such file");
    if (S_ISDIR(st.st_mode)) throw UserError("scene '" + path + "' is a directory");
    if (st.st_size > (64 << 20)) throw UserError("scene '" + path + "' is larger than 64 MiB");
    std::ifstream in(path);
    if (!in) throw UserError("cannot read scene '" + path + "'");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

void addRunCommand(CLI::App& app)
{
    auto o = std::make_shared<RunOptions>();
    CLI::App* cmd = app.add_subcommand("run", "write the volume a scene file describes (JSON)");
    cmd->add_option("scene", o->path,
                    "scene file (JSON, as stored in a file's vdbnoise_parameters)")
        ->required();
    cmd->add_option("-o,--output", o->output, "output file (overrides the scene's)");
    cmd->add_option("--brick", o->brick,
                    "write brick K/N of the scene's volume only, or 'auto' "
                    "(SLURM_ARRAY_TASK_ID/COUNT); overrides the scene's");
    cmd->add_flag("--quiet", o->report.quiet, "no progress bar or summary");
    cmd->add_flag("--stats", o->report.stats, "print what the sampler evaluated and skipped");
    cmd->callback([o] {
        Scene scene;
        try {
            scene = parseScene(readSceneFile(o->path));
        } catch (const ValueError& e) {
            throw UserError(o->path + ": " + e.what());
        }
        if (!o->output.empty()) scene.volume.output = o->output;
        if (!o->brick.empty()) scene.volume.brick = o->brick;
        if (scene.volume.output.empty())
            throw UserError(o->path + ": the scene names no \"output\" (or give -o)");
        try {
            runSceneFromCli(scene, o->report, /*fromFile=*/true);
        } catch (const UserError& e) {
            // The checks that wait for the output (-o may replace the scene's) name the file too.
            throw UserError(o->path + ": " + e.what());
        }
    });
}

}  // namespace vdbnoise::cli
