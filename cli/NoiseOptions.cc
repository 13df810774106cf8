#include "NoiseOptions.h"

#include "Commands.h"
#include "ParamOptions.h"

#include "vdbnoise/Errors.h"

#include <sstream>

namespace vdbnoise::cli {

void addNoiseOptions(CLI::App& cmd, NoiseSpec& spec)
{
    // At points the automatic bias is pbrt's rule, 0: say so in --help (and a NaN the user gives
    // is refused by the range check instead of meaning "automatic").
    spec.fractal.octaveBias = 0.0;
    OptionBinder bind(cmd);
    bind(ParamInfo{"noise", {}, "perlin|fbm|turbulence|windy|wrinkled|dots|dots3d|marble|worley"},
         spec.type);
    visitNoiseParams(spec.fractal, spec.scale, spec.variation, spec.worley, bind);
}

void checkNoiseOptions(NoiseSpec& spec)
{
    spec.worley.seed = spec.fractal.seed;
    // The command line's own messages for the two limits it adds to the noise library's checks
    // (the library clamps octaves above 64; scene files report these as out of range).
    const double density = spec.worley.density;
    if (!(density >= kWorleyMinDensity && density <= kWorleyMaxDensity)) {
        std::ostringstream msg;
        msg << "--density must be in [" << kWorleyMinDensity << ", " << kWorleyMaxDensity
            << "] (Worley feature points per unit cube), got " << density;
        throw UserError(msg.str());
    }
    if (spec.fractal.maxOctaves > kMaxOctaveLimit) {
        throw UserError("--octaves must be at most " + std::to_string(kMaxOctaveLimit) + ", got " +
                        std::to_string(spec.fractal.maxOctaves));
    }
    try {
        validate(spec);
    } catch (const ValueError& e) {
        throw UserError(e.what());
    }
}

}  // namespace vdbnoise::cli
