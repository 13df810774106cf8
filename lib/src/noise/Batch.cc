#include "vdbnoise/noise/Batch.h"

#include "vdbnoise/Errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <sstream>
#include <string>

namespace vdbnoise {

namespace {

/// Runs body(i) for i in [0, count), in blocks of kBatchGrainSize on TBB when threaded.
template <typename Body>
void forEachPoint(size_t count, bool threaded, const Body& body)
{
    if (!threaded || count <= kBatchGrainSize) {
        for (size_t i = 0; i < count; ++i) body(i);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, kBatchGrainSize),
                      [&body](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) body(i);
                      });
}

/// Throws ValueError if count > 0 and either pointer is null.
void checkPointers(const void* points, const void* out, size_t count)
{
    if (count == 0) return;
    if (points == nullptr)
        throw ValueError("points is null for a batch of " + std::to_string(count));
    if (out == nullptr) throw ValueError("out is null for a batch of " + std::to_string(count));
}

/// Checks fractal parameters through validate(NoiseSpec) and the continuous octave count.
void validateFractal(const FractalParams& params, double octaves)
{
    NoiseSpec spec;
    spec.type = NoiseType::FBm;
    spec.fractal = params;
    validate(spec);
    if (!(octaves >= 0.0)) {
        std::ostringstream msg;
        msg << "octave count must be >= 0, got " << octaves;
        throw ValueError(msg.str());
    }
}

/// A float result widened to double.
template <typename Real>
ValueGradient<double> toDouble(const ValueGradient<Real>& vg)
{
    ValueGradient<double> r;
    r.value = double(vg.value);
    r.gradient = glm::dvec3(vg.gradient);
    return r;
}

}  // namespace

void evaluateBatch(const NoiseSpec& spec, const glm::dvec3* points, size_t count,
                   Precision precision, double* out, bool threaded)
{
    validate(spec);
    checkPointers(points, out, count);
    const size_t channels = channelNames(spec.type).size();
    const glm::dvec3 zero(0.0);
    forEachPoint(count, threaded, [&](size_t i) {
        evaluate(spec, points[i], zero, zero, precision, out + i * channels);
    });
}

std::vector<double> evaluateBatch(const NoiseSpec& spec, const std::vector<glm::dvec3>& points,
                                  Precision precision, bool threaded)
{
    std::vector<double> out(points.size() * channelNames(spec.type).size());
    evaluateBatch(spec, points.data(), points.size(), precision, out.data(), threaded);
    return out;
}

void curlBatch(const glm::dvec3* points, size_t count, double octaves, const FractalParams& params,
               Precision precision, glm::dvec3* out, bool threaded)
{
    validateFractal(params, octaves);
    checkPointers(points, out, count);
    if (precision == Precision::Double) {
        forEachPoint(count, threaded,
                     [&](size_t i) { out[i] = curlNoise<double>(points[i], octaves, params); });
    } else {
        forEachPoint(count, threaded, [&](size_t i) {
            out[i] = glm::dvec3(curlNoise<float>(points[i], octaves, params));
        });
    }
}

std::vector<glm::dvec3> curlBatch(const std::vector<glm::dvec3>& points, double octaves,
                                  const FractalParams& params, Precision precision, bool threaded)
{
    std::vector<glm::dvec3> out(points.size());
    curlBatch(points.data(), points.size(), octaves, params, precision, out.data(), threaded);
    return out;
}

void fbmGradientBatch(const glm::dvec3* points, size_t count, double octaves,
                      const FractalParams& params, Precision precision, ValueGradient<double>* out,
                      bool threaded)
{
    validateFractal(params, octaves);
    checkPointers(points, out, count);
    if (precision == Precision::Double) {
        forEachPoint(count, threaded, [&](size_t i) {
            out[i] = fbmWithGradient<double>(points[i], octaves, params);
        });
    } else {
        forEachPoint(count, threaded, [&](size_t i) {
            out[i] = toDouble(fbmWithGradient<float>(points[i], octaves, params));
        });
    }
}

std::vector<ValueGradient<double>> fbmGradientBatch(const std::vector<glm::dvec3>& points,
                                                    double octaves, const FractalParams& params,
                                                    Precision precision, bool threaded)
{
    std::vector<ValueGradient<double>> out(points.size());
    fbmGradientBatch(points.data(), points.size(), octaves, params, precision, out.data(),
                     threaded);
    return out;
}

}  // namespace vdbnoise
