// vdbnoise points: lists the Worley feature points of a cube or of a block of cubes
// (docs/CLI.md, Commands; docs/NOISE.md, Worley).

#include "Commands.h"
#include "Csv.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Worley.h"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

namespace vdbnoise::cli {

namespace {

/// Most cubes a --block may hold.
constexpr uint64_t kMaxBlockCubes = 1000000;

struct PointsOptions {
    std::string cell;
    std::string block;
    double density = 1.0;
    uint32_t seed = 0;
    CLI::Option* cellOption = nullptr;
    CLI::Option* blockOption = nullptr;
};

/// Parses a comma-separated list of exactly count 64-bit integers given to option.
std::vector<int64_t> parseIndexList(const std::string& option, const std::string& text,
                                    size_t count)
{
    const std::string expected = option + " takes " + std::to_string(count) +
                                 " comma-separated integers, got '" + text + "'";
    const std::vector<std::string> fields = splitCsvLine(text);
    if (fields.size() != count) throw UserError(expected);
    std::vector<int64_t> values;
    for (const std::string& f : fields) {
        const char* begin = f.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(begin, &end, 10);
        if (f.empty() || end != begin + f.size()) throw UserError(expected);
        if (errno == ERANGE) {
            throw UserError(option + ": '" + f + "' is outside the range of a 64-bit integer");
        }
        values.push_back(int64_t(v));
    }
    return values;
}

void runPoints(const PointsOptions& options)
{
    const bool hasCell = options.cellOption->count() > 0;
    const bool hasBlock = options.blockOption->count() > 0;
    if (hasCell == hasBlock) {
        throw UserError("give exactly one of --cell I,J,K or --block I0,J0,K0,I1,J1,K1");
    }

    // The inclusive block of cubes [lo, hi].
    glm::i64vec3 lo, hi;
    if (hasCell) {
        const std::vector<int64_t> c = parseIndexList("--cell", options.cell, 3);
        lo = hi = glm::i64vec3(c[0], c[1], c[2]);
    } else {
        const std::vector<int64_t> b = parseIndexList("--block", options.block, 6);
        lo = glm::i64vec3(b[0], b[1], b[2]);
        hi = glm::i64vec3(b[3], b[4], b[5]);
    }
    uint64_t extent[3];
    uint64_t cubes = 1;
    for (int a = 0; a < 3; ++a) {
        if (hi[a] < lo[a]) {
            throw UserError(std::string("--block: ") + "IJK"[a] + "1 = " + std::to_string(hi[a]) +
                            " is less than " + "IJK"[a] + "0 = " + std::to_string(lo[a]));
        }
        const uint64_t span = uint64_t(hi[a]) - uint64_t(lo[a]);  // exact: hi ≥ lo
        if (span >= kMaxBlockCubes) cubes = kMaxBlockCubes + 1;
        extent[a] = span + 1;
        if (cubes <= kMaxBlockCubes) cubes *= extent[a];
    }
    if (cubes > kMaxBlockCubes) {
        throw UserError("--block holds more than " + std::to_string(kMaxBlockCubes) +
                        " cubes; list a smaller block");
    }

    std::unique_ptr<WorleyPointProcess> process;
    try {
        process = std::make_unique<WorleyPointProcess>(options.density, options.seed);
    } catch (const ValueError&) {
        std::ostringstream msg;
        msg << "--density must be in [" << kWorleyMinDensity << ", " << kWorleyMaxDensity
            << "] (Worley feature points per unit cube), got " << options.density;
        throw UserError(msg.str());
    }

    // Rows: i outermost, then j, k innermost; each cube's points in generation order.
    std::string out = "i,j,k,x,y,z\n";
    char row[160];
    for (uint64_t a = 0; a < extent[0]; ++a) {
        for (uint64_t b = 0; b < extent[1]; ++b) {
            for (uint64_t c = 0; c < extent[2]; ++c) {
                const glm::i64vec3 cube(lo.x + int64_t(a), lo.y + int64_t(b), lo.z + int64_t(c));
                const glm::dvec3 corner(double(cube.x), double(cube.y), double(cube.z));
                process->forEachOffset(cube, [&](const glm::dvec3& o) {
                    const glm::dvec3 p = corner + o;
                    std::snprintf(row, sizeof(row),
                                  "%" PRId64 ",%" PRId64 ",%" PRId64 ",%.17g,%.17g,%.17g\n", cube.x,
                                  cube.y, cube.z, p.x, p.y, p.z);
                    out += row;
                });
                writeCsvChunk(out);
            }
        }
    }
    finishCsvOutput(out);
}

}  // namespace

void addPointsCommand(CLI::App& app)
{
    auto options = std::make_shared<PointsOptions>();
    CLI::App* cmd = app.add_subcommand(
        "points",
        "list the Worley feature points of a cube or an inclusive block of cubes as CSV "
        "i,j,k,x,y,z (i outermost, k innermost; x,y,z in noise space)");
    options->cellOption = cmd->add_option("--cell", options->cell, "one cube: I,J,K");
    options->blockOption = cmd->add_option(
        "--block", options->block, "inclusive block of cubes: I0,J0,K0,I1,J1,K1 (at most 1e6)");
    cmd->add_option("--density", options->density,
                    "mean feature points per unit cube, in [0.01, 64]")
        ->capture_default_str();
    cmd->add_option("--seed", options->seed, "seed of the point process")->capture_default_str();
    cmd->callback([options] { runPoints(*options); });
}

}  // namespace vdbnoise::cli
