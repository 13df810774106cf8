// A consumer of vdbnoise::core alone: noise, fractals and Worley at points, and a field evaluated
// over one leaf, with no OpenVDB on its include path or link line.

#include <vdbnoise/core.h>

#include <cstdio>

int main()
{
    const double n = vdbnoise::perlin(3.14, 42, 7);
    vdbnoise::FractalParams fractal;
    fractal.maxOctaves = 6;
    const double f =
        vdbnoise::fbm(glm::dvec3(0.3, 0.7, 1.1), glm::dvec3(0.01, 0, 0), glm::dvec3(0.0), fractal);
    vdbnoise::NoiseSpec spec;
    spec.type = vdbnoise::NoiseType::FBm;
    const vdbnoise::FieldPtr field = vdbnoise::noiseField(spec, 4.0);
    double leaf[vdbnoise::kLeafVoxels];
    field->evaluateLeaf(vdbnoise::LeafPoints{glm::dvec3(0.0), 1.0 / 64}, leaf);
    std::printf("core consumer: vdbnoise %s perlin %.17g fbm %.6f leaf[7] %.6f\n",
                vdbnoise::libraryVersion(), n, f, leaf[7]);
    return n == 0.13691995878400012 ? 0 : 1;
}
