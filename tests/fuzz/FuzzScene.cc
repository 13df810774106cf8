// libFuzzer target for the scene parser (`vdbnoise run SCENE.json`): any input either parses or
// throws vdbnoise::ValueError (any other exception, a crash or a sanitizer report is a finding);
// a scene that parses must survive a round trip through sceneToJson unchanged.

#include "vdbnoise/Errors.h"
#include "vdbnoise/scene/Scene.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    vdbnoise::Scene scene;
    try {
        scene = vdbnoise::parseScene(text);
    } catch (const vdbnoise::ValueError&) {
        return 0;  // the documented failure
    }
    // The resolved JSON reads back to itself.
    const std::string json = vdbnoise::sceneToJson(scene);
    std::string again;
    try {
        again = vdbnoise::sceneToJson(vdbnoise::parseScene(json));
    } catch (const vdbnoise::ValueError& e) {
        std::fprintf(stderr, "FuzzScene: sceneToJson output does not parse: %s\n%s\n", e.what(),
                     json.c_str());
        std::abort();
    }
    if (again != json) {
        std::fprintf(stderr, "FuzzScene: round trip changed the scene:\n%s\n%s\n", json.c_str(),
                     again.c_str());
        std::abort();
    }
    return 0;
}
