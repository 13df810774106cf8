// libFuzzer target for the CSV reader of `vdbnoise sample` (cli/Csv.h) and the point evaluation
// behind it: any input either reads or throws cli::UserError (anything else, a crash or a
// sanitizer report is a finding); every row read has one value per header column, and every
// noise evaluated at the row's point and footprint is finite (docs/NOISE.md, Numerical stability:
// non-finite input never yields NaN or Inf).

#include "Commands.h"
#include "Csv.h"

#include "vdbnoise/noise/Noise.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

/// Most rows evaluated per input, so that a long input stays fast.
constexpr int kMaxEvaluatedRows = 16;

void evaluateRow(const std::vector<double>& row, unsigned selector)
{
    using namespace vdbnoise;
    const auto at = [&](size_t i) { return i < row.size() ? row[i] : 0.0; };
    const glm::dvec3 p(at(0), at(1), at(2));
    const glm::dvec3 dpdx(at(3), at(4), at(5)), dpdy(at(6), at(7), at(8));
    static const NoiseType kTypes[] = {
        NoiseType::Perlin, NoiseType::FBm,      NoiseType::Turbulence,
        NoiseType::Windy,  NoiseType::Wrinkled, NoiseType::Dots,
        NoiseType::Dots3D, NoiseType::Marble,   NoiseType::Worley};
    NoiseSpec spec;
    spec.type = kTypes[selector % 9];
    spec.fractal.compat = (selector >> 4) & 1 ? Compat::Pbrt : Compat::Default;
    spec.fractal.seed = selector >> 8;
    spec.worley.feature = WorleyFeature((selector >> 5) % 5);
    spec.worley.metric = WorleyMetric((selector >> 2) % 3);
    const Precision precision = (selector >> 3) & 1 ? Precision::Float : Precision::Double;
    double out[3] = {0, 0, 0};
    evaluate(spec, p, dpdx, dpdy, precision, out);
    for (size_t c = 0; c < channelNames(spec.type).size(); ++c) {
        if (!std::isfinite(out[c])) {
            std::fprintf(stderr, "FuzzSampleCsv: %s gave %g at (%g, %g, %g)\n",
                         noiseTypeName(spec.type), out[c], p.x, p.y, p.z);
            std::abort();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    try {
        vdbnoise::cli::CsvReader csv(in);
        std::vector<double> row;
        unsigned selector = size > 0 ? data[0] : 0;
        for (int n = 0; csv.next(row); ++n) {
            if (row.size() != csv.header().size()) {
                std::fprintf(stderr, "FuzzSampleCsv: %zu values for %zu columns\n", row.size(),
                             csv.header().size());
                std::abort();
            }
            if (n < kMaxEvaluatedRows) evaluateRow(row, selector++ * 2654435761u);
        }
    } catch (const vdbnoise::cli::UserError&) {
        // the documented failure: a message naming the line and column
    }
    return 0;
}
