// Worley noise: nanoseconds per evaluation of F1, F2 and F3 for each metric at densities 0.05,
// 1 and 8 on a fixed set of points; F1 must cost less than F3 (the search keeps only k points).
//
// "Worley/..." times the point API worley(p, params) (validation and the per-density constant
// included); "WorleySearch/..." times worleyNearest with a WorleyPointProcess built once.

#include "vdbnoise/noise/Worley.h"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace vdbnoise;

// 4096 points uniform in [0, 100)³ from a fixed seed, the same on every run.
const std::vector<glm::dvec3>& benchPoints()
{
    static const std::vector<glm::dvec3> points = [] {
        std::mt19937_64 rng(1);
        std::vector<glm::dvec3> p(4096);
        for (glm::dvec3& q : p) {
            for (int a = 0; a < 3; ++a) q[a] = 100.0 * (double(rng() >> 11) * 0x1.0p-53);
        }
        return p;
    }();
    return points;
}

void benchWorley(benchmark::State& state, WorleyParams params)
{
    const std::vector<glm::dvec3>& points = benchPoints();
    size_t i = 0;
    double sum = 0;
    for (auto _ : state) {
        sum += worley(points[i], params);
        i = (i + 1) & (points.size() - 1);
    }
    benchmark::DoNotOptimize(sum);
    state.SetItemsProcessed(state.iterations());
}

void benchSearch(benchmark::State& state, WorleyParams params)
{
    const std::vector<glm::dvec3>& points = benchPoints();
    const WorleyPointProcess process(params.density, params.seed);
    const int k = worleyOrder(params.feature);
    size_t i = 0;
    double sum = 0;
    for (auto _ : state) {
        sum += worleyNearest(points[i], k, params.metric, process).distance[k - 1];
        i = (i + 1) & (points.size() - 1);
    }
    benchmark::DoNotOptimize(sum);
    state.SetItemsProcessed(state.iterations());
}

}  // namespace

int main(int argc, char** argv)
{
    const WorleyMetric metrics[] = {WorleyMetric::Euclidean, WorleyMetric::Manhattan,
                                    WorleyMetric::Chebyshev};
    const WorleyFeature features[] = {WorleyFeature::F1, WorleyFeature::F2, WorleyFeature::F3};
    for (const char* kind : {"Worley", "WorleySearch"}) {
        for (double density : {1.0, 0.05, 8.0}) {
            for (WorleyMetric metric : metrics) {
                for (WorleyFeature feature : features) {
                    const WorleyParams params{density, metric, feature, 0};
                    char name[128];
                    std::snprintf(name, sizeof(name), "%s/density:%g/%s/%s", kind, density,
                                  worleyMetricName(metric), worleyFeatureName(feature));
                    if (std::string(kind) == "Worley") {
                        benchmark::RegisterBenchmark(name, benchWorley, params);
                    } else {
                        benchmark::RegisterBenchmark(name, benchSearch, params);
                    }
                }
            }
        }
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
