// The density fields of the volumes: the cloud (docs/NOISE.md, "Clouds"), the marble block and a
// noise mapped to [0, 1]; and the world size of each.

#include "vdbnoise/scene/Scene.h"

#include "scene/CloudRecipe.h"

#include <cmath>

namespace vdbnoise {

FieldPtr makeCloudField(const CloudParams& p)
{
    // The coverage grows or shrinks every part of the shape (0.8: the shape as designed).
    const double scale = 0.6 + 0.5 * p.coverage;
    const recipe::ShapeDistance shape = p.shape == CloudShape::Sphere ? recipe::sphereShape(scale)
                                        : p.shape == CloudShape::Box  ? recipe::boxShape(scale)
                                                                      : recipe::cumulusShape(scale);
    recipe::Cumulus c;
    c.shapeDistance = shape.distance;
    c.zBase = shape.zBase;
    c.zTop = shape.zTop;
    c.seed = p.fractal.seed;
    c.warpFractal = p.fractal;
    c.warpFractal.compat = Compat::Default;  // scene files hold no compat for clouds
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
    return recipe::makeCumulusField(c);
}

FieldPtr makeMarbleDensityField(const MarbleVolumeParams& m)
{
    // pbrt's marble colour is darkest (its (0.2, 0.2, 0.33) control point) where the spline
    // parameter t is near 0.79: a vein weight 1 − 8|t − 0.79| (clamped) makes the veins denser.
    NoiseSpec spec;
    spec.type = NoiseType::Marble;
    spec.scale = m.scale;
    spec.variation = m.variation;
    spec.fractal =
        FractalParams{m.fractal.omega, m.fractal.maxOctaves, 0.0, m.fractal.seed, Compat::Default};
    const FieldPtr t = noiseField(spec, m.frequency);
    const FieldPtr distance = maxField(affineField(t, 1.0, -0.79), affineField(t, -1.0, 0.79));
    const FieldPtr vein = clampField(affineField(distance, -8.0, 1.0), 0.0, 1.0);
    return affineField(vein, 0.5 * m.density, 0.5 * m.density);
}

double defaultWorldSize(VolumeKind kind)
{
    switch (kind) {
        case VolumeKind::Cloud: return 30.0;
        case VolumeKind::Marble: return 6.0;
        case VolumeKind::Field: return 1.0;
    }
    return 1.0;
}

double worldSize(const Scene& scene)
{
    return scene.volume.size > 0 ? scene.volume.size : defaultWorldSize(scene.kind());
}

FieldPtr makeNoiseVolumeField(const FieldVolumeParams& p)
{
    const NoiseSpec spec = noiseSpec(p);
    const Interval natural = naturalRange(spec.type);
    const double lo = std::isnan(p.low) ? natural.lo : p.low;
    const double hi = std::isnan(p.high) ? natural.hi : p.high;
    const FieldPtr noise = spec.type == NoiseType::Worley ? worleyField(spec.worley, p.frequency)
                                                          : noiseField(spec, p.frequency);
    return clampField(affineField(noise, 1.0 / (hi - lo), -lo / (hi - lo)), 0.0, 1.0);
}

}  // namespace vdbnoise
