// vdbnoise sample: evaluates a noise at the points of a CSV on standard input (docs/CLI.md,
// Commands).

#include "Commands.h"
#include "Csv.h"
#include "NoiseOptions.h"

#include "vdbnoise/noise/Noise.h"

#include <cstdio>
#include <iostream>
#include <memory>

namespace vdbnoise::cli {

namespace {

struct SampleOptions {
    NoiseSpec noise;
    std::string precision = "double";
};

const char* const kFootprintColumns[6] = {"dpdx_x", "dpdx_y", "dpdx_z",
                                          "dpdy_x", "dpdy_y", "dpdy_z"};

void runSample(const SampleOptions& options)
{
    NoiseSpec spec = options.noise;
    checkNoiseOptions(spec);
    const Precision precision = options.precision == "float" ? Precision::Float : Precision::Double;

    CsvReader csv(std::cin);
    // Coordinates: x,y,z; 2D dots also take s,t (pbrt's texture coordinates) and need no z.
    const bool planar = spec.type == NoiseType::Dots;
    int cx = csv.column("x"), cy = csv.column("y"), cz = csv.column("z");
    if (planar && cx < 0 && cy < 0) cx = csv.column("s"), cy = csv.column("t");
    const char* required[3] = {planar && csv.column("x") < 0 ? "s" : "x",
                               planar && csv.column("y") < 0 ? "t" : "y", "z"};
    const int coords[3] = {cx, cy, cz};
    for (int a = 0; a < (planar ? 2 : 3); ++a) {
        if (coords[a] < 0) {
            throw UserError(std::string("line ") + std::to_string(csv.line()) +
                            ": the header has no column '" + required[a] + "'");
        }
    }
    int fp[6];
    int present = 0;
    for (int i = 0; i < 6; ++i) present += (fp[i] = csv.column(kFootprintColumns[i])) >= 0;
    if (present != 0 && present != 6) {
        for (int i = 0; i < 6; ++i) {
            if (fp[i] < 0) {
                throw UserError("line " + std::to_string(csv.line()) +
                                ": footprint columns are incomplete: no column '" +
                                kFootprintColumns[i] + "'");
            }
        }
    }

    const std::vector<std::string> channels = channelNames(spec.type);
    std::string out;
    for (size_t c = 0; c < channels.size(); ++c) out += (c ? "," : "") + channels[c];
    out += '\n';

    std::vector<double> row;
    double values[3];
    char number[40];
    while (csv.next(row)) {
        const glm::dvec3 p(row[cx], row[cy], cz >= 0 ? row[cz] : 0.0);
        glm::dvec3 dpdx(0), dpdy(0);
        if (present == 6) {
            dpdx = glm::dvec3(row[fp[0]], row[fp[1]], row[fp[2]]);
            dpdy = glm::dvec3(row[fp[3]], row[fp[4]], row[fp[5]]);
        }
        evaluate(spec, p, dpdx, dpdy, precision, values);
        for (size_t c = 0; c < channels.size(); ++c) {
            std::snprintf(number, sizeof(number), "%.17g", values[c]);
            if (c) out += ',';
            out += number;
        }
        out += '\n';
        writeCsvChunk(out);
    }
    finishCsvOutput(out);
}

}  // namespace

void addSampleCommand(CLI::App& app)
{
    auto options = std::make_shared<SampleOptions>();
    CLI::App* cmd = app.add_subcommand(
        "sample",
        "evaluate a noise at points: CSV x,y,z[,dpdx_x..dpdy_z] on stdin, CSV values on stdout");
    addNoiseOptions(*cmd, options->noise);
    cmd->add_option("--precision", options->precision, "double|float kernel arithmetic")
        ->check(CLI::IsMember({"double", "float"}))
        ->capture_default_str();
    cmd->callback([options] { runSample(*options); });
}

}  // namespace vdbnoise::cli
