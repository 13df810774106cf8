#pragma once

/// @file Functions.h
/// @brief The functions the Python module binds (python/src/Module.cc): point evaluation on numpy
///        arrays and scenes from JSON text. Errors are vdbnoise::ValueError (Python ValueError),
///        pybind11's type_error and value_error, and openvdb::IoError (Python OSError).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

namespace vdbnoise::python {

namespace py = pybind11;

/// Any noise of Noise.h (by its name) at points of shape (..., 3) with the parameters of
/// `vdbnoise sample`, and optional footprints dpdx, dpdy shaped as points (None: point samples);
/// returns values of shape (...) or (..., channels) (marble: 3).
py::array_t<double> sample(const py::handle& points, const std::string& noise, int octaves,
                           double omega, double octaveBias, long long seed,
                           const std::string& compat, double scale, double variation,
                           const std::string& feature, const std::string& metric, double density,
                           const std::string& precision, const py::handle& dpdx,
                           const py::handle& dpdy);

/// Curl-noise velocity curlNoise(p, octaves, params) of shape (..., 3) at points (..., 3).
py::array_t<double> curl(const py::handle& points, double octaves, double omega, long long seed,
                         const std::string& compat, const std::string& precision);

/// FBm value (...) and analytic gradient (..., 3) at points (..., 3), as a tuple.
py::tuple gradient(const py::handle& points, double octaves, double omega, long long seed,
                   const std::string& compat, const std::string& precision);

/// Parses a scene (JSON text, the keys `vdbnoise run` reads), replaces its output when output is
/// not empty, and writes the file with the GIL released; returns the path written. progress: None
/// or a callable progress(percent) called from the worker threads with the GIL held; a false
/// result other than None cancels (vdbnoise::Cancelled), an exception it raises cancels and is
/// raised again.
std::string runSceneJson(const std::string& json, const std::string& output,
                         const py::object& progress);

}  // namespace vdbnoise::python
