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
void registerExceptions(py::module_& m)
{
    // vdbnoise.Cancelled: a KeyboardInterrupt, as a cancelled run is to the CLI (Ctrl-C). The
    // module keeps the type alive for the translator.
    static PyObject* cancelled = nullptr;
    cancelled = PyErr_NewExceptionWithDoc(
        "vdbnoise._vdbnoise.Cancelled",
        "A volume run stopped by its progress callback (a KeyboardInterrupt).",
        PyExc_KeyboardInterrupt, nullptr);
    if (!cancelled) throw py::error_already_set();
    m.add_object("Cancelled", py::handle(cancelled));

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
            PyErr_SetString(cancelled, e.what());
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
    registerExceptions(m);
    m.attr("__version__") = vdbnoise::kVersionString;
    m.def("sample", &sample, arg("points"), arg("noise"), arg("octaves"), arg("omega"),
          arg("octave_bias"), arg("seed"), arg("compat"), arg("scale"), arg("variation"),
          arg("feature"), arg("metric"), arg("density"), arg("precision"), arg("dpdx"), arg("dpdy"),
          "Evaluates a noise of vdbnoise::NoiseType at points of shape (..., 3); values of "
          "shape (...) or (..., channels).");
    m.def("curl", &curl, arg("points"), arg("octaves"), arg("omega"), arg("seed"), arg("compat"),
          arg("precision"), "Curl-noise velocity (..., 3) at points (..., 3).");
    m.def("gradient", &gradient, arg("points"), arg("octaves"), arg("omega"), arg("seed"),
          arg("compat"), arg("precision"),
          "FBm value (...) and analytic gradient (..., 3) at points (..., 3).");
    m.def("run_scene_json", &runSceneJson, arg("json"), arg("output"), arg("progress") = py::none(),
          "Writes the volume a scene (JSON text) describes; returns the path written. "
          "progress(percent), if given, is called while it runs; a false result cancels.");
}
