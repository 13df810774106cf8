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

/// Adds the volume settings' options (-o/--output, --res, --threads, --half, --compression,
/// --max-memory; visitParams(VolumeSettings&)), then --quiet and --stats.
void addVolumeOptions(CLI::App& cmd, VolumeSettings& volume, ReportOptions& report,
                      const std::string& defaultOutput);

/// Adds the options of a volume's parameters (visitParams) to cmd.
template <typename P>
void addParamOptions(CLI::App& cmd, P& params);

/// Runs a scene with a progress bar and Ctrl-C handling; prints the summary and statistics.
/// A value out of range is reported with the option that gave it ("--coverage must be in
/// [0, 1], got 2") unless fromFile (the scene came from a file, which names the key itself).
void runSceneFromCli(const Scene& scene, const ReportOptions& report, bool fromFile = false);

}  // namespace vdbnoise::cli

#include "ParamOptions.h"

namespace vdbnoise::cli {

template <typename P>
void addParamOptions(CLI::App& cmd, P& params)
{
    visitParams(params, OptionBinder(cmd));
}

}  // namespace vdbnoise::cli
