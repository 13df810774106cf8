// Time-evolving noise (noise/Animation.h): time 0 keeps every bit, values are continuous in
// time, frames 1/24 s apart differ yet stay strongly correlated, the change is not a rigid
// translation, and the leaf kernels agree with the point path on every instruction set (what a
// frame costs against a still cloud is measured by vdbnoise_bench --sections cloud).

#include "vdbnoise/detail/LeafKernels.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Animation.h"
#include "vdbnoise/noise/Fractal.h"
#include "vdbnoise/noise/Noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace vdbnoise;
using detail::KernelIsa;

namespace {

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

std::vector<glm::dvec3> randomPoints(int n, double extent, uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-extent, extent);
    std::vector<glm::dvec3> pts(n);
    for (auto& p : pts) p = glm::dvec3(u(rng), u(rng), u(rng));
    return pts;
}

FractalParams params(uint32_t seed, double time)
{
    FractalParams f;
    f.omega = 0.5;
    f.maxOctaves = 6;
    f.seed = seed;
    f.time = time;
    return f;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b)
{
    double ma = 0, mb = 0;
    for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
    ma /= double(a.size()), mb /= double(b.size());
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
}

TEST(Animation, OffsetIsZeroAtTimeZeroAndLinear)
{
    for (uint32_t seed : {0u, 1u, 77u}) {
        for (int i = 0; i < 10; ++i) {
            const glm::dvec3 z = octaveTimeOffset(seed, i, 0.0);
            EXPECT_TRUE(sameBits(z.x, 0.0) && sameBits(z.y, 0.0) && sameBits(z.z, 0.0));
            const glm::dvec3 a = octaveTimeOffset(seed, i, 1.0), b = octaveTimeOffset(seed, i, 2.5);
            EXPECT_NEAR(std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z),
                        kOctaveDriftSpeed * std::pow(1.99, -i / 3.0), 1e-12);
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], 2.5 * a[k], 1e-12);
        }
        // Octaves move in different directions.
        const glm::dvec3 a = octaveTimeOffset(seed, 0, 1.0), b = octaveTimeOffset(seed, 1, 1.0);
        const double cosAngle =
            (a.x * b.x + a.y * b.y + a.z * b.z) /
            std::sqrt((a.x * a.x + a.y * a.y + a.z * a.z) * (b.x * b.x + b.y * b.y + b.z * b.z));
        EXPECT_LT(cosAngle, 0.99);
    }
    const glm::dvec3 nan = octaveTimeOffset(3, 2, std::nan(""));
    EXPECT_EQ(nan, glm::dvec3(0.0));
}

TEST(Animation, TimeZeroKeepsTheBits)
{
    // The double reference against the octave loop written out as it was before time existed.
    const FractalParams f = params(5, 0.0);
    for (const glm::dvec3& p : randomPoints(2000, 40.0, 1)) {
        const double n = 5.3;
        double sum = 0, lambda = 1, o = 1;
        for (int i = 0; i < 5; ++i) {
            sum += o * perlin<double>(lambda * p, detail::seedOffset(5, i));
            lambda *= 1.99;
            o *= 0.5;
        }
        sum += o * detail::smoothStep(0.3, 0.7, n - 5) *
               perlin<double>(lambda * p, detail::seedOffset(5, 5));
        ASSERT_TRUE(sameBits(fbmOctaves<double>(p, n, f), sum));
    }
    // The grid kernel: a plan at time 0 has no shifts, so its terms are today's.
    const detail::FractalPlan plan = detail::makeFractalPlan(NoiseType::FBm, 5.3, f);
    for (int i = 0; i < plan.termCount; ++i)
        for (int a = 0; a < 3; ++a) EXPECT_TRUE(sameBits(plan.terms[i].shift[a], 0.0));
}

/// Noise fields of each animated kind at a time.
std::vector<FieldPtr> animatedFields(double time)
{
    NoiseSpec fbm;
    fbm.type = NoiseType::FBm;
    fbm.fractal = params(9, time);
    NoiseSpec turb = fbm;
    turb.type = NoiseType::Turbulence;
    NoiseSpec dbl = fbm;
    WorleyParams worley;
    worley.seed = 9;
    return {noiseField(fbm, 2.0), noiseField(turb, 2.0),
            noiseField(dbl, 2.0, glm::dvec3(0.0), Precision::Double),
            worleyFbmField(worley, params(9, time), 2.0)};
}

TEST(Animation, ContinuousInTime)
{
    const std::vector<glm::dvec3> pts = randomPoints(400, 3.0, 2);
    const std::vector<FieldPtr> base = animatedFields(1.7);
    for (size_t k = 0; k < base.size(); ++k) {
        double previous = 1e300;
        for (double dt : {1e-1, 1e-2, 1e-3, 1e-4, 1e-6}) {
            const FieldPtr moved = animatedFields(1.7 + dt)[k];
            double maxDiff = 0;
            for (const auto& p : pts) {
                maxDiff = std::max(maxDiff, std::fabs(moved->evaluate(p, 1.0 / 256) -
                                                      base[k]->evaluate(p, 1.0 / 256)));
            }
            SCOPED_TRACE(testing::Message() << "field " << k << ", dt " << dt);
            EXPECT_LE(maxDiff, previous + 1e-6);
            // Lipschitz in time: |Δv| ≤ C·Δt (+ float rounding for the float kernel).
            EXPECT_LT(maxDiff, 40.0 * dt + 2e-6);
            previous = maxDiff;
        }
    }
}

TEST(Animation, FramesDifferButStayCorrelated)
{
    const std::vector<glm::dvec3> pts = randomPoints(4000, 2.0, 3);
    const double t0 = 10.0, t1 = 10.0 + 1.0 / 24;
    const std::vector<FieldPtr> f0 = animatedFields(t0), f1 = animatedFields(t1);
    for (size_t k = 0; k < f0.size(); ++k) {
        SCOPED_TRACE(testing::Message() << "field " << k);
        std::vector<double> a, b;
        double maxDiff = 0;
        for (const auto& p : pts) {
            a.push_back(f0[k]->evaluate(p, 1.0 / 256));
            b.push_back(f1[k]->evaluate(p, 1.0 / 256));
            maxDiff = std::max(maxDiff, std::fabs(a.back() - b.back()));
        }
        EXPECT_GT(maxDiff, 1e-3) << "consecutive frames at zero wind differ";
        EXPECT_GT(pearson(a, b), 0.95) << "and are strongly correlated";
    }
}

/// Smallest mean squared difference between g(p) and f(p − s) over shifts s near guess (a
/// coarse-to-fine search), relative to the variance of g.
template <typename F, typename G>
double bestShiftResidual(F&& f, G&& g, const std::vector<glm::dvec3>& pts, glm::dvec3 guess,
                         double radius)
{
    std::vector<double> gv;
    double mean = 0;
    for (const auto& p : pts) gv.push_back(g(p)), mean += gv.back();
    mean /= double(pts.size());
    double var = 0;
    for (double v : gv) var += (v - mean) * (v - mean);
    var /= double(pts.size());
    const auto residual = [&](const glm::dvec3& s) {
        double e = 0;
        for (size_t i = 0; i < pts.size(); ++i) {
            const double d = gv[i] - f(pts[i] - s);
            e += d * d;
        }
        return e / double(pts.size());
    };
    double best = residual(guess);
    for (int level = 0; level < 4; ++level, radius *= 0.3) {
        glm::dvec3 centre = guess;
        for (int i = -3; i <= 3; ++i)
            for (int j = -3; j <= 3; ++j)
                for (int k = -3; k <= 3; ++k) {
                    const glm::dvec3 s = centre + radius / 3.0 * glm::dvec3(i, j, k);
                    const double e = residual(s);
                    if (e < best) best = e, guess = s;
                }
    }
    return best / var;
}

TEST(Animation, NotARigidTranslation)
{
    const std::vector<glm::dvec3> pts = randomPoints(1500, 1.0, 4);
    const FractalParams f0 = params(9, 0.0), f1 = params(9, 2.0);
    const double n = 6;
    const auto frame0 = [&](const glm::dvec3& p) { return fbmOctaves<double>(p, n, f0); };
    const auto frame1 = [&](const glm::dvec3& p) { return fbmOctaves<double>(p, n, f1); };
    // The dominant octave's drift is the natural guess for the best shift (p + o ⇒ shift −o).
    const glm::dvec3 guess = -octaveTimeOffset(9, 0, 2.0);
    const double animated = bestShiftResidual(frame0, frame1, pts, guess, 0.2);
    // Control: a rigid scroll by the same amount is found with (almost) no residual.
    const auto scrolled = [&](const glm::dvec3& p) { return frame0(p - guess); };
    const double rigid = bestShiftResidual(frame0, scrolled, pts, guess + glm::dvec3(0.03), 0.2);
    EXPECT_LT(rigid, 1e-3);
    EXPECT_GT(animated, 0.02) << "no shift maps one frame onto the next";
    std::printf("best-shift residual / variance after 2 s: animated %.4f, rigid scroll %.2e\n",
                animated, rigid);
}

TEST(Animation, LeafKernelsMatchThePointPathOnEveryIsa)
{
    const KernelIsa saved = detail::activeKernelIsa();
    std::vector<double> reference;
    for (KernelIsa isa : {KernelIsa::Scalar, KernelIsa::Sse2, KernelIsa::Avx2, KernelIsa::Avx512}) {
        if (!detail::kernelIsaSupported(isa)) continue;
        detail::setKernelIsa(isa);
        SCOPED_TRACE(detail::kernelIsaName(isa));
        for (NoiseType type : {NoiseType::FBm, NoiseType::Turbulence}) {
            NoiseSpec spec;
            spec.type = type;
            spec.fractal = params(11, 3.25);
            const FieldPtr field = noiseField(spec, 3.0);
            for (int leafIndex = 0; leafIndex < 6; ++leafIndex) {
                LeafPoints leaf;
                leaf.origin = glm::dvec3(0.37 * leafIndex - 1, 0.11 * leafIndex, -0.5 * leafIndex);
                leaf.voxelSize = leafIndex < 3 ? 1.0 / 200 : 0.3;  // the fast path and the fallback
                double out[kLeafVoxels];
                field->evaluateLeaf(leaf, out);
                for (int v = 0; v < kLeafVoxels; ++v) {
                    ASSERT_TRUE(sameBits(out[v], field->evaluate(leaf.point(v), leaf.voxelSize)));
                }
                if (isa == KernelIsa::Scalar) {
                    reference.insert(reference.end(), out, out + kLeafVoxels);
                } else {
                    const size_t offset =
                        (size_t(type == NoiseType::Turbulence) * 6 + size_t(leafIndex)) *
                        kLeafVoxels;
                    for (int v = 0; v < kLeafVoxels; ++v)
                        ASSERT_TRUE(sameBits(out[v], reference[offset + v]));
                }
            }
        }
    }
    detail::setKernelIsa(saved);
}

}  // namespace
