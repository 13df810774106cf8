// The cumulus recipe: shape distance − billows − large-scale warp → sharp boundary → erosion.
//
// After Schneider & Vos, "The Real-Time Volumetric Cloudscapes of Horizon Zero Dawn" (SIGGRAPH
// 2015): inverted Worley F1 FBm gives the round, cauliflower billows and a high-frequency Worley
// detail erodes the edges (wispy at the base, billowy at the top). Instead of remapping a fog of
// noise by coverage, the billows displace a signed distance, and density rises over a thin
// boundary to a saturated interior: a cumulus is optically thick with a sharp edge, not a fog
// ball. Every step keeps exact or conservative bounds, so empty sky is skipped and the
// saturated interior becomes tiles.

#include "scene/CloudRecipe.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Noise.h"

#include <algorithm>
#include <cmath>

namespace vdbnoise::recipe {

namespace {

/// Signed distance to an axis-aligned box, conservative outside (max over the axes of the
/// distance to each slab: never more than the true distance, equal to it on the faces).
FieldPtr boxDistanceField(const glm::dvec3& lo, const glm::dvec3& hi)
{
    FieldPtr d;
    for (int a = 0; a < 3; ++a) {
        const double c = 0.5 * (lo[a] + hi[a]), h = 0.5 * (hi[a] - lo[a]);
        const FieldPtr axis = coordinateField(a);
        const FieldPtr slab =
            affineField(maxField(affineField(axis, 1.0, -c), affineField(axis, -1.0, c)), 1.0, -h);
        d = d ? maxField(d, slab) : slab;
    }
    return d;
}

/// The noise-space offset of a noise at `frequency` whose domain is shifted by c.noiseShift (the
/// offset itself, bit for bit, when there is no shift).
glm::dvec3 shiftedOffset(const Cumulus& c, const glm::dvec3& offset, double frequency)
{
    if (c.noiseShift == glm::dvec3(0.0)) return offset;
    return offset - frequency * c.noiseShift;
}

/// |FBm| ≤ this times the warp's octave weights (fractalWeightSum; Perlin's bound 1.04 with room).
constexpr double kWarpBound = 1.05;

}  // namespace

CumulusReach cumulusReach(const Cumulus& c)
{
    // Billows add billow·(0.35 − B)·weight with B ∈ [0, 1] and weight ∈ [0, 1]; the warp adds
    // warp·FBm.
    const double warp = c.warp * kWarpBound *
                        fractalWeightSum(double(c.warpFractal.maxOctaves), c.warpFractal.omega);
    return {0.65 * c.billow + warp, 0.35 * c.billow + warp + c.edge};
}

ShapeDistance cumulusShape(double scale)
{
    // A tower over a ring of side puffs on a common base (unit cube; x, y across, z up).
    struct Puff {
        double x, y, z, r;
    };
    static constexpr Puff kPuffs[] = {{0.50, 0.50, 0.47, 0.25}, {0.28, 0.46, 0.38, 0.18},
                                      {0.73, 0.55, 0.39, 0.19}, {0.43, 0.70, 0.44, 0.17},
                                      {0.60, 0.31, 0.42, 0.16}, {0.54, 0.50, 0.66, 0.16},
                                      {0.36, 0.36, 0.36, 0.15}, {0.66, 0.70, 0.37, 0.14}};
    FieldPtr d;
    double top = 0;
    for (const Puff& p : kPuffs) {
        const FieldPtr s = sphereDistanceField(glm::dvec3(p.x, p.y, p.z), p.r * scale);
        d = d ? minField(d, s) : s;
        top = std::max(top, p.z + p.r * scale);
    }
    return {d, 0.25, std::min(top, 0.98)};
}

ShapeDistance sphereShape(double scale)
{
    const double r = 0.34 * scale;
    return {sphereDistanceField(glm::dvec3(0.5), r), 0.5 - 0.7 * r, 0.5 + r};
}

ShapeDistance boxShape(double scale)
{
    const glm::dvec3 c(0.5), h = glm::dvec3(0.36, 0.36, 0.24) * scale;
    return {boxDistanceField(c - h, c + h), 0.5 - h.z, 0.5 + h.z};
}

std::vector<Puff> randomCumulusPuffs(uint64_t seed)
{
    // splitmix64: a stream of well-mixed 64-bit values from the seed.
    uint64_t state = seed;
    const auto u = [&state] {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return double((z ^ (z >> 31)) >> 11) * 0x1p-53;  // [0, 1)
    };
    std::vector<Puff> puffs;
    const double cx = 0.47 + 0.06 * u(), cy = 0.47 + 0.06 * u();
    puffs.push_back({glm::dvec3(cx, cy, 0.44 + 0.05 * u()), 0.21 + 0.05 * u()});
    const int sides = 4 + int(4 * u());
    const double phase = 2 * M_PI * u(), step = 2 * M_PI / sides;
    for (int k = 0; k < sides; ++k) {
        const double angle = phase + step * (k + 0.6 * (u() - 0.5));
        const double reach = 0.17 + 0.07 * u();
        puffs.push_back({glm::dvec3(cx + reach * std::cos(angle), cy + reach * std::sin(angle),
                                    0.35 + 0.06 * u()),
                         0.12 + 0.06 * u()});
    }
    if (u() < 0.6) {
        puffs.push_back(
            {glm::dvec3(cx + 0.1 * (u() - 0.5), cy + 0.1 * (u() - 0.5), 0.6 + 0.07 * u()),
             0.11 + 0.05 * u()});
    }
    return puffs;
}

ShapeDistance puffShape(const std::vector<Puff>& puffs, const glm::dvec3& origin, double size)
{
    if (puffs.empty()) throw ValueError("cloud: a shape of no puffs");
    FieldPtr d;
    double top = 0;
    for (const Puff& p : puffs) {
        const FieldPtr s = sphereDistanceField(origin + size * p.centre, size * p.radius);
        d = d ? minField(d, s) : s;
        top = std::max(top, p.centre.z + p.radius);
    }
    return {d, origin.z + size * kPuffBase, origin.z + size * std::min(top, kPuffTop)};
}

Cumulus placeCumulus(const Cumulus& c, const glm::dvec3& origin, double size)
{
    Cumulus p = c;
    p.warpFrequency = c.warpFrequency / size;
    p.billowFrequency = c.billowFrequency / size;
    p.detailFrequency = c.detailFrequency / size;
    p.warp = c.warp * size;
    p.billow = c.billow * size;
    p.edge = c.edge * size;
    p.zBase = origin.z + size * c.zBase;
    p.zTop = origin.z + size * c.zTop;
    // The noise at q in the cube is the noise at origin + size·q here: each noise's domain moves
    // by the origin (and the wind's shift, in these units).
    p.noiseShift = origin + size * c.noiseShift;
    return p;
}

FieldPtr makeCumulusField(const Cumulus& c)
{
    if (!c.shapeDistance) throw ValueError("cloud: missing shape");
    if (!(c.zTop > c.zBase)) throw ValueError("cloud: the shape's top must lie above its base");
    const FieldPtr z = coordinateField(2);
    const double height = c.zTop - c.zBase;

    // 1. Shape: its signed distance (cut flat at the base after the displacements, step 4).
    FieldPtr distance = c.shapeDistance;

    // 2. Billows: inverted Worley F1 FBm at several scales pushes the surface out, weakest on the
    //    base and full up the sides and top. The FBm (in [0, 1]) is centred at 0.35, below its
    //    middle, so billows mostly push out and the valleys between them stay shallow.
    WorleyParams worley;
    worley.seed = c.seed;
    FractalParams billowFractal{c.billowOmega, c.billowOctaves, kGridOctaveBias, c.seed,
                                Compat::Default};
    billowFractal.time = c.time;
    const FieldPtr billows = worleyFbmField(worley, billowFractal, c.billowFrequency,
                                            shiftedOffset(c, glm::dvec3(17.3), c.billowFrequency));
    const FieldPtr h01 = clampField(affineField(z, 1.0 / height, -c.zBase / height), 0.0, 1.0);
    const double rise = std::max(c.billowRise, 1e-6);
    const FieldPtr billowWeight =
        clampField(affineField(h01, (1.0 - c.billowRise) / rise, c.billowRise), 0.0, 1.0);
    distance = addField(distance,
                        mulField(affineField(billows, -c.billow, 0.35 * c.billow), billowWeight));

    // 3. Large-scale irregularity: a low-frequency FBm displacement.
    NoiseSpec warp;
    warp.type = NoiseType::FBm;
    warp.fractal = c.warpFractal;
    warp.fractal.seed = c.seed;
    warp.fractal.time = c.time;
    const FieldPtr warpNoise =
        noiseField(warp, c.warpFrequency, shiftedOffset(c, glm::dvec3(0.0), c.warpFrequency));
    distance = addField(distance, affineField(warpNoise, c.warp, 0.0));

    // 4. A flat base, and a sharp boundary: density rises from 0 at the surface to 1 at `edge`
    //    inside.
    distance = maxField(distance, affineField(z, -1.0, c.zBase));
    const FieldPtr inside = clampField(affineField(distance, -1.0 / c.edge, 0.0), 0.0, 1.0);

    // 5. Erosion by high-frequency Worley detail: wispy (the detail) at the base, billowy (its
    //    inverse) at the top, strongest low on the cloud; only where density is partial, so the
    //    interior stays saturated.
    FractalParams detailFractal{0.5, 3, kGridOctaveBias, c.seed + 7, Compat::Default};
    detailFractal.time = c.time;
    const FieldPtr detail =
        cachedField(worleyFbmField(worley, detailFractal, c.detailFrequency,
                                   shiftedOffset(c, glm::dvec3(-41.7), c.detailFrequency)));
    const FieldPtr upper = clampField(affineField(h01, 4.0, 0.0), 0.0, 1.0);
    // mix(detail, 1 − detail, upper) = detail + (1 − 2·detail)·upper, exactly within [0, 1].
    const FieldPtr mixed =
        clampField(addField(detail, mulField(affineField(detail, -2.0, 1.0), upper)), 0.0, 1.0);
    const FieldPtr strength =
        affineField(upper, -0.6 * c.erosion, c.erosion);  // erosion at the base
    const FieldPtr eroded = erodeField(inside, clampField(mulField(mixed, strength), 0.0, 0.999));

    // 6. The density inside.
    return affineField(eroded, c.density, 0.0);
}

}  // namespace vdbnoise::recipe
