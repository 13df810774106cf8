#pragma once

/// @file core.h
/// @brief Everything that needs no OpenVDB (target vdbnoise::core): Perlin noise, FBm and
///        turbulence with level-of-detail octave clamping, Worley noise, pbrt's textures,
///        analytic gradients, curl noise, threaded batches at points, and composable fields.
///
/// @code
/// #include <vdbnoise/core.h>
/// double n = vdbnoise::perlin(3.14, 42, 7);   // 0.13691995878400012, as pbrt
/// @endcode

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Animation.h"
#include "vdbnoise/noise/Batch.h"
#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Gradient.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Perlin.h"
#include "vdbnoise/noise/Textures.h"
#include "vdbnoise/noise/Worley.h"
#include "vdbnoise/version.h"
