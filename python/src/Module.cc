// The compiled part of the Python module `vdbnoise` (vdbnoise._vdbnoise). python/vdbnoise/
// __init__.py gives the public, keyword-named API on top of these functions.

#include "Functions.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/version.h"

#include <openvdb/Exceptions.h>

namespace vdbnoise::python {

namespace {

/// Translates the library's non-standard exceptions (ValueError is a std::invalid_argument, which
/// pybind11 already turns into Python's ValueError).
void registerExceptions()
{
    py::register_exception_translator([](std::exception_ptr error) {
        try {
            if (error) std::rethrow_exception(error);
        } catch (const openvdb::IoError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        } catch (const openvdb::ValueError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const openvdb::Exception& e) {
            PyErr_SetString(PyExc_RuntimeError, e.what());
        } catch (const Cancelled& e) {
            PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
        }
    });
}

}  // namespace

}  // namespace vdbnoise::python

PYBIND11_MODULE(_vdbnoise, m)
{
    using namespace vdbnoise::python;
    using py::arg;
    m.doc() = "vdbnoise's compiled core; use the functions of the vdbnoise package.";
    registerExceptions();
    m.attr("__version__") = vdbnoise::kVersionString;
    m.def("sample", &sample, arg("points"), arg("noise"), arg("octaves"), arg("omega"),
          arg("octave_bias"), arg("seed"), arg("compat"), arg("scale"), arg("variation"),
          arg("feature"), arg("metric"), arg("density"), arg("precision"), arg("dpdx"),
          arg("dpdy"),
          "Evaluates a noise of vdbnoise::NoiseType at points of shape (..., 3); values of "
          "shape (...) or (..., channels).");
    m.def("curl", &curl, arg("points"), arg("octaves"), arg("omega"), arg("seed"), arg("compat"),
          arg("precision"), "Curl-noise velocity (..., 3) at points (..., 3).");
    m.def("gradient", &gradient, arg("points"), arg("octaves"), arg("omega"), arg("seed"),
          arg("compat"), arg("precision"),
          "FBm value (...) and analytic gradient (..., 3) at points (..., 3).");
    m.def("run_scene_json", &runSceneJson, arg("json"), arg("output"),
          "Writes the volume a scene (JSON text) describes; returns the path written.");
}
