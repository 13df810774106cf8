// The density fields of the volumes: the cloud (docs/NOISE.md, "Clouds") and a noise mapped to
// [0, 1].

#include "vdbnoise/scene/Scene.h"

#include <cmath>

namespace vdbnoise {

FieldPtr makeCloudField(const CloudParams& p)
{
    // 2. Shape: the mask times a height gradient (dense, flat-ish base; rounded, thin top).
    FieldPtr shape;
    double z0 = 0, z1 = 1;
    switch (p.shape) {
    case CloudShape::Sphere: {
        const glm::dvec3 c(0.5);  // the centre of the unit cube
        const double r = 0.42;
        shape = sphereField(c, r, 0.3 * r);
        z0 = c.z - r, z1 = c.z + r;
        break;
    }
    case CloudShape::Box:
        shape = boxField(glm::dvec3(0.08, 0.08, 0.2), glm::dvec3(0.92, 0.92, 0.8), 0.12);
        z0 = 0.2, z1 = 0.8;
        break;
    case CloudShape::Cumulus: {
        // Cumulus: a few overlapping puffs over a common base height.
        const double base = 0.22;
        shape = unionField({
            sphereField({0.50, 0.50, 0.46}, 0.34, 0.14),
            sphereField({0.25, 0.45, 0.38}, 0.22, 0.10),
            sphereField({0.75, 0.56, 0.39}, 0.23, 0.10),
            sphereField({0.42, 0.72, 0.47}, 0.21, 0.09),
            sphereField({0.62, 0.30, 0.43}, 0.20, 0.09),
            sphereField({0.56, 0.52, 0.68}, 0.19, 0.09),
        });
        z0 = base, z1 = 0.88;
        break;
    }
    }
    shape = mulField(shape, heightGradientField(z0, z1, 0.06, 0.45));

    // 1. Base: Perlin-Worley, remap(perlinFBm, worleyFBm − 1, 1, 0, 1), clamped to [0, 1].
    NoiseSpec fbmSpec;
    fbmSpec.type = NoiseType::FBm;
    fbmSpec.fractal = p.fractal;
    fbmSpec.fractal.compat = Compat::Default;  // scene files hold no compat for clouds
    const FieldPtr perlin01 =
        clampField(affineField(noiseField(fbmSpec, p.frequency), 0.5, 0.5), 0.0, 1.0);
    WorleyParams worley;
    worley.seed = p.fractal.seed;
    const FractalParams worleyOctaves{0.5, 3, p.fractal.octaveBias, p.fractal.seed, Compat::Default};
    const FieldPtr worleyFbm = worleyFbmField(worley, worleyOctaves, p.frequency, glm::dvec3(17.3));
    const FieldPtr one = constantField(1.0), zero = constantField(0.0);
    const FieldPtr baseNoise = clampField(
        remapField(perlin01, subField(worleyFbm, one), one, zero, one), 0.0, 1.0);

    // 3. Coverage: remap(base × shape, 1 − coverage, 1, 0, 1) × coverage.
    const FieldPtr covered = mulField(
        remapField(mulField(baseNoise, shape), constantField(1.0 - p.coverage), one, zero, one),
        constantField(p.coverage));

    // 4. Erosion: Worley detail, wispy at the bottom and billowy at the top.
    // Read twice below: evaluated once per leaf.
    const FieldPtr detail =
        cachedField(worleyFbmField(worley, worleyOctaves, p.detailFrequency, glm::dvec3(-41.7)));
    const FieldPtr height = clampField(affineField(coordinateField(2), 1.0 / (z1 - z0), -z0 / (z1 - z0)), 0, 1);
    const FieldPtr upper = clampField(affineField(height, 4.0, 0.0), 0.0, 1.0);
    // mix(detail, 1 − detail, upper) = detail + (1 − 2·detail)·upper
    // (The clamp is exact — a mix of d and 1 − d stays in [0, 1] — and keeps the bound tight.)
    const FieldPtr detailMod =
        clampField(addField(detail, mulField(affineField(detail, -2.0, 1.0), upper)), 0.0, 1.0);
    const FieldPtr eroded = remapField(covered, mulField(detailMod, constantField(p.erosion)), one,
                                       zero, one);

    // 5. Gain and clamp to [0, 1]; values at or below the sampler's cutoff stay background.
    return clampField(mulField(eroded, constantField(p.density)), 0.0, 1.0);
}

FieldPtr makeNoiseVolumeField(const FieldVolumeParams& p)
{
    const NoiseSpec spec = noiseSpec(p);
    const Interval natural = naturalRange(spec.type);
    const double lo = std::isnan(p.low) ? natural.lo : p.low;
    const double hi = std::isnan(p.high) ? natural.hi : p.high;
    const FieldPtr noise =
        spec.type == NoiseType::Worley ? worleyField(spec.worley, p.frequency) : noiseField(spec, p.frequency);
    return clampField(affineField(noise, 1.0 / (hi - lo), -lo / (hi - lo)), 0.0, 1.0);
}

}  // namespace vdbnoise
