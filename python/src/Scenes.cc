// Volumes for the Python module: a scene's JSON through the library's parseScene and runScene,
// with an optional Python progress callback behind the library's interrupter.

#include "Functions.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/scene/Scene.h"

#include <openvdb/util/NullInterrupter.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <string>

namespace vdbnoise::python {

namespace {

/// The library's interrupter calling progress(percent) in Python. The sampler calls it from its
/// worker threads while the GIL is released: one thread at a time takes the GIL briefly to call
/// the callback, at most once per new percent, while the others only read the cancel flag. A
/// false result other than None, or an exception of the callback, cancels the run (the exception
/// is raised again once runScene has stopped).
class PythonProgress final : public openvdb::util::NullInterrupter {
public:
    explicit PythonProgress(py::object callback) : mCallback(std::move(callback)) {}

    bool wasInterrupted(int percent) override
    {
        if (mCancelled.load(std::memory_order_relaxed)) return true;
        if (percent < 0) {
            // The final check of runScene, on the calling thread once sampling is over: always
            // forwarded (with the last percent seen), so even a tiny volume asks the callback.
            std::lock_guard<std::mutex> lock(mMutex);
            call(std::max(mReported, 0));
        } else {
            std::unique_lock<std::mutex> lock(mMutex, std::try_to_lock);
            if (lock.owns_lock() && percent > mReported) call(percent);
        }
        return mCancelled.load(std::memory_order_relaxed);
    }

    /// Raises the callback's exception, if it raised one (call with the GIL held).
    void rethrowCallbackError()
    {
        if (mError) std::rethrow_exception(mError);
    }

private:
    /// Calls the callback under the GIL; mMutex is held.
    void call(int percent)
    {
        mReported = percent;
        py::gil_scoped_acquire gil;
        try {
            const py::object result = mCallback(percent);
            if (!result.is_none() && !PyObject_IsTrue(result.ptr())) mCancelled = true;
        } catch (...) {
            mError = std::current_exception();
            mCancelled = true;
        }
    }

    py::object mCallback;
    std::mutex mMutex;
    int mReported = -1;
    std::atomic<bool> mCancelled{false};
    std::exception_ptr mError;
};

}  // namespace

/// Parses a scene (JSON text, the keys `vdbnoise run` reads), sets its output when output is not
/// empty, and writes the file with the GIL released; threads > 0 limits the worker threads.
std::string runSceneJson(const std::string& json, const std::string& output,
                         const py::object& progress)
{
    Scene scene = parseScene(json);
    if (!output.empty()) scene.volume.output = output;
    if (scene.volume.output.empty()) throw ValueError("scene: no \"output\" given");
    std::unique_ptr<PythonProgress> interrupter;
    if (!progress.is_none()) {
        if (!PyCallable_Check(progress.ptr())) throw py::type_error("progress must be callable");
        interrupter = std::make_unique<PythonProgress>(progress);
    }
    try {
        py::gil_scoped_release release;
        runScene(scene, interrupter.get());
    } catch (const Cancelled&) {
        if (interrupter) interrupter->rethrowCallbackError();  // the GIL is held again here
        throw;
    }
    return scene.volume.output;
}

}  // namespace vdbnoise::python
