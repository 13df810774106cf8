// The density fields of the volumes: the cloud (docs/NOISE.md, "Clouds"), the marble block and a
// noise mapped to [0, 1]; and the world size of each.

#include "vdbnoise/scene/Scene.h"

#include "scene/CloudRecipe.h"
#include "scene/LevelSetDistance.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Textures.h"

#include <openvdb/tools/LevelSetRebuild.h>

#include <algorithm>

#include <cmath>
#include <memory>

namespace vdbnoise {

recipe::Cumulus cumulusOf(const CloudParams& p, double worldSize)
{
    recipe::Cumulus c;
    c.seed = p.fractal.seed;
    c.warpFractal = p.fractal;
    c.warpFractal.compat = Compat::Default;  // scene files hold no compat for clouds
    c.warpFractal.time = 0.0;                // the recipe sets every fractal's time
    c.warpFrequency = p.frequency;
    c.warp = p.warp;
    c.billow = p.billow;
    c.billowFrequency = p.billowFrequency;
    c.billowOctaves = p.billowOctaves;
    c.billowOmega = p.billowOmega;
    c.edge = p.edge;
    c.erosion = p.erosion;
    c.detailFrequency = p.detailFrequency;
    c.density = p.density;
    c.time = p.fractal.time;
    // The wind moves the noise by wind·time world units; 0 keeps every offset's bits.
    if (p.wind != glm::dvec3(0.0) && p.fractal.time != 0.0)
        c.noiseShift = p.wind * p.fractal.time / worldSize;
    return c;
}

namespace {

/// Voxels of padding around a shape file's box beyond the displacements' reach.
constexpr double kShapePadVoxels = 3.0;
/// The base of a shape file is cut flat this fraction of its height above its bottom (a round
/// mesh gets a flat base).
constexpr double kShapeBaseCut = 0.05;
/// Coverage grows (> 0.8) or shrinks the shape by this many unit lengths per unit of coverage.
constexpr double kShapeCoverageGrowth = 0.1;

CloudVolume shapeFileCloud(const CloudParams& p, int res)
{
    recipe::Cumulus c = cumulusOf(p, 1.0);
    const double grow = (p.coverage - 0.8) * kShapeCoverageGrowth;
    const recipe::CumulusReach reach = recipe::cumulusReach(c);
    const double outward = reach.outward + std::max(grow, 0.0);
    const double inward = reach.inward + std::max(-grow, 0.0);
    // The padded box's longest side L = s / fill for a shape of longest side s.
    const double fill = 1.0 - 2.0 * outward - 2.0 * kShapePadVoxels / res;
    if (!(fill >= 0.2)) {
        throw ValueError(
            "cloud: billow and warp reach too far for a shape file (the shape would fill " +
            std::to_string(int(std::max(fill, 0.0) * 100)) + "% of the volume); lower them");
    }
    ShapeOptions options;
    options.resolution = std::clamp(int(std::ceil(res * fill)), 8, 16384);
    options.up = p.up;
    options.gridName = p.shapeGrid;
    // The band holds the true distance as deep as the displacements reach (in shape voxels,
    // about the grid's), so the recipe sees exact distances wherever the surface may go.
    const double depth = std::max(outward, inward);
    options.bandWidth = std::clamp(std::ceil(depth * res) + kShapePadVoxels, 3.0, 1000.0);
    Shape shape = loadShape(p.shapeFile, options);

    const openvdb::Vec3d lo = shape.worldBox.min(), hi = shape.worldBox.max();
    const openvdb::Vec3d extent = hi - lo;
    const double side = std::max({extent.x(), extent.y(), extent.z()});
    if (!(side > 0)) throw ValueError("cloud: the shape file's shape is empty");
    CloudVolume v;
    v.size = side / fill;
    const double pad = 0.5 * (v.size - side);
    v.origin = glm::dvec3(lo.x() - pad, lo.y() - pad, lo.z() - pad);

    // A .vdb level set keeps its band: rebuild it deeper when the displacements reach beyond it.
    const double needed = depth * v.size + kShapePadVoxels * v.size / res;
    openvdb::FloatGrid::Ptr levelSet = shape.levelSet;
    if (double(levelSet->background()) < needed) {
        const float band = float(std::ceil(needed / levelSet->voxelSize()[0]) + 1.0);
        levelSet = openvdb::tools::levelSetRebuild(*levelSet, 0.0f, band, band);
    }
    FieldPtr distance = recipe::levelSetDistanceField(levelSet, v.origin, v.size);
    if (grow != 0.0) distance = affineField(distance, 1.0, -grow);
    c.shapeDistance = distance;
    const double bottom = (lo.z() - v.origin.z) / v.size, top = (hi.z() - v.origin.z) / v.size;
    c.zBase = bottom + kShapeBaseCut * (top - bottom);
    c.zTop = top;
    // The wind in unit lengths of this volume.
    c.noiseShift = glm::dvec3(0.0);
    if (p.wind != glm::dvec3(0.0) && p.fractal.time != 0.0)
        c.noiseShift = p.wind * p.fractal.time / v.size;
    v.density = recipe::makeCumulusField(c);
    return v;
}

}  // namespace

FieldPtr makeCloudField(const CloudParams& p, double worldSize)
{
    if (p.shape == CloudShape::File) return makeCloudVolume(p, 128, worldSize).density;
    // The coverage grows or shrinks every part of the shape (0.8: the shape as designed).
    const double scale = 0.6 + 0.5 * p.coverage;
    recipe::ShapeDistance shape;
    switch (p.shape) {
        case CloudShape::Sphere: shape = recipe::sphereShape(scale); break;
        case CloudShape::Box: shape = recipe::boxShape(scale); break;
        case CloudShape::Cumulus:
        case CloudShape::File: shape = recipe::cumulusShape(scale); break;
    }
    recipe::Cumulus c = cumulusOf(p, worldSize);
    c.shapeDistance = shape.distance;
    c.zBase = shape.zBase;
    c.zTop = shape.zTop;
    return recipe::makeCumulusField(c);
}

CloudVolume makeCloudVolume(const CloudParams& p, int res, double worldSize)
{
    if (p.shape == CloudShape::File) return shapeFileCloud(p, res);
    CloudVolume v;
    v.density = makeCloudField(p, worldSize);
    v.size = worldSize;
    return v;
}

/// The density of the rock between the veins, as a fraction of the veins' (MarbleVolumeParams::
/// density): enough that the 6 m block is opaque with the renderer's default material.
constexpr double kMarbleRockDensity = 0.25;

namespace {

/// The mean of a marble control colour's channels.
double meanOfControl(int k)
{
    const float* c = detail::kMarbleColors[k];
    return 1.5 * (double(c[0]) + double(c[1]) + double(c[2])) / 3.0;
}

/// How dark pbrt's marble colour is at spline parameter t: the mean of its channels from the
/// rock's grey (control colour 0) at 0 to the veins' blue-black (control colour 7) at 1, clamped.
double marbleDarkness(double t)
{
    static const double rock = meanOfControl(0), vein = meanOfControl(7);
    const glm::dvec3 c = marbleSpline(t);
    const double d = (rock - (c.x + c.y + c.z) / 3.0) / (rock - vein);
    return d < 0.0 ? 0.0 : d > 1.0 ? 1.0 : d;  // t is finite (marbleParameter), so is d
}

/// marbleDarkness of a scalar marble (its t), so the density follows the colour grid's veins.
class MarbleDarknessField final : public Field {
public:
    explicit MarbleDarknessField(FieldPtr t) : mT(std::move(t)) {}
    double evaluate(const glm::dvec3& p, double h) const override
    {
        return marbleDarkness(mT->evaluate(p, h));
    }
    void evaluateLeaf(const LeafPoints& leaf, double* out) const override
    {
        mT->evaluateLeaf(leaf, out);
        for (int n = 0; n < kLeafVoxels; ++n) out[n] = marbleDarkness(out[n]);
    }
    double cost() const override { return mT->cost() + 1.0; }
    Interval bound(const Box&, double) const override { return {0.0, 1.0}; }
    double octavesUsed(double h) const override { return mT->octavesUsed(h); }

private:
    FieldPtr mT;
};

}  // namespace

FieldPtr makeMarbleDensityField(const MarbleVolumeParams& m)
{
    // Dense where pbrt's colour is dark: the density rises from the rock's to the veins' with the
    // colour's darkness, so the volume and its `color` grid show the same veins.
    NoiseSpec spec;
    spec.type = NoiseType::Marble;
    spec.scale = m.scale;
    spec.variation = m.variation;
    spec.fractal =
        FractalParams{m.fractal.omega, m.fractal.maxOctaves, 0.0, m.fractal.seed, Compat::Default};
    const FieldPtr dark = std::make_shared<MarbleDarknessField>(noiseField(spec, m.frequency));
    return affineField(dark, (1.0 - kMarbleRockDensity) * m.density,
                       kMarbleRockDensity * m.density);
}

double defaultWorldSize(VolumeKind kind)
{
    switch (kind) {
        case VolumeKind::Cloud: return 30.0;
        case VolumeKind::Marble: return 6.0;
        case VolumeKind::Field: return 1.0;
        case VolumeKind::Cloudscape: return CloudscapeParams{}.extent.x;
    }
    return 1.0;
}

double worldSize(const Scene& scene)
{
    if (const CloudscapeParams* c = std::get_if<CloudscapeParams>(&scene.params))
        return std::max({c->extent.x, c->extent.y, c->extent.z});
    return scene.volume.size > 0 ? scene.volume.size : defaultWorldSize(scene.kind());
}

FieldPtr makeNoiseVolumeField(const FieldVolumeParams& p, double voxelSize)
{
    const NoiseSpec spec = noiseSpec(p);
    const Interval natural = defaultFieldRange(p, voxelSize);
    const double lo = std::isnan(p.low) ? natural.lo : p.low;
    const double hi = std::isnan(p.high) ? natural.hi : p.high;
    const FieldPtr noise = spec.type == NoiseType::Worley ? worleyField(spec.worley, p.frequency)
                                                          : noiseField(spec, p.frequency);
    return clampField(affineField(noise, 1.0 / (hi - lo), -lo / (hi - lo)), 0.0, 1.0);
}

}  // namespace vdbnoise
