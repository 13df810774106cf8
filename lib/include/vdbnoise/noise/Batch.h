#pragma once

/// @file Batch.h
/// @brief Evaluation at arbitrary points in bulk for simulation code (particles, solver
///        samples): noise values, curl-noise velocities and FBm gradients, threaded with TBB.
///
/// Every output depends only on its own input point, and the work is split into blocks of
/// kBatchGrainSize points, so results are bit-identical for any thread count and with
/// `threaded = false`. Parameters are validated once per call (ValueError names the bad one).
///
/// @code
/// vdbnoise::NoiseSpec spec;                         // FBm with pbrt's defaults
/// const std::vector<glm::dvec3> points = {{0.1, 0.2, 0.3}, {4.5, 6.7, 8.9}};
/// std::vector<double> values =
///     vdbnoise::evaluateBatch(spec, points, vdbnoise::Precision::Double);
/// // values[i] == vdbnoise::fbm(points[i], glm::dvec3(0), glm::dvec3(0), spec.fractal)
/// @endcode

#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Gradient.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Perlin.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <vector>

namespace vdbnoise {

/// Points per TBB task in the batch functions (fixed, so the split does not depend on threads).
inline constexpr size_t kBatchGrainSize = 256;

/// Evaluates spec at count points as point samples (zero footprint: every octave up to
/// maxOctaves), writing count × channelNames(spec.type).size() values to out, point by point.
void evaluateBatch(const NoiseSpec& spec, const glm::dvec3* points, size_t count,
                   Precision precision, double* out, bool threaded = true);

/// evaluateBatch over a vector of points, returning points.size() × channels values.
std::vector<double> evaluateBatch(const NoiseSpec& spec, const std::vector<glm::dvec3>& points,
                                  Precision precision, bool threaded = true);

/// Curl-noise velocity curlNoise(p, octaves, params) at count points, written to out.
void curlBatch(const glm::dvec3* points, size_t count, double octaves, const FractalParams& params,
               Precision precision, glm::dvec3* out, bool threaded = true);

/// curlBatch over a vector of points, returning one velocity per point.
std::vector<glm::dvec3> curlBatch(const std::vector<glm::dvec3>& points, double octaves,
                                  const FractalParams& params, Precision precision,
                                  bool threaded = true);

/// FBm value and analytic gradient fbmWithGradient(p, octaves, params) at count points.
void fbmGradientBatch(const glm::dvec3* points, size_t count, double octaves,
                      const FractalParams& params, Precision precision, ValueGradient<double>* out,
                      bool threaded = true);

/// fbmGradientBatch over a vector of points, returning one value and gradient per point.
std::vector<ValueGradient<double>> fbmGradientBatch(const std::vector<glm::dvec3>& points,
                                                    double octaves, const FractalParams& params,
                                                    Precision precision, bool threaded = true);

}  // namespace vdbnoise
