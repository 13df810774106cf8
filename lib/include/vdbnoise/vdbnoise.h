#pragma once

/// @file vdbnoise.h
/// @brief The whole library (target vdbnoise::vdbnoise): core.h plus the sparse OpenVDB
///        sampler, .vdb writing and crash-safe reading, EXR slices and typed scenes.

#include "vdbnoise/core.h"
#include "vdbnoise/scene/Scene.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/vdb/Settings.h"
#include "vdbnoise/vdb/Shape.h"
#include "vdbnoise/vdb/Slice.h"
#include "vdbnoise/vdb/VdbFile.h"
