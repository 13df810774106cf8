// Volumes for the Python module: a scene's JSON through the library's parseScene and runScene.

#include "Functions.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/scene/Scene.h"

#include <tbb/global_control.h>

#include <memory>
#include <string>

namespace vdbnoise::python {

/// Parses a scene (JSON text, the keys `vdbnoise run` reads), sets its output when output is not
/// empty, and writes the file with the GIL released; threads > 0 limits the worker threads.
std::string runSceneJson(const std::string& json, const std::string& output)
{
    Scene scene = parseScene(json);
    if (!output.empty()) scene.volume.output = output;
    if (scene.volume.output.empty()) throw ValueError("scene: no \"output\" given");
    py::gil_scoped_release release;
    std::unique_ptr<tbb::global_control> threads;
    if (scene.volume.threads > 0) {
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(scene.volume.threads));
    }
    runScene(scene);
    return scene.volume.output;
}

}  // namespace vdbnoise::python
