#pragma once

// The accuracy of LOD levels (docs/NOISE.md, Alias error), shared by the bench's "lod" section
// (BenchLod.cc) and TestLod: the band-limited truth of a 64³ FBm level 0 and the alias error of a
// level against it. Needs OpenVDB (bench and tests only).

#include "Spectral.h"

#include "vdbnoise/field/Field.h"

#include <openvdb/openvdb.h>

#include <cmath>
#include <complex>
#include <vector>

namespace vdbnoise::spectral {

/// The FBm of the accuracy comparison (ω 0.5, at most 8 octaves, the given octave bias; 1000
/// keeps all eight: the full-octave truth).
inline NoiseSpec lodFbmSpec(double bias)
{
    NoiseSpec spec;
    spec.type = NoiseType::FBm;
    spec.fractal.omega = 0.5;
    spec.fractal.maxOctaves = 8;
    spec.fractal.octaveBias = bias;
    return spec;
}

/// Noise cells per unit of the comparison: footprint 1/16 at level 0 (64³ over the unit cube).
constexpr double kLodFrequency = 4.0;

/// The truth on a 64³ level 0 (voxel h = 1/64, origin 0): the full-octave field at 4× finer
/// samples, fine sample f at level-0 centre coordinate f/4 (so every level's voxel centres are
/// samples), mean removed and windowed over the outer 8 level-0 voxels, spectrum kept.
struct LodTruth {
    static constexpr int kRes = 64, kFine = 4, kN = kRes * kFine;
    std::vector<std::complex<double>> spectrum;
    double mean = 0;

    LodTruth()
    {
        const FieldPtr full = noiseField(lodFbmSpec(1000.0), kLodFrequency);
        const double h = 1.0 / kRes, d = h / kFine;
        spectrum = sampleCube(*full, glm::dvec3(0.5 * h), d, kN);
        mean = windowMargin(spectrum, kN, 8.0 * kFine);
        fft3(spectrum, kN, false);
    }

    /// The truth low-passed to level K's Nyquist, at fine resolution.
    std::vector<std::complex<double>> lowpass(int level) const
    {
        std::vector<std::complex<double>> data = spectrum;
        zeroAbove(data, kN, kN / (2 * kFine << level));
        fft3(data, kN, true);
        return data;
    }
};

/// RMS(grid − truth) / RMS(truth) over level K's voxels centred in the middle half of the box
/// (level-0 centre coordinates 16…47), away from the border; truth = LodTruth::lowpass(K).
inline double lodAliasError(const openvdb::FloatGrid& grid, int level,
                            const std::vector<std::complex<double>>& truth, double mean)
{
    const size_t N = LodTruth::kN;
    const int lo = 16 >> level, hi = 47 >> level;
    auto acc = grid.getConstAccessor();
    double se = 0, st = 0;
    for (int i = lo; i <= hi; ++i)
        for (int j = lo; j <= hi; ++j)
            for (int k = lo; k <= hi; ++k) {
                // Coarse voxel i is centred on level-0 voxel 2^K·i, fine sample 4·2^K·i.
                const size_t fi = size_t(LodTruth::kFine * (i << level)),
                             fj = size_t(LodTruth::kFine * (j << level)),
                             fk = size_t(LodTruth::kFine * (k << level));
                const double t = truth[(fi * N + fj) * N + fk].real() + mean;
                const double g = acc.getValue(openvdb::Coord(i, j, k));
                se += (g - t) * (g - t);
                st += t * t;
            }
    return std::sqrt(se / st);
}

}  // namespace vdbnoise::spectral
