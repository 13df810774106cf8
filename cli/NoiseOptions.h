#pragma once

/// @file NoiseOptions.h
/// @brief The noise options shared by `sample` and `field` (docs/CLI.md, Commands).

#include "vdbnoise/noise/Noise.h"

#include <CLI/CLI.hpp>

#include <string>

namespace vdbnoise::cli {

/// Raw option values as given on the command line.
struct NoiseOptions {
    std::string noise = "fbm";
    int octaves = 8;
    double omega = 0.5;
    double bias = 0.0;
    uint32_t seed = 0;
    double scale = 1.0;
    double variation = 0.2;
    std::string compat = "default";
    std::string feature = "F1";
    std::string metric = "euclidean";
    double density = 1.0;
};

/// Adds --noise, --octaves, --omega, --octave-bias, --seed, --scale, --variation, --compat,
/// --feature, --metric and --density.
void addNoiseOptions(CLI::App& cmd, NoiseOptions& options, const std::string& defaultNoise);

/// Converts and validates the options; throws UserError naming the bad option.
NoiseSpec toNoiseSpec(const NoiseOptions& options);

}  // namespace vdbnoise::cli
