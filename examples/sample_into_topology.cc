// Samples noise into the active voxels of a grid the user already has: here a sphere level set
// made by OpenVDB and turned into a fog volume, whose interior is active tiles and whose edge is
// a ramp. vdbnoise::sampleIntoTopology replaces the active values (tiles are voxelized first);
// the example checks every voxel against the point evaluation of the same noise, then multiplies
// by the sphere's own ramp to keep its soft edge and writes the result.
//
//   sample_into_topology [OUT_DIR]     writes OUT_DIR/noisy_sphere.vdb, ends with "... OK"

#include <vdbnoise/field/Field.h>
#include <vdbnoise/noise/Noise.h>
#include <vdbnoise/vdb/Io.h>
#include <vdbnoise/vdb/Sampler.h>
#include <vdbnoise/version.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv)
{
    const std::string dir = argc > 1 ? argv[1] : ".";
    try {
        openvdb::initialize();

        // The user's topology: a sphere of radius 0.35 at the centre of the unit cube.
        const float voxelSize = 1.0f / 64;
        openvdb::FloatGrid::Ptr sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
            0.35f, openvdb::Vec3f(0.5f), voxelSize, 3.0f);
        openvdb::tools::sdfToFogVolume(*sphere);
        const openvdb::FloatGrid::Ptr ramp = sphere->deepCopy();
        const openvdb::Index64 active = sphere->activeVoxelCount();
        const openvdb::Index64 tiles = sphere->tree().activeTileCount();

        // The noise: FBm remapped to [0, 1], 6 cells per unit; the octave count follows the
        // grid's voxel size.
        vdbnoise::NoiseSpec spec;
        spec.type = vdbnoise::NoiseType::FBm;
        spec.fractal.maxOctaves = 6;
        spec.fractal.octaveBias = vdbnoise::kGridOctaveBias;
        spec.fractal.seed = 5;
        const double frequency = 6.0;
        const vdbnoise::FieldPtr noise = vdbnoise::clampField(
            vdbnoise::affineField(vdbnoise::noiseField(spec, frequency), 0.5, 0.5), 0.0, 1.0);

        vdbnoise::sampleIntoTopology(*noise, *sphere, vdbnoise::SamplerSettings{});

        // Check: same active voxels, each value the point evaluation at the voxel centre (in
        // noise space, with the voxel as footprint), rounded to float.
        const double h = sphere->voxelSize()[0];
        const glm::dvec3 footprint(h * frequency, 0.0, 0.0), zero(0.0);
        double maxDiff = 0, mean = 0;
        for (auto it = sphere->cbeginValueOn(); it; ++it) {
            const openvdb::Vec3d w = sphere->indexToWorld(it.getCoord());
            double value = 0;
            vdbnoise::evaluate(spec, glm::dvec3(w.x(), w.y(), w.z()) * frequency, footprint, zero,
                               vdbnoise::Precision::Float, &value);
            const double expected = std::clamp(0.5 + 0.5 * value, 0.0, 1.0);
            maxDiff = std::max(maxDiff, std::fabs(double(*it) - expected));
            mean += double(*it) / double(active);
        }
        const double octaves = vdbnoise::octaveCount(footprint, zero, spec.fractal);
        std::printf(
            "sample_into_topology: sphere fog volume, %llu active voxels (%llu active tiles "
            "before sampling)\n",
            (unsigned long long)active, (unsigned long long)tiles);
        std::printf(
            "sample_into_topology: FBm at %g cells per unit, %.2f octaves at voxel size 1/%g: "
            "%llu voxels sampled, mean %.4f, max |grid - point evaluation| = %.2e\n",
            frequency, octaves, 1.0 / h, (unsigned long long)sphere->activeVoxelCount(), mean,
            maxDiff);

        // Keep the sphere's soft edge: density = noise × ramp, then write it for a renderer.
        auto edge = ramp->getConstAccessor();
        for (auto it = sphere->beginValueOn(); it; ++it)
            it.setValue(*it * edge.getValue(it.getCoord()));
        sphere->setName("density");
        sphere->insertMeta(
            vdbnoise::meta::kGenerator,
            openvdb::StringMetadata(std::string("vdbnoise ") + vdbnoise::kVersionString));
        sphere->insertMeta(vdbnoise::meta::kSeed, openvdb::Int64Metadata(spec.fractal.seed));
        sphere->insertMeta(vdbnoise::meta::kOctaves, openvdb::DoubleMetadata(octaves));
        const std::string path = dir + "/noisy_sphere.vdb";
        vdbnoise::writeVdb(path, {sphere});
        std::printf("sample_into_topology: wrote %s\n", path.c_str());

        const bool ok =
            sphere->activeVoxelCount() == active && maxDiff <= 1e-6 && mean > 0.2 && mean < 0.8;
        std::printf("sample_into_topology: %s\n", ok ? "OK" : "FAIL");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sample_into_topology: error: %s\n", e.what());
        return 1;
    }
}
