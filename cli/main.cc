// vdbnoise: command-line front end of the library. Parses, reports and calls the library.

#include "Commands.h"
#include "HeapTuning.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/version.h"

#include <algorithm>
#include <cctype>
#include <csignal>
#include <exception>
#include <iostream>
#include <string>

namespace {

int fail(const std::string& message)
{
    // One printable line: newlines become spaces, other control bytes '?'. OpenVDB's exceptions
    // start with their type name ("IoError: cannot write ..."), which says nothing to a user.
    std::string line = message;
    const size_t colon = line.find("Error: ");
    if (colon != std::string::npos && colon > 0 &&
        std::isupper(static_cast<unsigned char>(line[0])) &&
        std::all_of(line.begin(), line.begin() + colon,
                    [](char c) { return std::isalpha(static_cast<unsigned char>(c)); })) {
        line.erase(0, colon + 7);
    }
    for (char& c : line) {
        if (c == '\n' || c == '\r' || c == '\t')
            c = ' ';
        else if ((unsigned char)c < 0x20 || c == 0x7f)
            c = '?';
    }
    std::cerr << "vdbnoise: error: " << line << std::endl;
    return 1;
}

}  // namespace

int main(int argc, char** argv)
{
    // A write past a file size limit (ulimit -f) then fails with EFBIG, reported as an error,
    // instead of killing the process with SIGXFSZ.
    std::signal(SIGXFSZ, SIG_IGN);
    if (argc > 1) {
        const std::string command = argv[1];
        if (command == "cloud" || command == "marble" || command == "field" || command == "run") {
            vdbnoise::cli::tuneHeapForVolumes();
        }
    }
    CLI::App app{"vdbnoise " VDBNOISE_VERSION_STRING
                 ": procedural noise (Perlin, FBm, Worley, pbrt textures) sampled into sparse "
                 "OpenVDB volumes"};
    app.set_version_flag("--version", std::string(VDBNOISE_VERSION_STRING));
    app.require_subcommand(1);
    vdbnoise::cli::addCloudCommand(app);
    vdbnoise::cli::addCloudscapeCommand(app);
    vdbnoise::cli::addMarbleCommand(app);
    vdbnoise::cli::addFieldCommand(app);
    vdbnoise::cli::addRunCommand(app);
    vdbnoise::cli::addSampleCommand(app);
    vdbnoise::cli::addPointsCommand(app);
    vdbnoise::cli::addSliceCommand(app);
    vdbnoise::cli::addInfoCommand(app);
    vdbnoise::cli::addMergeCommand(app);

    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        std::string valid;
        for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
            known = known || sub->get_name() == argv[1];
            valid += (valid.empty() ? "" : ", ") + sub->get_name();
        }
        if (!known)
            return fail(std::string("unknown subcommand '") + argv[1] + "' (valid: " + valid + ")");
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return fail(e.what());
    } catch (const vdbnoise::Cancelled&) {
        std::cerr << "vdbnoise: cancelled" << std::endl;
        return 130;
    } catch (const std::exception& e) {
        return fail(e.what());
    }
    return 0;
}
