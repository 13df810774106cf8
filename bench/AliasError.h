#pragma once

// The alias error of a grid (docs/NOISE.md, "Alias error"): truth = the full-octave field
// sampled 4× finer per axis over the grid plus a margin, windowed in the margin, low-passed to the
// grid's Nyquist by a 3-D FFT (every wavenumber above it set to zero), and taken at the voxel
// centres; error = RMS(grid − truth) / RMS(truth) over the grid. Also the box filter of each
// voxel as a second truth. No OpenVDB here.

#include "vdbnoise/field/Field.h"

#include <glm/vec3.hpp>

#include <string>
#include <vector>

namespace vdbnoise::bench {

/// A scenario: a noise over a G³ grid of voxel size `footprint` in noise space.
struct Scenario {
    std::string mode;  // perlin, fbm, turbulence, worley_f1
    double omega = 0.5;
    double footprint = 1.0 / 16;
    int maxOctaves = 8;
};

/// The geometry of the error grids.
struct ErrorGrid {
    int G = 32;                         // voxels per axis of the measured grid
    int M = 16;                         // margin voxels per side for the FFT
    int fine = 4;                       // truth samples per voxel and axis
    glm::dvec3 x0{10.37, -3.61, 5.13};  // noise-space centre of voxel (0, 0, 0)
    int n() const { return fine * (G + 2 * M); }
};

/// The truth of a scenario: ideally band-limited and box-filtered values at the G³ voxels.
struct Truth {
    std::vector<double> lowpass, box;
    double rms = 0;
};

/// The noise of a scenario's mode other than worley_f1 (Perlin, FBm or turbulence).
NoiseType scenarioNoise(const Scenario& s);

/// The full-octave field of a scenario (every octave up to maxOctaves, whatever the footprint),
/// on the float grid kernel (within 2.5e-6 of the double kernel, far below any alias error).
FieldPtr fullField(const Scenario& s);

/// The truth of scenario s over the error grid g (sampled, box-filtered and low-passed).
Truth makeTruth(const Scenario& s, const ErrorGrid& g);

/// Values of a field at the G³ voxels x0 + i·h (G a multiple of 8).
std::vector<double> sampleGrid(const Field& field, const glm::dvec3& x0, double h, int G);

/// RMS of a − b.
double rmsDiff(const std::vector<double>& a, const std::vector<double>& b);

/// Largest |a − b|.
double maxDiff(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace vdbnoise::bench
