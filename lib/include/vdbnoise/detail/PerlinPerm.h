#pragma once

/// @file detail/PerlinPerm.h
/// @brief Ken Perlin's permutation table (not API), declared once for the inline noise
///        (noise/Perlin.h, noise/Gradient.h) and the per-instruction-set leaf kernels. Plain data
///        only, so the kernel builds may include it.

#include <cstdint>

namespace vdbnoise::detail {

/// Entries of kPerlinPerm: the 256-entry permutation repeated twice.
inline constexpr int kPerlinPermSize = 512;

/// Ken Perlin's permutation, repeated twice (512 entries), as pbrt's NoisePerm; defined in
/// lib/src/noise/Perlin.cc.
extern const uint8_t kPerlinPerm[kPerlinPermSize];

}  // namespace vdbnoise::detail
