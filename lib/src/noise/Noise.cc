#include "vdbnoise/noise/Noise.h"

#include "vdbnoise/Errors.h"

#include "noise/NameTable.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace vdbnoise {

namespace {

constexpr detail::NamedValue<NoiseType> kNoiseNames[] = {
    {NoiseType::Perlin, "perlin"},         {NoiseType::FBm, "fbm"},
    {NoiseType::Turbulence, "turbulence"}, {NoiseType::Windy, "windy"},
    {NoiseType::Wrinkled, "wrinkled"},     {NoiseType::Dots, "dots"},
    {NoiseType::Dots3D, "dots3d"},         {NoiseType::Marble, "marble"},
    {NoiseType::Worley, "worley"},
};

template <typename Real>
void evaluateAs(const NoiseSpec& spec, const glm::dvec3& p, const glm::dvec3& dpdx,
                const glm::dvec3& dpdy, double* out)
{
    switch (spec.type) {
        case NoiseType::Perlin:
            out[0] = perlin<Real>(p, detail::seedOffset(spec.fractal.seed, 0));
            return;
        case NoiseType::FBm: out[0] = fbm<Real>(p, dpdx, dpdy, spec.fractal); return;
        case NoiseType::Turbulence: out[0] = turbulence<Real>(p, dpdx, dpdy, spec.fractal); return;
        case NoiseType::Windy:
            out[0] = windy<Real>(p, dpdx, dpdy, spec.fractal.seed, spec.fractal.compat);
            return;
        case NoiseType::Wrinkled: out[0] = wrinkled<Real>(p, dpdx, dpdy, spec.fractal); return;
        case NoiseType::Dots: out[0] = polkaDots2D<Real>(p.x, p.y).inside ? 1.0 : 0.0; return;
        case NoiseType::Dots3D: out[0] = polkaDots3D<Real>(p).inside ? 1.0 : 0.0; return;
        case NoiseType::Marble: {
            const glm::dvec3 rgb =
                marble<Real>(p, dpdx, dpdy, MarbleParams{spec.scale, spec.variation, spec.fractal});
            out[0] = rgb.x, out[1] = rgb.y, out[2] = rgb.z;
            return;
        }
        case NoiseType::Worley: out[0] = worley(p, spec.worley); return;  // exact in double
    }
}

}  // namespace

double gridOctaveBias(NoiseType type)
{
    return type == NoiseType::Turbulence || type == NoiseType::Wrinkled ? kGridTurbulenceOctaveBias
                                                                        : kGridOctaveBias;
}

double resolvedOctaveBias(const NoiseSpec& spec, bool inGrid)
{
    const double bias = spec.fractal.octaveBias;
    if (!isAutoOctaveBias(bias)) return bias;
    // The Nyquist weighting follows the grid's limit itself: no bias.
    if (spec.fractal.weighting == OctaveWeighting::Nyquist) return 0.0;
    return inGrid ? gridOctaveBias(spec.type) : 0.0;
}

ValueRange naturalRange(const NoiseSpec& spec, double octaves)
{
    constexpr double kFbmK = 3.5, kTurbulenceK = 4.0;
    switch (spec.type) {
        case NoiseType::Perlin: return {-kFbmK * kPerlinStd, kFbmK * kPerlinStd};
        case NoiseType::FBm: {
            double w2 = 0;
            octaveSchedule(octaves, spec.fractal).forEachFbmOctave([&](const Octave& o) {
                w2 += (o.weight * o.blend) * (o.weight * o.blend);
            });
            const double b = kFbmK * kPerlinStd * std::sqrt(w2);
            return b > 0 ? ValueRange{-b, b} : ValueRange{-kFbmK * kPerlinStd, kFbmK * kPerlinStd};
        }
        case NoiseType::Turbulence:
        case NoiseType::Wrinkled: {
            const OctaveSchedule schedule = octaveSchedule(octaves, spec.fractal);
            const OctaveRule& rule = schedule.rule();
            const double varAbs = kPerlinStd * kPerlinStd - kPerlinMeanAbs * kPerlinMeanAbs;
            double mean = 0, var = 0;
            schedule.forEachTurbulenceTerm([&](const Octave& o, TurbulenceTerm term) {
                switch (term) {
                    case TurbulenceTerm::Abs:
                        mean += o.weight * kPerlinMeanAbs;
                        var += o.weight * o.weight * varAbs;
                        break;
                    case TurbulenceTerm::Lerp:
                        mean += o.weight *
                                (rule.partialMean + o.blend * (kPerlinMeanAbs - rule.partialMean));
                        var += o.weight * o.weight * o.blend * o.blend * varAbs;
                        break;
                    case TurbulenceTerm::Mean: mean += o.weight * rule.clampedMean; break;
                }
            });
            const double sd = std::sqrt(var);
            if (!(sd > 0)) return {0.0, std::max(1.0, 2 * mean)};
            return {std::max(0.0, mean - kTurbulenceK * sd), mean + kTurbulenceK * sd};
        }
        case NoiseType::Windy: return {-0.15, 0.15};
        case NoiseType::Worley:
        case NoiseType::Dots:
        case NoiseType::Dots3D:
        case NoiseType::Marble: return {0.0, 1.0};
    }
    return {0.0, 1.0};
}

const char* noiseTypeName(NoiseType type)
{
    return detail::nameOf(kNoiseNames, type);
}

NoiseType parseNoiseType(const std::string& name)
{
    return detail::valueNamed(kNoiseNames, name, "noise", /*ignoreCase=*/false);
}

std::vector<std::string> channelNames(NoiseType type)
{
    switch (type) {
        case NoiseType::Marble: return {"r", "g", "b"};
        case NoiseType::Dots:
        case NoiseType::Dots3D: return {"inside"};
        default: return {"value"};
    }
}

void validate(const NoiseSpec& spec)
{
    const FractalParams& f = spec.fractal;
    if (!(f.omega >= 0.0 && f.omega <= 1.0)) {
        std::ostringstream msg;
        msg << "omega must be in [0, 1], got " << f.omega;
        throw ValueError(msg.str());
    }
    if (f.maxOctaves < 0) {
        throw ValueError("octaves must be >= 0, got " + std::to_string(f.maxOctaves));
    }
    if (std::isinf(f.octaveBias)) throw ValueError("octave bias must be finite");
    if (!std::isfinite(spec.scale) || spec.scale <= 0.0) {
        std::ostringstream msg;
        msg << "scale must be finite and > 0, got " << spec.scale;
        throw ValueError(msg.str());
    }
    if (!std::isfinite(spec.variation)) {
        std::ostringstream msg;
        msg << "variation must be finite, got " << spec.variation;
        throw ValueError(msg.str());
    }
    validate(spec.worley);
}

void evaluate(const NoiseSpec& spec, const glm::dvec3& p, const glm::dvec3& dpdx,
              const glm::dvec3& dpdy, Precision precision, double* out)
{
    if (isAutoOctaveBias(spec.fractal.octaveBias)) {
        NoiseSpec atPoints = spec;
        atPoints.fractal.octaveBias = resolvedOctaveBias(spec, /*inGrid=*/false);
        evaluate(atPoints, p, dpdx, dpdy, precision, out);
        return;
    }
    if (precision == Precision::Double) {
        evaluateAs<double>(spec, p, dpdx, dpdy, out);
    } else {
        evaluateAs<float>(spec, p, dpdx, dpdy, out);
    }
}

}  // namespace vdbnoise
