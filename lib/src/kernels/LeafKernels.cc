// The leaf kernels' dispatcher and their scalar parts: per-axis tables, fractal plans and the
// single-point form of the float grid kernel (the definition the leaf kernel reproduces).

#include "vdbnoise/detail/LeafKernels.h"

#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Perlin.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace vdbnoise::detail {

namespace scalar {
extern const LeafKernelTable kTable;
}
namespace sse2 {
extern const LeafKernelTable kTable;
}
#if VDBNOISE_HAVE_AVX2_KERNELS
namespace avx2 {
extern const LeafKernelTable kTable;
}
#endif
#if VDBNOISE_HAVE_AVX512_KERNELS
namespace avx512 {
extern const LeafKernelTable kTable;
}
#endif

namespace {

bool cpuHas(KernelIsa isa)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
    switch (isa) {
        case KernelIsa::Scalar:
        case KernelIsa::Sse2: return true;
        case KernelIsa::Avx2:
#if VDBNOISE_HAVE_AVX2_KERNELS
            // The variant is built with -mavx2 -mpopcnt -mbmi -mbmi2 (lib/CMakeLists.txt).
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt") &&
                   __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
#else
            return false;
#endif
        case KernelIsa::Avx512:
#if VDBNOISE_HAVE_AVX512_KERNELS
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                   __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
                   __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt") &&
                   __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2");
#else
            return false;
#endif
    }
    return false;
#else
    return isa == KernelIsa::Scalar || isa == KernelIsa::Sse2;
#endif
}

KernelIsa widestSupported()
{
    for (KernelIsa isa : {KernelIsa::Avx512, KernelIsa::Avx2, KernelIsa::Sse2}) {
        if (cpuHas(isa)) return isa;
    }
    return KernelIsa::Scalar;
}

KernelIsa initialIsa()
{
    const KernelIsa widest = widestSupported();
    const char* env = std::getenv("VDBNOISE_SIMD");
    if (!env) return widest;
    for (KernelIsa isa : {KernelIsa::Scalar, KernelIsa::Sse2, KernelIsa::Avx2, KernelIsa::Avx512}) {
        if (std::strcmp(env, kernelIsaName(isa)) == 0) return cpuHas(isa) ? isa : widest;
    }
    return widest;
}

std::atomic<int>& isaSlot()
{
    static std::atomic<int> slot{int(initialIsa())};
    return slot;
}

}  // namespace

const char* kernelIsaName(KernelIsa isa)
{
    switch (isa) {
        case KernelIsa::Scalar: return "scalar";
        case KernelIsa::Sse2: return "sse2";
        case KernelIsa::Avx2: return "avx2";
        case KernelIsa::Avx512: return "avx512";
    }
    return "unknown";
}

bool kernelIsaSupported(KernelIsa isa)
{
    return cpuHas(isa);
}

KernelIsa activeKernelIsa()
{
    return KernelIsa(isaSlot().load(std::memory_order_relaxed));
}

void setKernelIsa(KernelIsa isa)
{
    isaSlot().store(int(cpuHas(isa) ? isa : widestSupported()), std::memory_order_relaxed);
}

const LeafKernelTable& leafKernels(KernelIsa isa)
{
    switch (isa) {
        case KernelIsa::Scalar: return scalar::kTable;
        case KernelIsa::Sse2: return sse2::kTable;
#if VDBNOISE_HAVE_AVX2_KERNELS
        case KernelIsa::Avx2: return avx2::kTable;
#endif
#if VDBNOISE_HAVE_AVX512_KERNELS
        case KernelIsa::Avx512: return avx512::kTable;
#endif
        default: break;
    }
    return sse2::kTable;
}

const LeafKernelTable& leafKernels()
{
    return leafKernels(activeKernelIsa());
}

// ---------------------------------------------------------------------------------------------
// The float grid Perlin kernel

GridAxisValue gridAxisValue(double q, int latticeOffset)
{
    const LatticeSplit s = splitCoordinate(q);
    GridAxisValue v;
    v.cell = (s.cell + latticeOffset) & (kPerlinPeriod - 1);
    const float f = float(s.frac);
    v.w1 = fade(f);
    v.w0 = 1.0f - v.w1;
    v.a0 = v.w0 * f;
    v.a1 = v.w1 * (f - 1.0f);
    return v;
}

float gridPerlin(const glm::dvec3& q, const glm::ivec3& lattice)
{
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) return 0.0f;
    const GridAxisValue x = gridAxisValue(q.x, lattice.x);
    const GridAxisValue y = gridAxisValue(q.y, lattice.y);
    const GridAxisValue z = gridAxisValue(q.z, lattice.z);
    const uint8_t* P = kPerlinPerm;
    constexpr int kMask = kPerlinPeriod - 1;
    float rx[2], s[2];
    for (int a = 0; a < 2; ++a) {
        const int px = P[(x.cell + a) & kMask];
        float qx[2], qy[2], qz[2];
        for (int b = 0; b < 2; ++b) {
            const int pxy = P[px + ((y.cell + b) & kMask)];
            const int h0 = P[pxy + z.cell] & 15;
            const int h1 = P[pxy + ((z.cell + 1) & kMask)] & 15;
            // Stage 1: the z contraction.
            qx[b] = z.w0 * kGridGradX[h0] + z.w1 * kGridGradX[h1];
            qy[b] = z.w0 * kGridGradY[h0] + z.w1 * kGridGradY[h1];
            qz[b] = z.a0 * kGridGradZ[h0] + z.a1 * kGridGradZ[h1];
        }
        // Stage 2: the y contraction.
        rx[a] = y.w0 * qx[0] + y.w1 * qx[1];
        s[a] = (y.a0 * qy[0] + y.a1 * qy[1]) + (y.w0 * qz[0] + y.w1 * qz[1]);
    }
    // Stage 3: the x contraction.
    return (x.a0 * rx[0] + x.w0 * s[0]) + (x.a1 * rx[1] + x.w1 * s[1]);
}

// ---------------------------------------------------------------------------------------------
// Fractal plans: fbmOctaves<float> and turbulenceOctaves<float> unrolled into terms.

namespace {

OctaveTerm octaveTerm(OctaveOp op, int octave, double lambda, uint32_t seed, float weight)
{
    OctaveTerm t;
    t.op = op;
    t.octave = octave;
    t.lambda = lambda;
    const glm::ivec3 lattice = seedOffset(seed, octave);
    for (int a = 0; a < 3; ++a) t.lattice[a] = lattice[a];
    t.weight = weight;
    return t;
}

void addTerm(FractalPlan& plan, const OctaveTerm& term)
{
    plan.terms[plan.termCount++] = term;
    plan.amplitude += termScale(term);
}

void addConstant(FractalPlan& plan, float c)
{
    plan.constants[plan.constantCount++] = c;
}

}  // namespace

namespace {

/// makeFractalPlan for a still fractal (time 0).
FractalPlan makeStillPlan(NoiseType type, double n, const FractalParams& params)
{
    FractalPlan plan;
    if (type == NoiseType::Perlin) {
        plan.single = true;
        addTerm(plan, octaveTerm(OctaveOp::Store, 0, 1.0, params.seed, 1.0f));
        return plan;
    }
    const OctaveSchedule schedule = octaveSchedule(n, params);
    if (type == NoiseType::FBm) {
        // fbmOctaves<float>
        schedule.forEachFbmOctave([&](const Octave& o) {
            addTerm(plan, octaveTerm(OctaveOp::Add, o.index, o.frequency, params.seed,
                                     float(o.weight * o.blend)));
        });
        return plan;
    }
    // turbulenceOctaves<float> (Turbulence, Wrinkled)
    const OctaveRule& rule = schedule.rule();
    schedule.forEachTurbulenceTerm([&](const Octave& o, TurbulenceTerm kind) {
        switch (kind) {
            case TurbulenceTerm::Abs:
                addTerm(plan, octaveTerm(OctaveOp::AddAbs, o.index, o.frequency, params.seed,
                                         float(o.weight)));
                return;
            case TurbulenceTerm::Lerp: {
                // Real(o) * lerp(Real(blend), a, absN) = w·(c + t·|N|) with c = (1 − t)·a in float.
                const float t = float(o.blend), a = float(rule.partialMean);
                if (!schedule.lerpUsesNoise()) {
                    // absN = 0: Real(o) * lerp(t, a, 0), a constant.
                    addConstant(plan, float(o.weight) * ((1.0f - t) * a + t * 0.0f));
                    return;
                }
                OctaveTerm term = octaveTerm(OctaveOp::AddLerpAbs, o.index, o.frequency,
                                             params.seed, float(o.weight));
                term.t = t;
                term.c = (1.0f - t) * a;
                addTerm(plan, term);
                return;
            }
            case TurbulenceTerm::Mean:
                addConstant(plan, float(o.weight * rule.clampedMean));
                return;
        }
    });
    return plan;
}

/// Whether a term carries a time offset.
bool shifted(const OctaveTerm& t)
{
    return t.shift[0] != 0.0 || t.shift[1] != 0.0 || t.shift[2] != 0.0;
}

/// q + the term's time offset (q itself when still, keeping its bits).
glm::dvec3 shiftedPoint(const OctaveTerm& t, const glm::dvec3& q)
{
    return shifted(t) ? q + glm::dvec3(t.shift[0], t.shift[1], t.shift[2]) : q;
}

}  // namespace

FractalPlan makeFractalPlan(NoiseType type, double n, const FractalParams& params)
{
    FractalPlan plan = makeStillPlan(type, n, params);
    // Time: each octave of a fractal drifts by its own offset (single Perlin noise stays still).
    if (params.time != 0.0 && !plan.single) {
        for (int i = 0; i < plan.termCount; ++i) {
            OctaveTerm& t = plan.terms[i];
            const glm::dvec3 o = octaveTimeOffset(params.seed, t.octave, params.time);
            for (int a = 0; a < 3; ++a) t.shift[a] = o[a];
        }
    }
    return plan;
}

double termScale(const OctaveTerm& t)
{
    return std::fabs(double(t.weight)) *
           (t.op == OctaveOp::AddLerpAbs ? std::fabs(double(t.t)) : 1.0);
}

void termRange(const OctaveTerm& t, double& least, double& most)
{
    const double w = t.weight;
    switch (t.op) {
        case OctaveOp::Store:
        case OctaveOp::Add:
            most = kPerlinBound * std::fabs(w);
            least = -most;
            return;
        case OctaveOp::AddAbs:
            most = std::max(0.0, kPerlinBound * w);
            least = std::min(0.0, kPerlinBound * w);
            return;
        case OctaveOp::AddLerpAbs: {
            const double a = w * double(t.c);
            const double b = w * (double(t.c) + kPerlinBound * double(t.t));
            most = std::max(a, b);
            least = std::min(a, b);
            return;
        }
    }
}

float evaluateFractalPlan(const FractalPlan& plan, const glm::dvec3& q)
{
    if (plan.single) {
        const OctaveTerm& t = plan.terms[0];
        return gridPerlin(t.lambda * q, glm::ivec3(t.lattice[0], t.lattice[1], t.lattice[2]));
    }
    float sum = 0.0f;
    for (int i = 0; i < plan.termCount; ++i) {
        const OctaveTerm& t = plan.terms[i];
        const float v = gridPerlin(t.lambda * shiftedPoint(t, q),
                                   glm::ivec3(t.lattice[0], t.lattice[1], t.lattice[2]));
        switch (t.op) {
            case OctaveOp::Store: sum = v; break;
            case OctaveOp::Add: sum = sum + t.weight * v; break;
            case OctaveOp::AddAbs: sum = sum + t.weight * std::fabs(v); break;
            case OctaveOp::AddLerpAbs: sum = sum + t.weight * (t.c + t.t * std::fabs(v)); break;
        }
    }
    for (int i = 0; i < plan.constantCount; ++i) sum = sum + plan.constants[i];
    return sum;
}

namespace {

/// A plan of one noise alone, which noiseLeaf and noisePacked compute.
bool singleNoisePlan(const FractalPlan& plan)
{
    return plan.single && plan.termCount == 1 && plan.constantCount == 0 && !shifted(plan.terms[0]);
}

/// For evaluateFractalPlanLeaf's early stop: remaining[i], an upper bound of what the terms
/// after i and the constants can still add (with a margin for float rounding); false when the
/// stop can never happen (threshold −inf, or below every partial sum).
bool earlyStopBounds(const FractalPlan& plan, double threshold, double* remaining)
{
    if (!(threshold > -std::numeric_limits<double>::infinity())) return false;
    double rest = 0, scale = 1, lowest = 0;
    for (int i = 0; i < plan.constantCount; ++i) rest += double(plan.constants[i]);
    for (int i = plan.termCount - 1; i >= 0; --i) {
        remaining[i] = rest;
        double up = 0, down = 0;  // the most and the least the term can add
        termRange(plan.terms[i], down, up);
        rest += up;
        scale += std::fabs(up);
        lowest += std::min(0.0, down);
    }
    // Float rounding of at most 66 sums of values below `scale`, with room to spare.
    for (int i = 0; i < plan.termCount; ++i)
        remaining[i] = std::max(0.0, remaining[i]) + 1e-5 * scale;
    // Every partial sum is at least `lowest` (the terms' least contributions that are negative),
    // up to rounding: below that the stop never happens, and is not tested (a caller keeping
    // every value, or a threshold below the field's range).
    return threshold >= lowest - 1e-3 * (scale - lowest);
}

}  // namespace

int evaluateFractalPlanLeafPacked(const FractalPlan& plan, const double qx[kLeafDim],
                                  const double qy[kLeafDim], const double qz[kLeafDim],
                                  float cutoff, float* buffer, uint64_t* mask)
{
    if (!singleNoisePlan(plan)) return -1;
    return leafKernels().noisePacked(plan.terms[0], qx, qy, qz, cutoff, buffer, mask);
}

void evaluateFractalPlanLeaf(const FractalPlan& plan, const double qx[kLeafDim],
                             const double qy[kLeafDim], const double qz[kLeafDim], double* out,
                             double threshold)
{
    constexpr int kVoxels = kLeafVoxels;
    const LeafKernelTable& kernels = leafKernels();
    // One noise alone: the kernel writes the doubles itself (the same values as the sum below,
    // widened by finishSum).
    if (singleNoisePlan(plan) && kernels.noiseLeaf(plan.terms[0], qx, qy, qz, out)) {
        return;
    }
    alignas(64) float sum[kVoxels];
    // A first term that stores (single noise) writes every voxel: no zeros to add to.
    if (plan.termCount == 0 || !(plan.single || plan.terms[0].op == OctaveOp::Store))
        std::fill(sum, sum + kVoxels, 0.0f);
    // remaining[i]: an upper bound of what terms after i and the constants can still add.
    double remaining[FractalPlan::kMaxTerms + 1];
    const bool early = !plan.single && earlyStopBounds(plan, threshold, remaining);
    for (int i = 0; i < plan.termCount; ++i) {
        OctaveTerm term = plan.terms[i];
        if (plan.single) term.op = OctaveOp::Store;
        // A time offset moves the octave's coordinates (in double, before the lattice split).
        double sx[kLeafDim], sy[kLeafDim], sz[kLeafDim];
        const double *tx = qx, *ty = qy, *tz = qz;
        if (shifted(term)) {
            for (int t = 0; t < kLeafDim; ++t) {
                sx[t] = qx[t] + term.shift[0];
                sy[t] = qy[t] + term.shift[1];
                sz[t] = qz[t] + term.shift[2];
            }
            tx = sx, ty = sy, tz = sz;
        }
        if (!kernels.octaveLeaf(term, tx, ty, tz, sum)) {
            // Voxels more than about two lattice cells apart (or coordinates beyond double
            // range): this octave one voxel at a time, the same arithmetic, combined the same way.
            alignas(64) float values[kVoxels];
            const glm::ivec3 lattice(term.lattice[0], term.lattice[1], term.lattice[2]);
            for (int n = 0; n < kVoxels; ++n) {
                values[n] = gridPerlin(
                    term.lambda * glm::dvec3(tx[n >> 6], ty[(n >> 3) & 7], tz[n & 7]), lattice);
            }
            kernels.combineValues(term, values, sum);
        }
        if (early && i + 1 < plan.termCount &&
            double(kernels.maxValue(sum)) + remaining[i] <= threshold) {
            // Every voxel stays at or below threshold whatever the remaining octaves add.
            for (int n = 0; n < kVoxels; ++n) out[n] = double(sum[n]);
            return;
        }
    }
    kernels.finishSum(sum, plan.constants, plan.constantCount, out);
}

}  // namespace vdbnoise::detail
