// vdbnoise field: any single noise sampled into the unit cube, mapped to density [0, 1], or
// curl noise as a velocity grid with its normalised speed as density.

#include "Commands.h"
#include "NoiseOptions.h"
#include "VolumeOptions.h"

#include <memory>

namespace vdbnoise::cli {

namespace {

struct FieldOptions {
    Scene scene;
    NoiseOptions noise;
    VolumeOptionValues values;
    ReportOptions report;
};

}  // namespace

void addFieldCommand(CLI::App& app)
{
    auto o = std::make_shared<FieldOptions>();
    o->scene.command = "field";
    CLI::App* cmd = app.add_subcommand("field", "write one noise over the unit cube as a density volume");
    addVolumeOptions(*cmd, o->scene.volume, o->values, o->report, "field.vdb");
    o->noise.bias = kGridOctaveBias;
    addNoiseOptions(*cmd, o->noise, "fbm");
    FieldVolumeParams& f = o->scene.field;
    cmd->add_option("--frequency", f.frequency, "noise cells per unit")->capture_default_str();
    cmd->add_option("--voxel-size", o->scene.volume.voxelSize, "voxel size (0: 1/res)")
        ->capture_default_str();
    cmd->add_option("--low", f.low, "noise value mapped to density 0 (default: per noise)");
    cmd->add_option("--high", f.high, "noise value mapped to density 1 (default: per noise)");
    // Curl noise (field only): a `velocity` grid over an FBm potential, density |v| / max |v|.
    cmd->get_option("--noise")->description(
        "perlin|fbm|turbulence|windy|wrinkled|dots|dots3d|marble|worley|curl");
    CLI::Option* amplitude = cmd->add_option(
        "--amplitude", f.amplitude,
        "curl: potential scale; velocity = amplitude*frequency*curl (world units per second)");
    amplitude->capture_default_str();
    CLI::Option* bias = cmd->get_option("--octave-bias");
    CLI::Option* omega = cmd->get_option("--omega");
    cmd->callback([o, amplitude, bias, omega] {
        NoiseOptions noise = o->noise;
        o->scene.field.curl = noise.noise == "curl";
        if (o->scene.field.curl) noise.noise = "fbm";  // the potential's noise
        if (!o->scene.field.curl && amplitude->count() > 0) {
            throw UserError("--amplitude applies to --noise curl only");
        }
        o->scene.field.noise = toNoiseSpec(noise);
        applyFieldDefaults(o->scene.field, bias->count() > 0, omega->count() > 0);
        resolveVolumeOptions(o->values, o->scene.volume);
        runSceneFromCli(o->scene, o->report);
    });
}

}  // namespace vdbnoise::cli
