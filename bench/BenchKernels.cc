// vdbnoise_bench, section "kernels": ns per voxel per core into VDB leaves for Perlin, FBm-6 and
// Worley F1 at two frequencies, each against a naive scalar loop, for every instruction set.

#include "Bench.h"

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <cstdio>
#include <map>

namespace vdbnoise::bench {

namespace {

struct KernelCase {
    std::string name, regime;
    FieldPtr field;
    Naive naive;
    double frequency;
    double octaves;
};

NoiseSpec fbmSpec(int octaves, double bias, double omega = 0.5, NoiseType type = NoiseType::FBm)
{
    NoiseSpec s;
    s.type = type;
    s.fractal.maxOctaves = octaves;
    s.fractal.octaveBias = bias;
    s.fractal.omega = omega;
    return s;
}

}  // namespace

void runKernels(const Options& o)
{
    const int res = o.quick ? 32 : 256, naiveRes = o.quick ? 16 : 64;
    const double h = 1.0 / res, minTime = o.quick ? 0.01 : 0.3;
    std::vector<KernelCase> cases;
    const auto perlinCase = [&](double f, const char* regime) {
        NoiseSpec s;
        s.type = NoiseType::Perlin;
        cases.push_back({"perlin",
                         regime,
                         noiseField(s, f),
                         {[](const glm::dvec3& p) { return perlin<float>(p); }},
                         f,
                         1});
    };
    const auto fbmCase = [&](double f, const char* regime) {
        // Six octaves whatever the footprint (bias 10 saturates the count at --octaves 6).
        cases.push_back({"fbm6", regime, noiseField(fbmSpec(6, 10.0), f), naiveFbm6(), f, 6});
    };
    const auto worleyCase = [&](double f, const char* regime) {
        WorleyParams w;
        cases.push_back({"worley_f1",
                         regime,
                         worleyField(w, f),
                         {[w](const glm::dvec3& p) { return float(worley(p, w)); }},
                         f,
                         1});
    };
    perlinCase(2.0, "many: 128 voxels/cell");
    perlinCase(128.0, "few: 2 voxels/cell");
    fbmCase(2.0, "many: 128..4 voxels/cell");
    fbmCase(8.0, "few: 32..1 voxels/cell");
    worleyCase(4.0, "many: 64 voxels/cube");
    worleyCase(64.0, "few: 4 voxels/cube");

    Csv csv(
        o.out + "/kernels.csv",
        "noise,regime,frequency,octaves,isa,ns_per_voxel,naive_ns_per_voxel,speedup_vs_naive,res");
    std::printf(
        "\n== kernels: ns/voxel/core into VDB leaves, %d^3 (naive: point API per voxel, %d^3)\n",
        res, naiveRes);
    std::printf("%-10s %-26s %-7s %10s %10s %8s  %s\n", "noise", "regime", "isa", "ns/voxel",
                "naive", "ratio", "issue target (widest isa)");
    // The targets, ns per voxel per core on the widest instruction set.
    const std::map<std::string, double> targets = {
        {"perlin", 0.5}, {"fbm6", 2.5}, {"worley_f1", 8.0}};
    LeafSet leaves(res, h);
    const size_t voxels = leaves.voxels();
    const KernelIsa saved = detail::activeKernelIsa();
    const std::vector<KernelIsa> order = isas();  // widest first
    for (const KernelCase& c : cases) {
        const double naive = naiveNsPerVoxel(c.naive, naiveRes, h, c.frequency, minTime);
        for (KernelIsa isa : order) {
            detail::setKernelIsa(isa);
            const double t = bestCpuTime([&] { leaves.fill(*c.field); }, minTime);
            const double ns = nsPerVoxel(t, voxels);
            std::string target;
            if (isa == order.front() && targets.count(c.name)) {
                const double goal = targets.at(c.name);
                char text[64];
                std::snprintf(text, sizeof text, "<= %.1f: %s", goal,
                              ns <= goal ? "met" : "missed");
                target = text;
            }
            std::printf("%-10s %-26s %-7s %10.3f %10.2f %7.1fx  %s\n", c.name.c_str(),
                        c.regime.c_str(), detail::kernelIsaName(isa), ns, naive, naive / ns,
                        target.c_str());
            csv.row(c.name, c.regime, c.frequency, c.octaves, detail::kernelIsaName(isa), ns, naive,
                    naive / ns, res);
        }
    }
    detail::setKernelIsa(saved);
}

}  // namespace vdbnoise::bench
