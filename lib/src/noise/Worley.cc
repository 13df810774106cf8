#include "vdbnoise/noise/Worley.h"

#include "vdbnoise/Errors.h"

#include "kernels/WorleyKeys.h"
#include "noise/NameTable.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace vdbnoise {

namespace {

using detail::distanceFromKey;
using detail::distanceKey;

constexpr detail::NamedValue<WorleyFeature> kFeatureNames[] = {
    {WorleyFeature::F1, "F1"}, {WorleyFeature::F2, "F2"},           {WorleyFeature::F3, "F3"},
    {WorleyFeature::F4, "F4"}, {WorleyFeature::F2MinusF1, "F2-F1"},
};

constexpr detail::NamedValue<WorleyMetric> kMetricNames[] = {
    {WorleyMetric::Euclidean, "euclidean"},
    {WorleyMetric::Manhattan, "manhattan"},
    {WorleyMetric::Chebyshev, "chebyshev"},
};

void validateDensity(double density)
{
    if (!(density >= kWorleyMinDensity && density <= kWorleyMaxDensity)) {
        std::ostringstream msg;
        msg << "Worley density must be in [" << kWorleyMinDensity << ", " << kWorleyMaxDensity
            << "] points per unit cube, got " << density;
        throw ValueError(msg.str());
    }
}

void validateOrder(int k)
{
    if (k < 1 || k > kWorleyMaxOrder) {
        throw ValueError("Worley order k must be in [1, " + std::to_string(kWorleyMaxOrder) +
                         "], got " + std::to_string(k));
    }
}

// The k smallest keys seen so far, ascending, and the cube of the smallest.
class NearestKeys {
public:
    explicit NearestKeys(int k) : mK(k) {}

    // The k-th smallest key, +inf while fewer than k points have been seen.
    double bound() const
    {
        return mCount < mK ? std::numeric_limits<double>::infinity() : mKey[mK - 1];
    }

    // Inserts a key below bound(); a tie keeps the earlier point first.
    void insert(double key, const glm::i64vec3& cube)
    {
        int i = mCount < mK ? mCount++ : mK - 1;
        for (; i > 0 && mKey[i - 1] > key; --i) mKey[i] = mKey[i - 1];
        mKey[i] = key;
        if (i == 0) mNearestCube = cube;
    }

    double key(int i) const { return mKey[i]; }
    const glm::i64vec3& nearestCube() const { return mNearestCube; }

private:
    int mK;
    int mCount = 0;
    double mKey[kWorleyMaxOrder] = {};
    glm::i64vec3 mNearestCube{0};
};

// One axis of a cube at integer offset d from the query's cube, for query fraction f:
// base = d − f, the displacement to the cube's low face, and gap, the least |displacement| of any
// point of the cube on this axis, both exactly as the point loop rounds them.
struct AxisOffset {
    double base;
    double gap;
};

inline AxisOffset axisOffset(int64_t d, double f)
{
    const double base = double(d) - f;
    return {base, d > 0 ? base : d < 0 ? -(base + 1.0) : 0.0};
}

// The j-th offset of a ring's axis walk 0, n, −n, 2n, −2n, ... where n (±1) points to the
// query's nearer face: cubes are met roughly nearest first, so the bound tightens early.
inline int64_t walkOffset(int j, int64_t near)
{
    const int64_t m = (j + 1) / 2;
    return (j & 1) ? near * m : -near * m;
}

// Exact k-nearest search (Worley 1996's cube-by-cube search, with an exact stopping rule instead
// of a fixed 27-cube neighbourhood, which misses points at low density).
//
// Shells: ring r holds the cubes whose offset d from the query's cube has max |d_a| = r.
//
// Why it is exact. A feature point at offset o ∈ [0, 1)³ of the cube at offset d has displacement
// v_a = fl(fl(d_a − f_a) + o_a) from the query (fraction f). For d_a ≥ 1, v_a ≥ fl(d_a − f_a);
// for d_a ≤ −1, v_a ≤ fl(fl(d_a − f_a) + 1) ≤ 0; by the monotonicity of rounding. So |v_a| is at
// least the cube's gap g_a from axisOffset, and since every key is non-decreasing in each
// |component|, key(g) ≤ key(v) for every point of the cube, as computed.
//  (1) A cube with key(g) ≥ the current k-th smallest key holds no point strictly closer, so
//      skipping it leaves the k smallest keys unchanged; the same holds for a slab of cubes with
//      one or two offsets fixed, whose key(g_x, 0, 0) or key(g_x, g_y, 0) bounds all its cubes.
//  (2) A cube of ring r ≥ 1 has an axis with d_a = ±r, so its key is at least key(L_r) on that
//      axis alone, L_r = min over axes of min(fl(r − f_a), −fl(fl(−r − f_a) + 1)), i.e.
//      (r − 1) + the distance to the nearest face of the query's cube, valid for all three
//      metrics because each is ≥ max |v_a|. L_r is non-decreasing in r, so once key(L_r) ≥ the
//      k-th smallest key, no cube of ring r or beyond can change the result and the search stops.
// Hence the result is exactly the k smallest keys over all feature points of space, the same
// bits as a brute force that rounds v the same way. Visiting order changes only which of two
// exactly tied points counts as nearest.
//
// Termination: ring r has only finitely many cubes; the search stops once k points lie within
// L_r, which happens with probability 1, and a limit of kWorleyMaxRing guards the loop.
template <WorleyMetric M>
WorleyResult searchNearest(const glm::i64vec3& cube, const glm::dvec3& f, int k,
                           const WorleyPointProcess& process)
{
    NearestKeys best(k);
    const int64_t near[3] = {f.x < 0.5 ? -1 : 1, f.y < 0.5 ? -1 : 1, f.z < 0.5 ? -1 : 1};

    // Visits one cube, its hash hxy · (z): prune by its gap (1), else test its points.
    const auto visitCube = [&](uint64_t hxy, int64_t dx, int64_t dy, int64_t dz,
                               const AxisOffset& ox, const AxisOffset& oy, const AxisOffset& oz) {
        if (!(distanceKey<M>(ox.gap, oy.gap, oz.gap) < best.bound())) return;
        const glm::i64vec3 c(cube.x + dx, cube.y + dy, cube.z + dz);
        const uint64_t hash = detail::worleyHashStep(hxy, c.z);
        process.forEachOffsetOfHash(hash, [&](const glm::dvec3& o) {
            const double key = distanceKey<M>(ox.base + o.x, oy.base + o.y, oz.base + o.z);
            if (key < best.bound()) best.insert(key, c);
        });
    };

    for (int r = 0;; ++r) {
        // Stopping rule (2).
        if (r > 0) {
            const double rr = double(r);
            double ringGap = std::numeric_limits<double>::infinity();
            for (int a = 0; a < 3; ++a) {
                ringGap = std::min(ringGap, rr - f[a]);
                ringGap = std::min(ringGap, -((-rr - f[a]) + 1.0));
            }
            if (!(distanceKey<M>(ringGap, 0.0, 0.0) < best.bound())) break;
        }
        if (r > kWorleyMaxRing) {
            throw std::runtime_error("Worley search found fewer than " + std::to_string(k) +
                                     " feature points within " + std::to_string(kWorleyMaxRing) +
                                     " rings of cubes");
        }

        // The cubes of ring r: the two x faces whole; between them the y faces whole and, in the
        // remaining rows, only the two z faces.
        const int span = 2 * r + 1;
        for (int jx = 0; jx < span; ++jx) {
            const int64_t dx = walkOffset(jx, near[0]);
            const AxisOffset ox = axisOffset(dx, f.x);
            if (!(distanceKey<M>(ox.gap, 0.0, 0.0) < best.bound())) continue;
            const bool xFace = dx == r || dx == -r;
            const uint64_t hx = detail::worleyHashStep(process.seedKey(), cube.x + dx);
            for (int jy = 0; jy < span; ++jy) {
                const int64_t dy = walkOffset(jy, near[1]);
                const AxisOffset oy = axisOffset(dy, f.y);
                if (!(distanceKey<M>(ox.gap, oy.gap, 0.0) < best.bound())) continue;
                const uint64_t hxy = detail::worleyHashStep(hx, cube.y + dy);
                if (xFace || dy == r || dy == -r) {
                    for (int jz = 0; jz < span; ++jz) {
                        const int64_t dz = walkOffset(jz, near[2]);
                        visitCube(hxy, dx, dy, dz, ox, oy, axisOffset(dz, f.z));
                    }
                } else {
                    const int64_t dz = near[2] * r;
                    visitCube(hxy, dx, dy, dz, ox, oy, axisOffset(dz, f.z));
                    visitCube(hxy, dx, dy, -dz, ox, oy, axisOffset(-dz, f.z));
                }
            }
        }
    }

    WorleyResult result;
    result.count = k;
    for (int i = 0; i < k; ++i) result.distance[i] = distanceFromKey<M>(best.key(i));
    result.nearestCube = best.nearestCube();
    return result;
}

WorleyResult searchNearest(const glm::i64vec3& cube, const glm::dvec3& frac, int k,
                           WorleyMetric metric, const WorleyPointProcess& process)
{
    switch (metric) {
        case WorleyMetric::Manhattan:
            return searchNearest<WorleyMetric::Manhattan>(cube, frac, k, process);
        case WorleyMetric::Chebyshev:
            return searchNearest<WorleyMetric::Chebyshev>(cube, frac, k, process);
        case WorleyMetric::Euclidean: break;
    }
    return searchNearest<WorleyMetric::Euclidean>(cube, frac, k, process);
}

}  // namespace

namespace detail {

double expNegative(double x)
{
    // e^−x = (e^−y)^256, y = x/256 ≤ 1/4: Horner's form of the Taylor series to y¹⁶/16!
    // (remainder below 10⁻²⁴), then eight squarings, each at most doubling the relative error
    // (measured against libm over [0, 64]: below 10⁻¹³).
    const double y = x * (1.0 / 256.0);
    double s = 1.0;
    for (int n = 16; n >= 1; --n) s = 1.0 - y * kReciprocals.value[n] * s;
    for (int i = 0; i < 8; ++i) s *= s;
    return s;
}

}  // namespace detail

void validate(const WorleyParams& params)
{
    validateDensity(params.density);
    const int metric = static_cast<int>(params.metric);
    if (metric < 0 || metric > static_cast<int>(WorleyMetric::Chebyshev)) {
        throw ValueError("Worley metric has no such value: " + std::to_string(metric));
    }
    const int feature = static_cast<int>(params.feature);
    if (feature < 0 || feature > static_cast<int>(WorleyFeature::F2MinusF1)) {
        throw ValueError("Worley feature has no such value: " + std::to_string(feature));
    }
}

int worleyOrder(WorleyFeature feature)
{
    switch (feature) {
        case WorleyFeature::F1: return 1;
        case WorleyFeature::F2: return 2;
        case WorleyFeature::F3: return 3;
        case WorleyFeature::F4: return 4;
        case WorleyFeature::F2MinusF1: return 2;
    }
    throw ValueError("Worley feature has no such value: " +
                     std::to_string(static_cast<int>(feature)));
}

const char* worleyFeatureName(WorleyFeature feature)
{
    return detail::nameOf(kFeatureNames, feature);
}

WorleyFeature parseWorleyFeature(const std::string& name)
{
    return detail::valueNamed(kFeatureNames, name, "Worley feature", /*ignoreCase=*/true);
}

const char* worleyMetricName(WorleyMetric metric)
{
    return detail::nameOf(kMetricNames, metric);
}

WorleyMetric parseWorleyMetric(const std::string& name)
{
    return detail::valueNamed(kMetricNames, name, "Worley metric", /*ignoreCase=*/true);
}

WorleyPointProcess::WorleyPointProcess(double density, uint32_t seed)
    : mDensity(density), mExpMinusDensity(0.0), mSeedKey(detail::worleySeedKey(seed)), mSeed(seed)
{
    validateDensity(density);
    mExpMinusDensity = detail::expNegative(density);
}

std::vector<glm::dvec3> worleyFeaturePoints(const glm::i64vec3& cube, double density, uint32_t seed)
{
    const WorleyPointProcess process(density, seed);
    const glm::dvec3 corner(double(cube.x), double(cube.y), double(cube.z));
    std::vector<glm::dvec3> points;
    process.forEachOffset(cube, [&](const glm::dvec3& o) { points.push_back(corner + o); });
    return points;
}

bool splitWorleyPoint(const glm::dvec3& p, glm::i64vec3& cube, glm::dvec3& frac)
{
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(p[a])) {
            cube = glm::i64vec3(0);
            frac = glm::dvec3(0.0);
            return false;
        }
    }
    for (int a = 0; a < 3; ++a) {
        const double x = std::clamp(p[a], -kWorleyCoordinateLimit, kWorleyCoordinateLimit);
        const double fl = std::floor(x);
        frac[a] = x - fl;  // in [0, 1]; rounds to 1 only for tiny negative x
        cube[a] = static_cast<int64_t>(fl);
    }
    return true;
}

WorleyResult worleyNearest(const glm::i64vec3& cube, const glm::dvec3& frac, int k,
                           WorleyMetric metric, const WorleyPointProcess& process)
{
    validateOrder(k);
    for (int a = 0; a < 3; ++a) {
        if (!(frac[a] >= 0.0 && frac[a] <= 1.0)) {
            std::ostringstream msg;
            msg << "Worley query fraction must be in [0, 1], got " << frac[a] << " on axis "
                << "xyz"[a];
            throw ValueError(msg.str());
        }
        if (!(std::fabs(double(cube[a])) <= kWorleyCoordinateLimit)) {
            throw ValueError("Worley query cube index beyond ±9e18: " + std::to_string(cube[a]));
        }
    }
    return searchNearest(cube, frac, k, metric, process);
}

WorleyResult worleyNearest(const glm::dvec3& p, int k, WorleyMetric metric,
                           const WorleyPointProcess& process)
{
    validateOrder(k);
    glm::i64vec3 cube;
    glm::dvec3 frac;
    if (!splitWorleyPoint(p, cube, frac)) {
        WorleyResult zero;
        zero.count = k;
        return zero;
    }
    return searchNearest(cube, frac, k, metric, process);
}

WorleyResult worleyNearest(const glm::dvec3& p, int k, const WorleyParams& params)
{
    validate(params);
    return worleyNearest(p, k, params.metric, WorleyPointProcess(params.density, params.seed));
}

double worleyFeatureValue(const WorleyResult& result, WorleyFeature feature)
{
    const int k = worleyOrder(feature);
    if (result.count < k) {
        throw ValueError(std::string("Worley feature ") + worleyFeatureName(feature) + " needs " +
                         std::to_string(k) + " distances, the result has " +
                         std::to_string(result.count));
    }
    if (feature == WorleyFeature::F2MinusF1) return result.distance[1] - result.distance[0];
    return result.distance[k - 1];
}

double worley(const glm::dvec3& p, const WorleyParams& params)
{
    validate(params);
    const WorleyPointProcess process(params.density, params.seed);
    const WorleyResult result =
        worleyNearest(p, worleyOrder(params.feature), params.metric, process);
    return worleyFeatureValue(result, params.feature);
}

}  // namespace vdbnoise
