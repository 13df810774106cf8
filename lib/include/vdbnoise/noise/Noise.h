#pragma once

/// @file Noise.h
/// @brief Point evaluation of any noise the library offers, chosen at run time: the API behind
///        `vdbnoise sample` and the reference the sampler is tested against.

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Textures.h"
#include "vdbnoise/noise/Worley.h"

#include <glm/vec3.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace vdbnoise {

/// The noises and textures that can be evaluated at points.
enum class NoiseType { Perlin, FBm, Turbulence, Windy, Wrinkled, Dots, Dots3D, Marble, Worley };

/// The "automatic" octave bias, NoiseSpec's default for `fractal.octaveBias` (a NaN, so test it
/// with isAutoOctaveBias, never ==): 0, pbrt's rule, where the spec is evaluated at points
/// (evaluate, evaluateBatch), and gridOctaveBias(type) where it is sampled into a grid
/// (noiseField). Any finite bias is used as given everywhere (Compat::Pbrt ignores the bias).
/// Scenes store the resolved number.
inline constexpr double kAutoOctaveBias = std::numeric_limits<double>::quiet_NaN();

/// True for kAutoOctaveBias (any NaN).
inline bool isAutoOctaveBias(double bias)
{
    return std::isnan(bias);
}

/// FractalParams' defaults with the automatic octave bias: NoiseSpec's fractal.
inline FractalParams autoBiasFractalParams()
{
    FractalParams params;
    params.octaveBias = kAutoOctaveBias;
    return params;
}

/// Everything that defines a noise at a point, with pbrt's defaults.
struct NoiseSpec {
    /// Which noise.
    NoiseType type = NoiseType::FBm;
    /// Octaves, omega, bias, seed and compatibility (fractals, wrinkled, marble's FBm). The bias
    /// defaults to kAutoOctaveBias: 0 at points, gridOctaveBias(type) in grids.
    FractalParams fractal = autoBiasFractalParams();
    /// Marble's scale (its FBm parameters are `fractal`).
    double scale = 1.0;
    /// Marble's variation.
    double variation = 0.2;
    /// Worley's density, metric, feature and seed.
    WorleyParams worley{};
};

/// The name used on the command line and in scenes ("perlin", "fbm", ...).
const char* noiseTypeName(NoiseType type);

/// Parses a name from noiseTypeName; throws ValueError listing the valid names otherwise.
NoiseType parseNoiseType(const std::string& name);

/// The octave bias grids use by default for a noise: kGridTurbulenceOctaveBias for turbulence
/// and wrinkled, kGridOctaveBias otherwise (the best found by bench/vdbnoise_bench's search).
double gridOctaveBias(NoiseType type);

/// The octave bias spec uses: spec.fractal.octaveBias if it is set, otherwise (kAutoOctaveBias)
/// gridOctaveBias(spec.type) in a grid (inGrid) and 0 at points.
double resolvedOctaveBias(const NoiseSpec& spec, bool inGrid);

/// A default value range [low, high], mapped to density [0, 1].
struct ValueRange {
    double low = 0, high = 1;
};

/// Standard deviation of Perlin noise over space (docs/NOISE.md).
inline constexpr double kPerlinStd = 0.268;

/// The default value range of spec sampled with the continuous octave count `octaves` (the n of
/// octaveCount for the grid's footprint and spec.fractal, with the resolved bias), so that at
/// most 0.1% of voxels fall outside it: FBm ±3.5·σ with σ = 0.268·sqrt(Σ (ωⁱ·blendᵢ)²) over the
/// schedule's octaves (Perlin: one octave); turbulence and wrinkled mean ± 4·σ (low at least 0),
/// mean Σ ωⁱ·E|N| and σ² = Σ (ωⁱ·blendᵢ)²·Var|N|. k measured on 4·10⁵ points for ω 0.5–0.85
/// and 1–8 octaves: at most 3.2 for FBm, 3.73 (upper) / 2.64 (lower) for turbulence. Windy
/// ±0.15, Worley, dots and marble [0, 1] as before.
ValueRange naturalRange(const NoiseSpec& spec, double octaves);

/// Names of the output channels of a noise ("value"; marble "r,g,b"; dots "inside").
std::vector<std::string> channelNames(NoiseType type);

/// Checks every parameter of spec; throws ValueError naming the first bad one (the octave bias
/// must be finite or kAutoOctaveBias).
void validate(const NoiseSpec& spec);

/// Evaluates spec at p with footprint differentials dpdx, dpdy (zero: a point sample, so the
/// maximum octave count; an automatic octave bias is 0 here), writing
/// channelNames(spec.type).size() values to out.
void evaluate(const NoiseSpec& spec, const glm::dvec3& p, const glm::dvec3& dpdx,
              const glm::dvec3& dpdy, Precision precision, double* out);

}  // namespace vdbnoise
