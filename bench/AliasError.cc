// The alias error's truth (AliasError.h): the fine full-octave samples, their box filter per
// voxel and their low-pass to the grid's Nyquist by a 3-D FFT.

#include "AliasError.h"

#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <complex>

namespace vdbnoise::bench {

namespace {

/// FFT (iterative radix-2, in place) for the band-limited truth.
class Fft {
public:
    explicit Fft(int n) : mN(n), mRev(size_t(n)), mTw(size_t(n / 2))
    {
        int bits = 0;
        while ((1 << bits) < n) ++bits;
        for (int i = 0; i < n; ++i) {
            int r = 0;
            for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
            mRev[size_t(i)] = r;
        }
        for (int i = 0; i < n / 2; ++i) mTw[size_t(i)] = std::polar(1.0, -2.0 * M_PI * i / n);
    }

    void operator()(std::complex<double>* a, bool inverse) const
    {
        for (int i = 0; i < mN; ++i)
            if (i < mRev[size_t(i)]) std::swap(a[i], a[mRev[size_t(i)]]);
        for (int len = 2; len <= mN; len <<= 1) {
            const int step = mN / len;
            for (int i = 0; i < mN; i += len) {
                for (int j = 0; j < len / 2; ++j) {
                    std::complex<double> w = mTw[size_t(j * step)];
                    if (inverse) w = std::conj(w);
                    const std::complex<double> u = a[i + j], v = a[i + j + len / 2] * w;
                    a[i + j] = u + v;
                    a[i + j + len / 2] = u - v;
                }
            }
        }
        if (inverse)
            for (int i = 0; i < mN; ++i) a[i] /= double(mN);
    }

private:
    int mN;
    std::vector<int> mRev;
    std::vector<std::complex<double>> mTw;
};

/// 3-D FFT of an n³ array (x slowest, z fastest), lines threaded.
void fft3(std::vector<std::complex<double>>& data, int n, bool inverse)
{
    const Fft fft(n);
    const size_t N = size_t(n);
    for (int axis = 0; axis < 3; ++axis) {
        const size_t stride = axis == 0 ? N * N : axis == 1 ? N : 1;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, N * N, 64), [&](const auto& r) {
            std::vector<std::complex<double>> line(N);
            for (size_t l = r.begin(); l != r.end(); ++l) {
                // The line's other two indices.
                const size_t a = l / N, b = l % N;
                size_t base;
                if (axis == 0)
                    base = a * N + b;
                else if (axis == 1)
                    base = a * N * N + b;
                else
                    base = (a * N + b) * N;
                for (size_t i = 0; i < N; ++i) line[i] = data[base + i * stride];
                fft(line.data(), inverse);
                for (size_t i = 0; i < N; ++i) data[base + i * stride] = line[i];
            }
        });
    }
}

}  // namespace

FieldPtr fullField(const Scenario& s)
{
    if (s.mode == "worley_f1") return worleyField(WorleyParams{}, 1.0);
    NoiseSpec spec;
    spec.type = s.mode == "perlin" ? NoiseType::Perlin
                : s.mode == "fbm"  ? NoiseType::FBm
                                   : NoiseType::Turbulence;
    spec.fractal.omega = s.omega;
    spec.fractal.maxOctaves = s.maxOctaves;
    spec.fractal.octaveBias = 1000.0;
    return noiseField(spec, 1.0);
}

/// The full-octave field at the fine samples of the error grid (with its margin), as complex
/// values for the FFT.
std::vector<std::complex<double>> sampleFine(const Scenario& s, const ErrorGrid& g)
{
    const size_t N = size_t(g.n());
    const double d = s.footprint / g.fine;  // fine spacing
    const glm::dvec3 start = g.x0 - double(g.M) * s.footprint;
    std::vector<std::complex<double>> data(N * N * N);
    const FieldPtr field = fullField(s);
    const size_t L = N / 8;  // fine leaves per axis
    tbb::parallel_for(tbb::blocked_range<size_t>(0, L * L * L, 4), [&](const auto& r) {
        double values[kLeafVoxels];
        for (size_t l = r.begin(); l != r.end(); ++l) {
            const size_t a = 8 * (l / (L * L)), b = 8 * ((l / L) % L), c = 8 * (l % L);
            field->evaluateLeaf(
                LeafPoints{start + d * glm::dvec3(double(a), double(b), double(c)), d}, values);
            for (int v = 0; v < kLeafVoxels; ++v) {
                data[((a + size_t(v >> 6)) * N + b + size_t((v >> 3) & 7)) * N + c +
                     size_t(v & 7)] = values[v];
            }
        }
    });
    return data;
}

Truth makeTruth(const Scenario& s, const ErrorGrid& g)
{
    const int n = g.n();
    const size_t N = size_t(n);
    std::vector<std::complex<double>> data = sampleFine(s, g);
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
    double mean = 0;
    for (const auto& v : data) mean += v.real();
    mean /= double(data.size());
    std::vector<double> win(N);
    const double taper = 0.5 * g.M * g.fine;
    for (size_t i = 0; i < N; ++i) {
        const double e = std::min(double(i), double(N - 1 - i));
        win[i] = e >= taper ? 1.0 : 0.5 - 0.5 * std::cos(M_PI * e / taper);
    }
    for (size_t i = 0; i < N; ++i)
        for (size_t j = 0; j < N; ++j)
            for (size_t k = 0; k < N; ++k) {
                auto& v = data[(i * N + j) * N + k];
                v = (v.real() - mean) * win[i] * win[j] * win[k];
            }
    fft3(data, n, false);
    const int nyquist = n / (2 * g.fine);  // the grid's Nyquist in fine wavenumber units
    const auto wave = [&](size_t i) { return int(i) <= n / 2 ? int(i) : int(i) - n; };
    for (size_t i = 0; i < N; ++i)
        for (size_t j = 0; j < N; ++j)
            for (size_t k = 0; k < N; ++k) {
                if (std::abs(wave(i)) > nyquist || std::abs(wave(j)) > nyquist ||
                    std::abs(wave(k)) > nyquist) {
                    data[(i * N + j) * N + k] = 0.0;
                }
            }
    fft3(data, n, true);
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
