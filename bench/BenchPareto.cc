// vdbnoise_bench, sections "pareto" and "bias": for Perlin, FBm, turbulence and Worley F1 and
// each configuration (float or double kernel, SIMD or scalar, octave clamping off / pbrt's rule /
// biased rules, fewer octaves, 1/8/27 samples per voxel), ns per voxel and the errors (a)
// against the double kernel, (b) the alias error (AliasError.h; docs/NOISE.md, "Alias error"),
// (c) against a box filter of each voxel, with the Pareto front; and the octave-count bias
// −0.5 … +2.5 for ω ∈ {0.5, 0.7, 0.85} (docs/NOISE.md, "Octave clamping in grids"). With pareto,
// the accuracy table: FBm alias error as written (clamped to the density range: the old ±0.6
// and naturalRange) for the blended default, the Nyquist weighting and point sampling, ω 0.5 /
// 0.7 / 0.85, footprints 1/16, 1/32, 1/64 -> accuracy.csv.

#include "AliasError.h"
#include "Bench.h"

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace vdbnoise::bench {

namespace {

/// One way to make the grid.
struct Config {
    std::string family, label;
    Precision precision = Precision::Float;
    KernelIsa isa = KernelIsa::Avx512;
    double bias = kGridOctaveBias;
    int octaves = 8;        // maxOctaves
    bool clampOff = false;  // every octave up to `octaves`, whatever the footprint
    int supersample = 1;    // samples per voxel and axis
    bool pointApi = false;  // Worley: the per-voxel search instead of the leaf search
    bool isDefault = false;
    bool nyquist = false;  // OctaveWeighting::Nyquist (bias 0)
};

/// The field a configuration samples (noise space = world, frequency 1).
FieldPtr configField(const Scenario& s, const Config& c)
{
    if (s.mode == "worley_f1") {
        const FieldPtr w = worleyField(WorleyParams{}, 1.0);
        if (!c.pointApi) return w;
        // The per-voxel search (Field's default evaluateLeaf).
        struct PointWorley final : Field {
            FieldPtr inner;
            double evaluate(const glm::dvec3& p, double h) const override
            {
                return inner->evaluate(p, h);
            }
            Interval bound(const Box& b, double h) const override { return inner->bound(b, h); }
        };
        auto p = std::make_shared<PointWorley>();
        p->inner = w;
        return p;
    }
    NoiseSpec spec;
    spec.type = scenarioNoise(s);
    spec.fractal.omega = s.omega;
    spec.fractal.maxOctaves = c.octaves;
    spec.fractal.octaveBias = c.clampOff ? 1000.0 : c.bias;
    if (c.nyquist) spec.fractal.weighting = OctaveWeighting::Nyquist;
    return noiseField(spec, 1.0, glm::dvec3(0.0), c.precision);
}

/// Mean of s³ samples per voxel: the subsamples of a leaf's voxels form s³ leaves of spacing
/// h/s, each sample evaluated with the octave count of its own footprint h/s.
class SupersampleField final : public Field {
public:
    SupersampleField(FieldPtr inner, int s) : mInner(std::move(inner)), mS(s) {}
    double evaluate(const glm::dvec3& p, double h) const override
    {
        double sum = 0;
        for (int a = 0; a < mS; ++a)
            for (int b = 0; b < mS; ++b)
                for (int c = 0; c < mS; ++c) {
                    const glm::dvec3 o = (glm::dvec3(a, b, c) + 0.5) / double(mS) - 0.5;
                    sum += mInner->evaluate(p + h * o, h / mS);
                }
        return sum / (mS * mS * mS);
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        const double hs = leaf.voxelSize / mS;
        const glm::dvec3 fine0 = leaf.origin - 0.5 * leaf.voxelSize + 0.5 * hs;
        std::fill(out, out + kLeafVoxels, 0.0);
        double values[kLeafVoxels];
        int coarse[8 * 3];
        for (int f = 0; f < 8 * mS; ++f) coarse[f] = f / mS;
        for (int u = 0; u < mS; ++u)
            for (int v = 0; v < mS; ++v)
                for (int w = 0; w < mS; ++w) {
                    mInner->evaluateLeaf(LeafPoints{fine0 + 8.0 * hs * glm::dvec3(u, v, w), hs},
                                         values);
                    for (int n = 0; n < kLeafVoxels; ++n) {
                        const int i = coarse[8 * u + (n >> 6)], j = coarse[8 * v + ((n >> 3) & 7)],
                                  k = coarse[8 * w + (n & 7)];
                        out[64 * i + 8 * j + k] += values[n];
                    }
                }
        const double inv = 1.0 / (mS * mS * mS);
        for (int n = 0; n < kLeafVoxels; ++n) out[n] *= inv;
    }
    Interval bound(const Box& box, double h) const override { return mInner->bound(box, h / mS); }

private:
    FieldPtr mInner;
    int mS;
};

FieldPtr withSupersampling(FieldPtr f, int s)
{
    return s == 1 ? f : std::make_shared<SupersampleField>(f, s);
}

/// ns per voxel (thread CPU time) of a field into VDB leaves of a (timeRes)³ grid.
double fieldNs(const Field& field, double h, int timeRes, double minTime)
{
    LeafSet leaves(timeRes, h, glm::dvec3(0.3));
    const double t = bestCpuTime([&] { leaves.fill(field); }, minTime);
    return nsPerVoxel(t, leaves.voxels());
}

std::vector<Config> configsFor(const Scenario& s, KernelIsa widest)
{
    std::vector<Config> v;
    const auto add = [&](Config c) {
        if (c.isa == KernelIsa::Avx512) c.isa = widest;
        v.push_back(c);
    };
    // The CLI's defaults: float kernel, the widest instruction set, the grid bias of the mode.
    const double defaultBias =
        gridOctaveBias(s.mode == "turbulence" ? NoiseType::Turbulence : NoiseType::FBm);
    Config def;
    def.family = "default";
    def.label = "float simd";
    def.isa = widest;
    def.bias = defaultBias;
    def.isDefault = true;
    // The default with one thing changed (the caller sets it).
    const auto variant = [&](const char* family, const std::string& label) {
        Config c = def;
        c.isDefault = false;
        c.family = family;
        c.label = label;
        return c;
    };
    const bool worley = s.mode == "worley_f1";
    add(def);
    if (!worley) {
        Config c = variant("double", "double kernel");
        c.precision = Precision::Double;
        add(c);
    }
    Config c = variant("scalar", "float scalar isa");
    c.isa = KernelIsa::Scalar;
    add(c);
    if (worley) {
        c = variant("point", "per-voxel search");
        c.pointApi = true;
        add(c);
    }
    for (int ss : {2, 3}) {
        c = variant("supersample", std::to_string(ss * ss * ss) + " samples");
        c.supersample = ss;
        add(c);
    }
    if (worley || s.mode == "perlin") return v;
    c = variant("nyquist", "nyquist weights");
    c.nyquist = true;
    c.bias = 0.0;
    add(c);
    c = variant("clamp_off", "8 octaves (no clamping)");
    c.clampOff = true;
    add(c);
    for (double bias : {-0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5}) {
        if (bias == defaultBias) continue;
        char label[64];
        std::snprintf(label, sizeof label, "bias %+.1f", bias);
        c = variant(bias == 0.0 ? "pbrt" : "bias", label);
        c.bias = bias;
        add(c);
    }
    for (int k = 1; k <= 7; ++k) {
        c = variant("fewer_octaves", std::to_string(k) + " octaves");
        c.octaves = k;
        c.clampOff = true;
        add(c);
    }
    return v;
}

/// Alias and box error of grid values v against truth.
void gridErrors(const std::vector<double>& v, const Truth& truth, double& alias, double& box)
{
    alias = rmsDiff(v, truth.lowpass) / truth.rms;
    box = rmsDiff(v, truth.box) / truth.rms;
}

/// The scenarios of the pareto and bias sections (fewer with --quick).
std::vector<Scenario> paretoScenarios(const Options& o, bool pareto, bool bias)
{
    std::vector<Scenario> scenarios;
    for (const char* mode : {"fbm", "turbulence"})
        for (double omega : {0.5, 0.7, 0.85})
            for (double fp : {1.0 / 16, 1.0 / 32, 1.0 / 64}) {
                if (o.quick && (omega != 0.5 || fp != 1.0 / 16)) continue;
                if (std::string(mode) == "turbulence" && !bias && omega != 0.5) continue;
                // 1/32: the accuracy table only (FBm).
                if (fp == 1.0 / 32 && (std::string(mode) != "fbm" || !pareto)) continue;
                scenarios.push_back({mode, omega, fp, 8});
            }
    if (pareto) {
        for (double fp : {1.0 / 16, 1.0 / 64}) {
            if (o.quick && fp != 1.0 / 16) continue;
            scenarios.push_back({"perlin", 0.5, fp, 1});
            scenarios.push_back({"worley_f1", 0.5, fp, 1});
        }
    }
    return scenarios;
}

/// The bias search of one scenario: alias and box error for biases −0.5 … +2.5.
void runBiasSearch(const Scenario& s, const ErrorGrid& g, const Truth& truth, KernelIsa widest,
                   Csv& csv)
{
    detail::setKernelIsa(widest);
    std::printf("   bias:");
    for (int b2 = -1; b2 <= 5; ++b2) {
        Config c;
        c.bias = 0.5 * b2;
        const FieldPtr f = configField(s, c);
        double alias, box;
        gridErrors(sampleGrid(*f, g.x0, s.footprint, g.G), truth, alias, box);
        const double n = octaveCount(s.footprint, s.maxOctaves, c.bias);
        std::printf(" %+.1f->%.4f", c.bias, alias);
        csv.row(s.mode, s.omega, s.footprint, c.bias, n, alias, box);
    }
    std::printf("\n");
}

/// One configuration's run time and errors.
struct ParetoRow {
    Config c;
    double ns, errMax, errRms, alias, box, n;
};

/// Every configuration of a scenario, timed and measured.
std::vector<ParetoRow> paretoRows(const Scenario& s, const ErrorGrid& g, const Truth& truth,
                                  KernelIsa widest, int timeRes, double minTime)
{
    const bool noiseMode = s.mode == "fbm" || s.mode == "turbulence";
    std::vector<ParetoRow> rows;
    for (const Config& c : configsFor(s, widest)) {
        detail::setKernelIsa(c.isa);
        const FieldPtr f = withSupersampling(configField(s, c), c.supersample);
        const std::vector<double> v = sampleGrid(*f, g.x0, s.footprint, g.G);
        ParetoRow r{c, fieldNs(*f, s.footprint, timeRes, minTime), 0, 0, 0, 0, 0};
        gridErrors(v, truth, r.alias, r.box);
        r.n = s.mode == "perlin" || s.mode == "worley_f1" ? 1.0
              : c.nyquist ? nyquistOctaveCount(s.footprint / c.supersample, c.bias)
                          : octaveCount(s.footprint / c.supersample, c.octaves,
                                        c.clampOff ? 1000.0 : c.bias);
        if (noiseMode || s.mode == "perlin") {
            Config dc = c;
            dc.precision = Precision::Double;
            const std::vector<double> dv = sampleGrid(
                *withSupersampling(configField(s, dc), dc.supersample), g.x0, s.footprint, g.G);
            r.errMax = maxDiff(v, dv);
            r.errRms = rmsDiff(v, dv);
        }
        rows.push_back(r);
    }
    return rows;
}

/// Prints the rows of a scenario, marking the Pareto front (no other row is at least as fast
/// and at least as accurate) and the default, and writes them to pareto.csv.
void reportFront(const Scenario& s, const std::vector<ParetoRow>& rows, Csv& csv)
{
    for (const ParetoRow& r : rows) {
        bool dominated = false;
        for (const ParetoRow& q : rows) {
            if (&q == &r) continue;
            if (q.ns <= r.ns && q.alias <= r.alias && (q.ns < r.ns || q.alias < r.alias))
                dominated = true;
        }
        std::printf(
            "   %-14s %-24s %-7s n=%-5.2f %8.2f ns/voxel  alias %.4f  box %.4f  vs double "
            "%.2g%s%s\n",
            r.c.family.c_str(), r.c.label.c_str(), detail::kernelIsaName(r.c.isa), r.n, r.ns,
            r.alias, r.box, r.errMax, dominated ? "" : "  [front]",
            r.c.isDefault ? "  <- default" : "");
        csv.row(s.mode, s.omega, s.footprint, r.c.family, r.c.label,
                r.c.precision == Precision::Double ? "double" : "float",
                detail::kernelIsaName(r.c.isa), r.c.bias, r.n,
                r.c.supersample * r.c.supersample * r.c.supersample, r.ns, r.errMax, r.errRms,
                r.alias, r.box, r.c.isDefault ? 1 : 0, dominated ? 0 : 1);
    }
}

/// The grid values as written, back in noise units: clamped to [low, high].
std::vector<double> asWritten(std::vector<double> v, ValueRange range)
{
    for (double& x : v) x = std::clamp(x, range.low, range.high);
    return v;
}

/// The accuracy table of one FBm scenario: alias error unclamped and as written (±0.6, the old
/// default, and naturalRange) of the default, the Nyquist weighting and point sampling.
void runAccuracy(const Scenario& s, const ErrorGrid& g, const Truth& truth, KernelIsa widest,
                 Csv& csv)
{
    detail::setKernelIsa(widest);
    struct Row {
        const char* name;
        Config c;
    };
    Config def, nyq, point;
    def.bias = kGridOctaveBias;
    nyq.nyquist = true;
    nyq.bias = 0.0;
    point.clampOff = true;
    double pointAlias[3] = {0, 0, 0};
    for (const Row& row : {Row{"point", point}, Row{"default", def}, Row{"nyquist", nyq}}) {
        NoiseSpec spec;
        spec.fractal.omega = s.omega;
        spec.fractal.maxOctaves = row.c.octaves;
        spec.fractal.octaveBias = row.c.clampOff ? 1000.0 : row.c.bias;
        if (row.c.nyquist) spec.fractal.weighting = OctaveWeighting::Nyquist;
        const FieldPtr f = configField(s, row.c);
        const std::vector<double> v = sampleGrid(*f, g.x0, s.footprint, g.G);
        const double n = f->octavesUsed(s.footprint);
        const ValueRange range = naturalRange(spec, n);
        double alias[3];
        alias[0] = rmsDiff(v, truth.lowpass) / truth.rms;
        alias[1] = rmsDiff(asWritten(v, ValueRange{-0.6, 0.6}), truth.lowpass) / truth.rms;
        alias[2] = rmsDiff(asWritten(v, range), truth.lowpass) / truth.rms;
        long clamped = 0;
        for (double x : v) clamped += x < range.low || x > range.high ? 1 : 0;
        if (row.c.clampOff) std::copy(alias, alias + 3, pointAlias);
        const double ns = fieldNs(*f, s.footprint, 32, 0.05);
        std::printf(
            "   accuracy %-8s n=%-5.2f range ±%.3f (%.3f%% clamped) %6.2f ns  alias %.4f "
            "(%.2fx point)  written ±0.6 %.4f (%.2fx)  written natural %.4f (%.2fx point "
            "unclamped, %.2fx point written)\n",
            row.name, n, range.high, 100.0 * double(clamped) / double(v.size()), ns, alias[0],
            alias[0] / pointAlias[0], alias[1], alias[1] / pointAlias[1], alias[2],
            alias[2] / pointAlias[0], alias[2] / pointAlias[2]);
        csv.row(s.omega, s.footprint, row.name, n, range.low, range.high, ns, alias[0], alias[1],
                alias[2], pointAlias[0], pointAlias[2]);
        // The speed issue's accuracy row: the default grid as written at ω 0.7, footprints 1/16
        // and 1/32, at most half point sampling's alias error.
        const bool target = s.omega == 0.7 && (s.footprint == 1.0 / 16 || s.footprint == 1.0 / 32);
        if (target && std::string(row.name) == "default") {
            const double ratio = alias[2] / pointAlias[2];
            std::printf(
                "   default grid as written: %.2fx point sampling's alias error (target <= "
                "0.5x: %s)\n",
                ratio, ratio <= 0.5 ? "met" : "missed");
        }
    }
}

}  // namespace

void runPareto(const Options& o, bool pareto, bool bias)
{
    ErrorGrid g;
    if (o.quick) {
        g.G = 16;
        g.M = 8;
    }
    const int timeRes = o.quick ? 16 : 64;
    const double minTime = o.quick ? 0.005 : 0.15;
    const KernelIsa saved = detail::activeKernelIsa(), widest = isas().front();
    std::unique_ptr<Csv> paretoCsv, biasCsv, accuracyCsv;
    if (pareto) {
        accuracyCsv = std::make_unique<Csv>(
            o.out + "/accuracy.csv",
            "omega,footprint,weights,octaves,low,high,ns_per_voxel,alias_err,alias_err_written_0.6,"
            "alias_err_written,point_alias_err,point_alias_err_written");
        paretoCsv = std::make_unique<Csv>(
            o.out + "/pareto.csv",
            "mode,omega,footprint,family,label,precision,isa,bias,octaves,supersample,ns_per_voxel,"
            "err_vs_double_max,err_vs_double_rms,alias_err,box_err,is_default,on_front");
    }
    if (bias) {
        biasCsv = std::make_unique<Csv>(o.out + "/bias_search.csv",
                                        "mode,omega,footprint,bias,octaves,alias_err,box_err");
    }
    const std::vector<Scenario> scenarios = paretoScenarios(o, pareto, bias);
    std::printf(
        "\n== pareto/bias: %d^3 grids, truth %d^3 (4x finer, margin %d voxels), alias error = "
        "RMS(grid - lowpassed truth)/RMS(truth)\n",
        g.G, g.n(), g.M);
    for (const Scenario& s : scenarios) {
        const double t0 = now();
        const Truth truth = makeTruth(s, g);
        std::printf("-- %s omega %.2f footprint 1/%g (truth %.1f s)\n", s.mode.c_str(), s.omega,
                    1.0 / s.footprint, now() - t0);
        const bool noiseMode = s.mode == "fbm" || s.mode == "turbulence";
        if (bias && noiseMode) runBiasSearch(s, g, truth, widest, *biasCsv);
        if (pareto && s.mode == "fbm") runAccuracy(s, g, truth, widest, *accuracyCsv);
        if (!pareto || (s.mode == "turbulence" && s.omega != 0.5) || s.footprint == 1.0 / 32 ||
            (s.mode == "fbm" && s.omega != 0.5 && s.footprint != 1.0 / 64)) {
            continue;
        }
        reportFront(s, paretoRows(s, g, truth, widest, timeRes, minTime), *paretoCsv);
    }
    detail::setKernelIsa(saved);
}

}  // namespace vdbnoise::bench
