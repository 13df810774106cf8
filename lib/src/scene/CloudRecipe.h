#pragma once

// The cumulus recipe (private to lib/src/scene): a signed-distance shape displaced by billows at
// several scales, a sharp boundary around a saturated interior, and erosion at the edges. The
// scene's cloud parameters map onto it (docs/NOISE.md, Clouds).

#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Fractal.h"

#include <cstdint>
#include <vector>

namespace vdbnoise::recipe {

/// Everything the cumulus needs, in the unit space the cloud is built in (the grid transform
/// scales it to the world size afterwards).
struct Cumulus {
    /// Signed distance of the shape (negative inside), e.g. a union of sphereDistanceField.
    FieldPtr shapeDistance;
    /// Height range of the shape: the flat base and the top.
    double zBase = 0.0, zTop = 1.0;
    /// Seed of every noise.
    uint32_t seed = 0;
    /// Large-scale FBm displacement: its octaves, ω and bias (seed is `seed`).
    FractalParams warpFractal{0.5, 4, kGridOctaveBias, 0, Compat::Default};
    /// Cells per unit and amplitude (unit lengths) of the FBm displacement.
    double warpFrequency = 3.0, warp = 0.03;
    /// Billows: inverted Worley F1 FBm pushing the surface out; amplitude in unit lengths,
    /// cells per unit of the largest billows, octaves and ω of their scales.
    double billow = 0.24, billowFrequency = 3.0, billowOmega = 0.65;
    int billowOctaves = 5;
    /// Billows are weakest on the base and full from this fraction of the height up.
    double billowRise = 0.25;
    /// Width of the boundary over which density rises from 0 to full (unit lengths).
    double edge = 0.006;
    /// Erosion strength in [0, 1) and cells per unit of the erosion detail.
    double erosion = 0.15, detailFrequency = 30.0;
    /// Density inside (the value of saturated voxels).
    double density = 1.0;
    /// Time (FractalParams::time of every fractal: the noise evolves) and the shift of every
    /// noise's domain (unit lengths: wind·time / world size); the shape does not move.
    double time = 0.0;
    glm::dvec3 noiseShift{0.0};
};

/// How far the recipe's displacements move the surface, in unit lengths: outward (billows at
/// their highest, the warp at its bound) and inward.
struct CumulusReach {
    double outward, inward;
};
CumulusReach cumulusReach(const Cumulus& c);

/// The cloud's density field.
FieldPtr makeCumulusField(const Cumulus& c);

/// Signed distances of the built-in shapes over the unit cube, with their height ranges; `scale`
/// grows or shrinks every part about its own centre (the cloud's coverage).
struct ShapeDistance {
    FieldPtr distance;
    double zBase = 0.0, zTop = 1.0;
};
ShapeDistance cumulusShape(double scale);
ShapeDistance sphereShape(double scale);
ShapeDistance boxShape(double scale);

/// One sphere of a cumulus shape: centre and radius in the cloud's unit cube.
struct Puff {
    glm::dvec3 centre;
    double radius;
};

/// A cumulus of random puffs in the unit cube: a central tower, a ring of four to seven side
/// puffs and sometimes a top, on the base at z = kPuffBase. Each seed builds another cloud.
std::vector<Puff> randomCumulusPuffs(uint64_t seed);

/// The base height of randomCumulusPuffs' shapes in their unit cube, and their highest top.
inline constexpr double kPuffBase = 0.25, kPuffTop = 0.98;

/// The signed distance of the union of puffs placed at origin + size·(unit cube), and its height
/// range (the base cut at kPuffBase) in the same coordinates.
ShapeDistance puffShape(const std::vector<Puff>& puffs, const glm::dvec3& origin, double size);

/// The recipe c (in units of its own cube) placed at origin + size·(its unit cube): its
/// frequencies divided and its lengths multiplied by size, its heights and noise domains moved to
/// the placement, so makeCumulusField gives, at origin + size·q, the cloud c gives at q. The shape
/// distance must already be placed (puffShape).
Cumulus placeCumulus(const Cumulus& c, const glm::dvec3& origin, double size);

}  // namespace vdbnoise::recipe

namespace vdbnoise {

struct CloudParams;

/// The recipe's settings from a cloud's parameters (Scene.h), without the shape; worldSize (the
/// size of the cloud's cube in metres) turns the wind into unit lengths.
recipe::Cumulus cumulusOf(const CloudParams& p, double worldSize);

}  // namespace vdbnoise
