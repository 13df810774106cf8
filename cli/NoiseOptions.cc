#include "NoiseOptions.h"

#include "Commands.h"
#include "vdbnoise/Errors.h"

#include <cmath>
#include <sstream>

namespace vdbnoise::cli {

void addNoiseOptions(CLI::App& cmd, NoiseOptions& options, const std::string& defaultNoise)
{
    options.noise = defaultNoise;
    cmd.add_option("--noise", options.noise,
                   "perlin|fbm|turbulence|windy|wrinkled|dots|dots3d|marble|worley")
        ->capture_default_str();
    cmd.add_option("--octaves", options.octaves,
                   "most octaves (the footprint may allow fewer); at most 64")
        ->capture_default_str();
    cmd.add_option("--omega", options.omega, "weight ratio between octaves, in [0, 1]")
        ->capture_default_str();
    cmd.add_option("--octave-bias", options.bias, "octaves added to pbrt's count -1-log2(len)")
        ->capture_default_str();
    cmd.add_option("--seed", options.seed, "seed (0 is pbrt's noise)")->capture_default_str();
    cmd.add_option("--scale", options.scale, "marble: scale")->capture_default_str();
    cmd.add_option("--variation", options.variation, "marble: variation")->capture_default_str();
    cmd.add_option("--compat", options.compat,
                   "default|pbrt (pbrt: its Log2, float literals and turbulence)")
        ->check(CLI::IsMember({"default", "pbrt"}))
        ->capture_default_str();
    cmd.add_option("--feature", options.feature, "worley: F1|F2|F3|F4|F2-F1")
        ->capture_default_str();
    cmd.add_option("--metric", options.metric, "worley: euclidean|manhattan|chebyshev")
        ->capture_default_str();
    cmd.add_option("--density", options.density,
                   "worley: mean feature points per unit cube, in [0.01, 64]")
        ->capture_default_str();
}

NoiseSpec toNoiseSpec(const NoiseOptions& options)
{
    NoiseSpec spec;
    try {
        spec.type = parseNoiseType(options.noise);
        spec.fractal.maxOctaves = options.octaves;
        spec.fractal.omega = options.omega;
        spec.fractal.octaveBias = options.bias;
        spec.fractal.seed = options.seed;
        spec.fractal.compat = options.compat == "pbrt" ? Compat::Pbrt : Compat::Default;
        spec.scale = options.scale;
        spec.variation = options.variation;
        spec.worley.density = options.density;
        spec.worley.metric = parseWorleyMetric(options.metric);
        spec.worley.feature = parseWorleyFeature(options.feature);
        spec.worley.seed = options.seed;
        if (!(options.density >= kWorleyMinDensity && options.density <= kWorleyMaxDensity)) {
            std::ostringstream msg;
            msg << "--density must be in [" << kWorleyMinDensity << ", " << kWorleyMaxDensity
                << "] (Worley feature points per unit cube), got " << options.density;
            throw ValueError(msg.str());
        }
        if (options.octaves > kMaxOctaveLimit) {
            throw ValueError("--octaves must be at most " + std::to_string(kMaxOctaveLimit) +
                             ", got " + std::to_string(options.octaves));
        }
        // validate() takes a NaN bias for kAutoOctaveBias; a bias the user gives is a number.
        if (std::isnan(options.bias)) throw ValueError("octave bias must be finite");
        validate(spec);
    } catch (const ValueError& e) {
        throw UserError(e.what());
    }
    return spec;
}

}  // namespace vdbnoise::cli
