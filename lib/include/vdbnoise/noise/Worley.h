#pragma once

/// @file Worley.h
/// @brief Worley's cellular noise (Worley 1996, "A Cellular Texture Basis Function"): the
///        distances F1–F4 and F2−F1 to the nearest feature points of a Poisson point process of
///        any density, under the Euclidean, Manhattan and Chebyshev metrics, found by an exact
///        search; and the feature points of any cube, for brute-force checks and scattering.
///
/// Space is cut into unit cubes with 64-bit integer indices. A hash of (cube index, seed) seeds a
/// SplitMix64 generator; the cube holds a Poisson(density) number of points (inverse CDF), each
/// uniform in the cube (53 random bits per coordinate). Only integer hashing and IEEE + − × ÷
/// enter the process (no libm, no std:: distributions), so every machine and build generates the
/// same points. A query point is split into cube index and fraction before any distance is
/// computed, so F1 at 10¹² + 0.3 is as accurate as at 0.3. See docs/NOISE.md, Worley.
///
/// @code
/// vdbnoise::WorleyParams params;                    // density 1, Euclidean, F1, seed 0
/// params.feature = vdbnoise::WorleyFeature::F2MinusF1;
/// const glm::dvec3 p(0.3, 1.7, -2.2);
/// double v = vdbnoise::worley(p, params);           // F2 − F1 at p
/// vdbnoise::WorleyResult r = vdbnoise::worleyNearest(p, 2, params);
/// // v == r.distance[1] − r.distance[0]; r.nearestCube is the cell id of the nearest point.
/// std::vector<glm::dvec3> pts = vdbnoise::worleyFeaturePoints(r.nearestCube, 1.0, 0);
/// @endcode

#include "vdbnoise/detail/Hash.h"

#include <glm/ext/vector_int3_sized.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vdbnoise {

/// How the distance from a query point to a feature point is measured.
enum class WorleyMetric {
    Euclidean,  ///< √(Δx² + Δy² + Δz²)
    Manhattan,  ///< |Δx| + |Δy| + |Δz|
    Chebyshev,  ///< max(|Δx|, |Δy|, |Δz|)
};

/// Which function of the nearest distances a Worley noise returns.
enum class WorleyFeature {
    F1,         ///< distance to the nearest feature point
    F2,         ///< distance to the second nearest
    F3,         ///< distance to the third nearest
    F4,         ///< distance to the fourth nearest
    F2MinusF1,  ///< F2 − F1 (zero on cell borders)
};

/// Smallest density (feature points per unit cube) a Worley noise accepts.
inline constexpr double kWorleyMinDensity = 0.01;

/// Largest density (feature points per unit cube) a Worley noise accepts.
inline constexpr double kWorleyMaxDensity = 64.0;

/// Most nearest distances a search returns (F1..F4).
inline constexpr int kWorleyMaxOrder = 4;

/// Chebyshev ring around the query's cube past which a search gives up and throws: reaching it
/// needs fewer than 4 points within distance 999, a chance below 10^-(10^6) at density 0.01.
inline constexpr int kWorleyMaxRing = 1000;

/// Coordinates are clamped to ±kWorleyCoordinateLimit before they are split into cube index and
/// fraction, so that every cube index and its search neighbourhood fit in int64.
inline constexpr double kWorleyCoordinateLimit = 9.0e18;

/// Parameters of a Worley noise.
struct WorleyParams {
    /// Mean number of feature points per unit cube, in [0.01, 64].
    double density = 1.0;
    /// Distance metric.
    WorleyMetric metric = WorleyMetric::Euclidean;
    /// Which distance (or difference) the noise returns.
    WorleyFeature feature = WorleyFeature::F1;
    /// Seed of the point process: each seed gives an independent set of points.
    uint32_t seed = 0;
};

/// Checks params; throws ValueError naming the bad value (density outside [0.01, 64] or NaN, an
/// enum value out of range).
void validate(const WorleyParams& params);

/// How many nearest distances feature needs: F1 → 1, F2 → 2, F3 → 3, F4 → 4, F2−F1 → 2.
int worleyOrder(WorleyFeature feature);

/// The feature's name on the command line: "F1", "F2", "F3", "F4" or "F2-F1".
const char* worleyFeatureName(WorleyFeature feature);

/// Parses a name from worleyFeatureName (case-insensitive); throws ValueError listing the valid
/// names otherwise.
WorleyFeature parseWorleyFeature(const std::string& name);

/// The metric's name on the command line: "euclidean", "manhattan" or "chebyshev".
const char* worleyMetricName(WorleyMetric metric);

/// Parses a name from worleyMetricName (case-insensitive); throws ValueError listing the valid
/// names otherwise.
WorleyMetric parseWorleyMetric(const std::string& name);

namespace detail {

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit generator whose every output is mix64 of a
/// Weyl sequence, so a cube's hash is all the state it needs.
class SplitMix64 {
public:
    /// A generator whose first output is mix64(state).
    explicit SplitMix64(uint64_t state) : mState(state) {}

    /// The next 64 random bits.
    uint64_t next();

private:
    uint64_t mState;
};

/// The reciprocals 1/n for n in [1, 256), rounded once (at compile time, as IEEE division would).
struct ReciprocalTable {
    double value[256];
    constexpr ReciprocalTable() : value()
    {
        for (int n = 1; n < 256; ++n) value[n] = 1.0 / n;
    }
};

/// 1/n for the Poisson and exponential series (a multiplication is cheaper than a division).
inline constexpr ReciprocalTable kReciprocals{};

/// A double uniform in [0, 1 − 2⁻⁵³] from the top 53 bits of r (exact: k · 2⁻⁵³).
inline double uniform53(uint64_t r)
{
    return double(r >> 11) * 0x1.0p-53;
}

/// The start of every cube hash of a seed (salted, so apart from Perlin's seed hashes).
inline uint64_t worleySeedKey(uint32_t seed)
{
    return mix64(0x5A17C0DE3E11F00Dull ^ seed);
}

/// One step of a cube hash: folds one axis index into h. A search hashes x once per slab and y
/// once per row of cubes, so a cube costs one step.
inline uint64_t worleyHashStep(uint64_t h, int64_t index)
{
    return mix64(h ^ uint64_t(index));
}

/// Hash of a cube's index and a seed: the state of the cube's generator, x then y then z folded
/// into the seed's key.
inline uint64_t worleyCubeHash(const glm::i64vec3& cube, uint32_t seed)
{
    return worleyHashStep(worleyHashStep(worleyHashStep(worleySeedKey(seed), cube.x), cube.y),
                          cube.z);
}

/// e^−x for x in [0, 64] with + − × ÷ only (Taylor series of e^−x/256, then eight squarings),
/// so that the Poisson thresholds are the same bits on every IEEE-754 machine; relative error
/// below 10⁻¹³.
double expNegative(double x);

}  // namespace detail

/// The Poisson point process of one density and seed: enumerates the feature points of any cube
/// without allocating. Holds e^−density, computed once; cheap to copy.
class WorleyPointProcess {
public:
    /// The process with density points per unit cube and a seed; throws ValueError when the
    /// density is outside [0.01, 64] or NaN.
    WorleyPointProcess(double density, uint32_t seed);

    /// Mean number of feature points per unit cube.
    double density() const { return mDensity; }

    /// Seed of the process.
    uint32_t seed() const { return mSeed; }

    /// Number of feature points in a cube.
    int pointCount(const glm::i64vec3& cube) const;

    /// Calls visit(const glm::dvec3& offset) for each feature point of a cube, offset in
    /// [0, 1 − 2⁻⁵³]³ from the cube's minimum corner, in generation order; returns the count.
    template <typename Visitor>
    int forEachOffset(const glm::i64vec3& cube, Visitor&& visit) const;

    /// forEachOffset for a cube given by its hash detail::worleyCubeHash(cube, seed()), for
    /// callers that build the hash axis by axis from seedKey().
    template <typename Visitor>
    int forEachOffsetOfHash(uint64_t cubeHash, Visitor&& visit) const;

    /// detail::worleySeedKey(seed()), the start of every cube hash.
    uint64_t seedKey() const { return mSeedKey; }

private:
    /// Poisson(density) by inverse CDF from one uniform of rng.
    int drawCount(detail::SplitMix64& rng) const;

    double mDensity;
    double mExpMinusDensity;
    uint64_t mSeedKey;
    uint32_t mSeed;
};

/// The feature points of a cube in noise space: cube + offset, each sum rounded to double (exact
/// for cube indices 0 and −1; use WorleyPointProcess::forEachOffset for exact offsets anywhere).
/// Throws ValueError for a density outside [0.01, 64].
std::vector<glm::dvec3> worleyFeaturePoints(const glm::i64vec3& cube, double density,
                                            uint32_t seed);

/// Result of a nearest-feature-point search.
struct WorleyResult {
    /// The count smallest distances in ascending order (F1, F2, ...); entries past count are 0.
    double distance[kWorleyMaxOrder] = {0.0, 0.0, 0.0, 0.0};
    /// Index of the cube holding the nearest feature point (the cell id).
    glm::i64vec3 nearestCube{0};
    /// Number of distances searched for (k).
    int count = 0;
};

/// Splits p into cube index floor(p) and fraction p − floor(p) in [0, 1]³, after clamping each
/// coordinate to ±kWorleyCoordinateLimit; returns false (and zeros) when p is not finite.
bool splitWorleyPoint(const glm::dvec3& p, glm::i64vec3& cube, glm::dvec3& frac);

/// The k nearest feature points (k in [1, 4]) of process to the point cube + frac, frac in
/// [0, 1]³, under metric: an exact search whose distances are computed from frac and integer
/// cube differences only. Throws ValueError for a bad k or frac.
WorleyResult worleyNearest(const glm::i64vec3& cube, const glm::dvec3& frac, int k,
                           WorleyMetric metric, const WorleyPointProcess& process);

/// The k nearest feature points (k in [1, 4]) of process to p in noise space; a non-finite p
/// gives distances 0 and cube 0.
WorleyResult worleyNearest(const glm::dvec3& p, int k, WorleyMetric metric,
                           const WorleyPointProcess& process);

/// The k nearest feature points (k in [1, 4]) to p for params' density, seed and metric
/// (params.feature is ignored); throws ValueError for bad params or k.
WorleyResult worleyNearest(const glm::dvec3& p, int k, const WorleyParams& params);

/// The value of feature from a search with at least worleyOrder(feature) distances.
double worleyFeatureValue(const WorleyResult& result, WorleyFeature feature);

/// Worley noise at p: params.feature of the nearest distances (0 for non-finite p, never NaN).
/// Throws ValueError for bad params.
double worley(const glm::dvec3& p, const WorleyParams& params);

// ------------------------------------------------------------------------------------------------
// Definitions of the inline parts.

namespace detail {

inline uint64_t SplitMix64::next()
{
    // mix64 adds the Weyl increment first, so this is SplitMix64's output for the next state.
    const uint64_t r = mix64(mState);
    mState += 0x9E3779B97F4A7C15ull;
    return r;
}

}  // namespace detail

inline int WorleyPointProcess::drawCount(detail::SplitMix64& rng) const
{
    // Inverse CDF: the smallest n with u < P(N ≤ n), the terms by e^−λ·λⁿ/n!. Once a term no
    // longer changes the sum, the remaining tail is below the sum's rounding and the walk stops.
    const double u = detail::uniform53(rng.next());
    double term = mExpMinusDensity;
    double cdf = term;
    int n = 0;
    while (u >= cdf) {
        ++n;
        term *= mDensity * (n < 256 ? detail::kReciprocals.value[n] : 1.0 / n);
        const double next = cdf + term;
        if (next == cdf) break;
        cdf = next;
    }
    return n;
}

inline int WorleyPointProcess::pointCount(const glm::i64vec3& cube) const
{
    detail::SplitMix64 rng(detail::worleyCubeHash(cube, mSeed));
    return drawCount(rng);
}

template <typename Visitor>
inline int WorleyPointProcess::forEachOffset(const glm::i64vec3& cube, Visitor&& visit) const
{
    return forEachOffsetOfHash(detail::worleyCubeHash(cube, mSeed), visit);
}

template <typename Visitor>
inline int WorleyPointProcess::forEachOffsetOfHash(uint64_t cubeHash, Visitor&& visit) const
{
    detail::SplitMix64 rng(cubeHash);
    const int n = drawCount(rng);
    for (int i = 0; i < n; ++i) {
        const double x = detail::uniform53(rng.next());
        const double y = detail::uniform53(rng.next());
        const double z = detail::uniform53(rng.next());
        visit(glm::dvec3(x, y, z));
    }
    return n;
}

}  // namespace vdbnoise
