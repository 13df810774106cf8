#pragma once

/// @file Commands.h
/// @brief The subcommands of the vdbnoise CLI. Each file registers one subcommand; no file here
///        holds algorithm code, only parsing, reporting and calls into the library.

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>

namespace vdbnoise::cli {

/// A user error: printed as "vdbnoise: error: <what>" with exit code 1.
class UserError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Registers `vdbnoise sample`.
void addSampleCommand(CLI::App& app);

/// Registers `vdbnoise cloud`.
void addCloudCommand(CLI::App& app);

/// Registers `vdbnoise cloudscape`.
void addCloudscapeCommand(CLI::App& app);

/// Registers `vdbnoise marble`.
void addMarbleCommand(CLI::App& app);

/// Registers `vdbnoise field`.
void addFieldCommand(CLI::App& app);

/// Registers `vdbnoise run`.
void addRunCommand(CLI::App& app);

/// Registers `vdbnoise points`.
void addPointsCommand(CLI::App& app);

/// Registers `vdbnoise slice`.
void addSliceCommand(CLI::App& app);

/// Registers `vdbnoise info`.
void addInfoCommand(CLI::App& app);

/// `vdbnoise merge PARTS... -o OUT`: joins the bricks of one volume.
void addMergeCommand(CLI::App& app);

}  // namespace vdbnoise::cli
