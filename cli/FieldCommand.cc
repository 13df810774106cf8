// vdbnoise field: any single noise sampled into the unit cube, mapped to density [0, 1], or
// curl noise as a velocity grid with its normalised speed as density.

#include "Commands.h"
#include "NoiseOptions.h"
#include "VolumeOptions.h"

#include <memory>

namespace vdbnoise::cli {

namespace {

struct FieldOptions {
    VolumeSettings volume;
    FieldVolumeParams field;
    CurlNoise curl;  // --amplitude, used when --noise is curl
    ReportOptions report;
};

}  // namespace

void addFieldCommand(CLI::App& app)
{
    auto o = std::make_shared<FieldOptions>();
    CLI::App* cmd =
        app.add_subcommand("field", "write one noise over the unit cube as a density volume");
    addVolumeOptions(*cmd, o->volume, o->report, "field.vdb");
    FieldVolumeParams& f = o->field;
    f.fractal.octaveBias = kGridOctaveBias;  // shown as the default; applyFieldDefaults resolves it
    addParamOptions(*cmd, f);
    visitParams(o->volume, OptionBinder(*cmd, "voxel_size", "--voxel-size"));
    // --low, --high and --amplitude: the mapping, or curl's velocity scale.
    OptionBinder bind(*cmd);
    visitMappingParams(f, bind);
    bind(kCurlAmplitudeParam, o->curl.amplitude);
    CLI::Option* amplitude = cmd->get_option("--amplitude");
    CLI::Option* bias = cmd->get_option("--octave-bias");
    CLI::Option* omega = cmd->get_option("--omega");
    cmd->callback([o, amplitude, bias, omega] {
        FieldVolumeParams& f = o->field;
        if (CurlNoise* curl = std::get_if<CurlNoise>(&f.noise))
            *curl = o->curl;
        else if (amplitude->count() > 0)
            throw UserError("--amplitude applies to --noise curl only");
        NoiseSpec spec = noiseSpec(f);
        checkNoiseOptions(spec);
        applyFieldDefaults(f, bias->count() > 0, omega->count() > 0);
        runSceneFromCli(Scene{o->volume, f}, o->report);
    });
}

}  // namespace vdbnoise::cli
