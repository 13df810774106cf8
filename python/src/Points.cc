// Point evaluation for the Python module: numpy arrays in, the library's batch functions
// (threaded with TBB, the GIL released), numpy arrays out.

#include "Functions.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Batch.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace vdbnoise::python {

namespace {

static_assert(sizeof(glm::dvec3) == 3 * sizeof(double), "glm::dvec3 must be three packed doubles");

/// A C-contiguous float64 array of points (..., 3): the array keeps the data alive, lead is the
/// shape before the last axis, count the number of points.
struct Points {
    py::array_t<double> array;
    std::vector<py::ssize_t> lead;
    size_t count = 0;

    const glm::dvec3* data() const { return reinterpret_cast<const glm::dvec3*>(array.data()); }
};

/// Converts array-likes of shape (..., 3) with a real dtype (float64, float32, integers) to
/// Points; nested lists are accepted. Throws TypeError for other dtypes, ValueError for shapes.
Points toPoints(const py::handle& object, const char* name)
{
    py::array any = py::array::ensure(object);
    if (!any) throw py::type_error(std::string(name) + " must be an array of shape (N, 3)");
    const char kind = any.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
        throw py::type_error(std::string(name) + " must have a float or integer dtype, got " +
                             std::string(py::str(any.dtype())));
    }
    if (any.ndim() < 1 || any.shape(any.ndim() - 1) != 3) {
        std::string shape = "(";
        for (py::ssize_t a = 0; a < any.ndim(); ++a) {
            shape += (a ? ", " : "") + std::to_string(any.shape(a));
        }
        shape += any.ndim() == 1 ? ",)" : ")";
        throw py::value_error(std::string(name) + " must have shape (N, 3) or (3,), got " + shape);
    }
    Points points;
    points.array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
    if (!points.array) throw py::error_already_set();
    points.lead.assign(any.shape(), any.shape() + any.ndim() - 1);
    points.count = size_t(points.array.size() / 3);
    return points;
}

/// An output array of shape lead + (channels,), or lead alone for one channel.
py::array_t<double> makeOutput(const std::vector<py::ssize_t>& lead, size_t channels)
{
    std::vector<py::ssize_t> shape = lead;
    if (channels != 1) shape.push_back(py::ssize_t(channels));
    return py::array_t<double>(shape);
}

/// A seed from a Python int: ValueError unless it is in [0, 2³² − 1].
uint32_t toSeed(long long seed)
{
    if (seed < 0 || seed > 0xFFFFFFFFll) {
        throw ValueError("seed must be in [0, 4294967295], got " + std::to_string(seed));
    }
    return uint32_t(seed);
}

Precision toPrecision(const std::string& name)
{
    if (name == "double") return Precision::Double;
    if (name == "float") return Precision::Float;
    throw ValueError("precision must be \"double\" or \"float\", got \"" + name + "\"");
}

Compat toCompat(const std::string& name)
{
    if (name == "default") return Compat::Default;
    if (name == "pbrt") return Compat::Pbrt;
    throw ValueError("compat must be \"default\" or \"pbrt\", got \"" + name + "\"");
}

/// The octave count as `vdbnoise sample` checks it: at most kMaxOctaveLimit (validate checks
/// the lower end).
void checkOctaves(double octaves)
{
    if (octaves > kMaxOctaveLimit) {
        std::ostringstream msg;
        msg << "octaves must be at most " << kMaxOctaveLimit << ", got " << octaves;
        throw ValueError(msg.str());
    }
}

/// The fractal parameters of the point functions, checked.
FractalParams toFractal(double omega, int octaves, double octaveBias, long long seed,
                        const std::string& compat)
{
    checkOctaves(octaves);
    FractalParams params;
    params.omega = omega;
    params.maxOctaves = octaves;
    params.octaveBias = octaveBias;
    params.seed = toSeed(seed);
    params.compat = toCompat(compat);
    return params;
}

/// Every output depends on its own point only, in blocks of kBatchGrainSize (as Batch.cc), so the
/// footprint path is bit-identical for any thread count too.
void evaluateWithFootprints(const NoiseSpec& spec, const Points& points, const Points& dpdx,
                            const Points& dpdy, Precision precision, double* out)
{
    validate(spec);
    const size_t channels = channelNames(spec.type).size();
    const glm::dvec3 *p = points.data(), *dx = dpdx.data(), *dy = dpdy.data();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, points.count, kBatchGrainSize),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t i = range.begin(); i != range.end(); ++i) {
                              evaluate(spec, p[i], dx[i], dy[i], precision, out + i * channels);
                          }
                      });
}

}  // namespace

/// Any noise of Noise.h at points, with optional footprints (both or neither, shaped as points).
py::array_t<double> sample(const py::handle& pointsObject, const std::string& noise, int octaves,
                           double omega, double octaveBias, long long seed,
                           const std::string& compat, double scale, double variation,
                           const std::string& feature, const std::string& metric, double density,
                           const std::string& precisionName, const py::handle& dpdxObject,
                           const py::handle& dpdyObject)
{
    NoiseSpec spec;
    spec.type = parseNoiseType(noise);
    spec.fractal = toFractal(omega, octaves, octaveBias, seed, compat);
    spec.scale = scale;
    spec.variation = variation;
    spec.worley.density = density;
    spec.worley.metric = parseWorleyMetric(metric);
    spec.worley.feature = parseWorleyFeature(feature);
    spec.worley.seed = spec.fractal.seed;
    const Precision precision = toPrecision(precisionName);
    validate(spec);

    const Points points = toPoints(pointsObject, "points");
    const bool hasDpdx = !dpdxObject.is_none(), hasDpdy = !dpdyObject.is_none();
    if (hasDpdx != hasDpdy) throw ValueError("give both footprints dpdx and dpdy, or neither");
    std::optional<Points> dpdx, dpdy;
    if (hasDpdx) {
        dpdx = toPoints(dpdxObject, "dpdx");
        dpdy = toPoints(dpdyObject, "dpdy");
        if (dpdx->lead != points.lead || dpdy->lead != points.lead) {
            throw py::value_error("dpdx and dpdy must have the shape of points");
        }
    }
    py::array_t<double> out = makeOutput(points.lead, channelNames(spec.type).size());
    double* values = out.mutable_data();
    {
        py::gil_scoped_release release;
        if (hasDpdx) {
            evaluateWithFootprints(spec, points, *dpdx, *dpdy, precision, values);
        } else {
            evaluateBatch(spec, points.data(), points.count, precision, values);
        }
    }
    return out;
}

/// Curl-noise velocity at points (curlBatch).
py::array_t<double> curl(const py::handle& pointsObject, double octaves, double omega,
                         long long seed, const std::string& compat,
                         const std::string& precisionName)
{
    checkOctaves(octaves);
    FractalParams params = toFractal(omega, 0, 0.0, seed, compat);
    // The continuous count octaves is the limit (curlNoise clamps it to maxOctaves).
    params.maxOctaves = kMaxOctaveLimit;
    const Precision precision = toPrecision(precisionName);
    const Points points = toPoints(pointsObject, "points");
    py::array_t<double> out = makeOutput(points.lead, 3);
    auto* velocity = reinterpret_cast<glm::dvec3*>(out.mutable_data());
    {
        py::gil_scoped_release release;
        curlBatch(points.data(), points.count, octaves, params, precision, velocity);
    }
    return out;
}

/// FBm value and analytic gradient at points (fbmGradientBatch): a (value, gradient) tuple.
py::tuple gradient(const py::handle& pointsObject, double octaves, double omega, long long seed,
                   const std::string& compat, const std::string& precisionName)
{
    checkOctaves(octaves);
    FractalParams params = toFractal(omega, 0, 0.0, seed, compat);
    params.maxOctaves = kMaxOctaveLimit;  // as curl: octaves is the limit
    const Precision precision = toPrecision(precisionName);
    const Points points = toPoints(pointsObject, "points");
    std::vector<ValueGradient<double>> results(points.count);
    {
        py::gil_scoped_release release;
        fbmGradientBatch(points.data(), points.count, octaves, params, precision, results.data());
    }
    py::array_t<double> value = makeOutput(points.lead, 1);
    py::array_t<double> grad = makeOutput(points.lead, 3);
    double* v = value.mutable_data();
    double* g = grad.mutable_data();
    for (size_t i = 0; i < points.count; ++i) {
        v[i] = results[i].value;
        for (int a = 0; a < 3; ++a) g[3 * i + size_t(a)] = results[i].gradient[a];
    }
    return py::make_tuple(value, grad);
}

}  // namespace vdbnoise::python
