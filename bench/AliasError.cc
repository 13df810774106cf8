// The alias error's truth (AliasError.h): the fine full-octave samples, their box filter per
// voxel and their low-pass to the grid's Nyquist by a 3-D FFT.

#include "AliasError.h"
#include "Spectral.h"

#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <complex>

namespace vdbnoise::bench {

NoiseType scenarioNoise(const Scenario& s)
{
    return s.mode == "perlin" ? NoiseType::Perlin
           : s.mode == "fbm"  ? NoiseType::FBm
                              : NoiseType::Turbulence;
}

FieldPtr fullField(const Scenario& s)
{
    if (s.mode == "worley_f1") return worleyField(WorleyParams{}, 1.0);
    NoiseSpec spec;
    spec.type = scenarioNoise(s);
    spec.fractal.omega = s.omega;
    spec.fractal.maxOctaves = s.maxOctaves;
    spec.fractal.octaveBias = 1000.0;
    return noiseField(spec, 1.0);
}

Truth makeTruth(const Scenario& s, const ErrorGrid& g)
{
    const int n = g.n();
    const size_t N = size_t(n);
    const double d = s.footprint / g.fine;  // fine spacing
    std::vector<std::complex<double>> data =
        spectral::sampleCube(*fullField(s), g.x0 - double(g.M) * s.footprint, d, n);
    Truth t;
    const size_t G = size_t(g.G);
    t.box.resize(G * G * G);
    t.lowpass.resize(G * G * G);
    const auto centre = [&](size_t v) { return size_t(g.fine) * (size_t(g.M) + v); };
    // Box filter of each voxel: trapezoid rule over the fine samples spanning it.
    const int half = g.fine / 2;
    for (size_t a = 0; a < G; ++a)
        for (size_t b = 0; b < G; ++b)
            for (size_t c = 0; c < G; ++c) {
                double sum = 0, wsum = 0;
                for (int u = -half; u <= half; ++u)
                    for (int v = -half; v <= half; ++v)
                        for (int w = -half; w <= half; ++w) {
                            const double wt = (std::abs(u) == half ? 0.5 : 1.0) *
                                              (std::abs(v) == half ? 0.5 : 1.0) *
                                              (std::abs(w) == half ? 0.5 : 1.0);
                            sum +=
                                wt * data[((centre(a) + u) * N + centre(b) + v) * N + centre(c) + w]
                                         .real();
                            wsum += wt;
                        }
                t.box[(a * G + b) * G + c] = sum / wsum;
            }
    // Window the margin (mean removed, raised cosine over its outer half) so the periodic FFT
    // sees no jump at the box edge, then zero every wavenumber above the grid's Nyquist.
    const double mean = spectral::windowMargin(data, n, 0.5 * g.M * g.fine);
    spectral::fft3(data, n, false);
    spectral::zeroAbove(data, n, n / (2 * g.fine));  // the grid's Nyquist in fine units
    spectral::fft3(data, n, true);
    double ss = 0;
    for (size_t a = 0; a < G; ++a)
        for (size_t b = 0; b < G; ++b)
            for (size_t c = 0; c < G; ++c) {
                const double v = data[(centre(a) * N + centre(b)) * N + centre(c)].real() + mean;
                t.lowpass[(a * G + b) * G + c] = v;
                ss += v * v;
            }
    t.rms = std::sqrt(ss / double(G * G * G));
    return t;
}

std::vector<double> sampleGrid(const Field& field, const glm::dvec3& x0, double h, int G)
{
    const size_t NG = size_t(G);
    std::vector<double> out(NG * NG * NG);
    double values[kLeafVoxels];
    for (int x = 0; x < G; x += 8)
        for (int y = 0; y < G; y += 8)
            for (int z = 0; z < G; z += 8) {
                field.evaluateLeaf(LeafPoints{x0 + h * glm::dvec3(x, y, z), h}, values);
                for (int n = 0; n < kLeafVoxels; ++n) {
                    out[(size_t(x + (n >> 6)) * NG + size_t(y + ((n >> 3) & 7))) * NG +
                        size_t(z + (n & 7))] = values[n];
                }
            }
    return out;
}

double rmsDiff(const std::vector<double>& a, const std::vector<double>& b)
{
    double ss = 0;
    for (size_t i = 0; i < a.size(); ++i) ss += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(ss / double(a.size()));
}

double maxDiff(const std::vector<double>& a, const std::vector<double>& b)
{
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
    return m;
}

}  // namespace vdbnoise::bench
