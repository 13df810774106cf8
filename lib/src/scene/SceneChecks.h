// The checks of a scene as parsed: every value but the output's format, which runScene checks
// against the output the scene is run with (a command line's -o or Python's output replaces the
// scene's after parsing).

#pragma once

#include "vdbnoise/scene/Scene.h"

namespace vdbnoise::detail {

/// validate() without the output-format checks (nano type and half floats against the output's
/// extension, no brick of a .nvdb): throws ValueError naming the first bad value.
void validateParsedScene(const Scene& scene);

}  // namespace vdbnoise::detail
