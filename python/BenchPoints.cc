// C++ reference for python/bench_points.py: ns per point of vdbnoise::evaluateBatch (FBm, the
// library's defaults, double) over N uniform points, the best of R runs.
// Usage: vdbnoise_python_bench [N] [R]; prints "ns_per_point <value>".

#include "vdbnoise/noise/Batch.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

int main(int argc, char** argv)
{
    const size_t count = argc > 1 ? size_t(std::atoll(argv[1])) : 1000000;
    const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
    // The points bench_points.py uses: uniform in [-100, 100)³.
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-100.0, 100.0);
    std::vector<glm::dvec3> points(count);
    for (auto& p : points) p = glm::dvec3(u(rng), u(rng), u(rng));
    std::vector<double> out(count);
    const vdbnoise::NoiseSpec spec;  // FBm, 8 octaves, omega 0.5
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        vdbnoise::evaluateBatch(spec, points.data(), count, vdbnoise::Precision::Double,
                                out.data());
        const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
        best = std::min(best, dt.count());
    }
    std::printf("ns_per_point %.3f\n", best * 1e9 / double(count));
    return out[count / 2] == out[count / 2] ? 0 : 1;  // keep the result alive
}
