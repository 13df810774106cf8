#pragma once

/// @file NoiseOptions.h
/// @brief The noise options shared by `sample` and `field` (docs/CLI.md, Commands).

#include "vdbnoise/noise/Noise.h"

#include <CLI/CLI.hpp>

namespace vdbnoise::cli {

/// Adds --noise, --octaves, --omega, --octave-bias, --seed, --scale, --variation, --compat,
/// --feature, --metric and --density, bound to spec (visitNoiseParams in scene/Scene.h).
void addNoiseOptions(CLI::App& cmd, NoiseSpec& spec);

/// Checks the options of a noise and gives Worley the noise's seed; throws UserError naming the
/// bad option.
void checkNoiseOptions(NoiseSpec& spec);

}  // namespace vdbnoise::cli
