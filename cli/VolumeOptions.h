#pragma once

/// @file VolumeOptions.h
/// @brief Options shared by the commands that write volumes (cloud, marble, field, run), and
///        the common way of running a scene: progress, statistics, messages.

#include "vdbnoise/scene/Scene.h"

#include <CLI/CLI.hpp>

#include <string>

namespace vdbnoise::cli {

/// Options for reporting, not part of the scene.
struct ReportOptions {
    bool quiet = false;  ///< no progress bar, no summary line
    bool stats = false;  ///< print sampler statistics on stdout
};

/// Raw values of the volume options (strings are parsed after CLI11 is done).
struct VolumeOptionValues {
    std::string compression = "blosc";
    double maxMemoryGiB = 0.0;
};

/// Adds -o/--output, --res, --threads, --half, --compression, --max-memory, --quiet, --stats.
void addVolumeOptions(CLI::App& cmd, VolumeSettings& volume, VolumeOptionValues& values,
                      ReportOptions& report, const std::string& defaultOutput);

/// Copies the parsed option values into the scene's volume settings (throws UserError).
void resolveVolumeOptions(const VolumeOptionValues& values, VolumeSettings& volume);

/// Runs a scene with a progress bar and Ctrl-C handling; prints the summary and statistics.
void runSceneFromCli(const Scene& scene, const ReportOptions& report);

}  // namespace vdbnoise::cli
