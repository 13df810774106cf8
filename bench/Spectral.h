#pragma once

// The spectral tools of the alias error (docs/NOISE.md, "Alias error"), shared by the bench
// (AliasError.cc) and the tests that measure against a band-limited truth (TestLod,
// TestOctaveWeighting): a field sampled on a fine n³ cube, the margin windowed, a 3-D FFT, and
// every wavenumber above a Nyquist limit set to zero. Arrays are n³, x slowest, z fastest.

#include "vdbnoise/field/Field.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <utility>
#include <vector>

namespace vdbnoise::spectral {

/// FFT (iterative radix-2, in place) of one line of n values, n a power of two.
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

    /// Forward (e^{−2πi·jk/n}, unscaled) or inverse (scaled by 1/n).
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

/// 3-D FFT of an n³ array, lines threaded.
inline void fft3(std::vector<std::complex<double>>& data, int n, bool inverse)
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
                const size_t base = axis == 0   ? a * N + b
                                    : axis == 1 ? a * N * N + b
                                                : (a * N + b) * N;
                for (size_t i = 0; i < N; ++i) line[i] = data[base + i * stride];
                fft(line.data(), inverse);
                for (size_t i = 0; i < N; ++i) data[base + i * stride] = line[i];
            }
        });
    }
}

/// field at start + d·(a, b, c) for a, b, c in [0, n), n a multiple of 8, leaf by leaf (threaded).
inline std::vector<std::complex<double>> sampleCube(const Field& field, const glm::dvec3& start,
                                                    double d, int n)
{
    const size_t N = size_t(n), L = N / 8;
    std::vector<std::complex<double>> data(N * N * N);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, L * L * L, 4), [&](const auto& r) {
        double values[kLeafVoxels];
        for (size_t l = r.begin(); l != r.end(); ++l) {
            const size_t a = 8 * (l / (L * L)), b = 8 * ((l / L) % L), c = 8 * (l % L);
            field.evaluateLeaf(
                LeafPoints{start + d * glm::dvec3(double(a), double(b), double(c)), d}, values);
            for (int v = 0; v < kLeafVoxels; ++v) {
                data[((a + size_t(v >> 6)) * N + b + size_t((v >> 3) & 7)) * N + c +
                     size_t(v & 7)] = values[v];
            }
        }
    });
    return data;
}

/// Removes the mean and tapers the outer `taper` samples of each side with a raised cosine, so
/// the periodic FFT sees no jump at the cube's edge; returns the mean.
inline double windowMargin(std::vector<std::complex<double>>& data, int n, double taper)
{
    const size_t N = size_t(n);
    double mean = 0;
    for (const auto& v : data) mean += v.real();
    mean /= double(data.size());
    std::vector<double> win(N);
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
    return mean;
}

/// Sets every coefficient with a wavenumber above nyquist (in the cube's units) along any axis
/// to zero.
inline void zeroAbove(std::vector<std::complex<double>>& data, int n, int nyquist)
{
    const size_t N = size_t(n);
    const auto wave = [&](size_t i) { return int(i) <= n / 2 ? int(i) : int(i) - n; };
    for (size_t i = 0; i < N; ++i)
        for (size_t j = 0; j < N; ++j)
            for (size_t k = 0; k < N; ++k) {
                if (std::abs(wave(i)) > nyquist || std::abs(wave(j)) > nyquist ||
                    std::abs(wave(k)) > nyquist) {
                    data[(i * N + j) * N + k] = 0.0;
                }
            }
}

}  // namespace vdbnoise::spectral
