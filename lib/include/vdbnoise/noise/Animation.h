#pragma once

/// @file Animation.h
/// @brief Time-evolving fractals: each octave of an FBm, turbulence or Worley FBm drifts through
///        its own lattice with its own velocity, so with FractalParams::time the sum changes
///        shape over time, continuously, instead of scrolling as one piece.
///
/// Octave i at time t samples N(λᵢ·(p + oᵢ(t))) instead of N(λᵢ·p), with
///
///     oᵢ(t) = t · kOctaveDriftSpeed · 1.99^(−i/3) · dᵢ
///
/// (p the fractal's noise-space position, dᵢ a unit direction drawn from the seed and the octave).
/// In its own lattice cells octave i moves 1.99^(2i/3) times faster than octave 0: small eddies
/// turn over faster than large ones (Kolmogorov's τ ∝ ℓ^(2/3)), so fine detail boils while the
/// large forms change slowly. Every octave moves in another direction, so no shift of one frame
/// reproduces the next. The offset is a linear function of t (continuous, exactly 0 at t = 0, where
/// every fractal keeps its bits) and is added in double before the lattice split, so it keeps the
/// exact int64/fraction split and the float grid kernels unchanged; a frame costs what a still
/// one does. Time is in seconds at the default rate: scale it for faster or slower evolution.
/// Wind (a common translation of every octave) is the caller's: offset the position.
///
/// Time reaches every fractal that takes the FractalParams: FBm, turbulence, wrinkled, marble's
/// FBm and worleyFbmField (whose octave directions are drawn apart from a Perlin FBm's of the
/// same seed). Single Perlin noise has no octaves to move against each other, and windy (fixed
/// parameters), the analytic gradients and curl noise (Gradient.h, Curl.h) ignore time.

#include <glm/vec3.hpp>

#include <cstdint>

namespace vdbnoise {

/// Drift of octave 0 in lattice cells (noise-space units) per unit of time.
inline constexpr double kOctaveDriftSpeed = 0.2;

/// Position offset oᵢ(t) of octave `octave` of a fractal with the given seed at time `time`, in
/// the fractal's noise space (see the file comment). Exactly (0, 0, 0) at time 0; |oᵢ(t)| =
/// |t|·kOctaveDriftSpeed·1.99^(−i/3). Non-finite time gives (0, 0, 0).
glm::dvec3 octaveTimeOffset(uint32_t seed, int octave, double time);

}  // namespace vdbnoise
