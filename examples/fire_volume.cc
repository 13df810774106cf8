// A fire-like volume: two fog FloatGrids, `density` (smoke) and `temperature` (hot at the base,
// cooling with height), built from vdbnoise fields (an ellipsoid plume eroded by turbulence),
// sampled sparsely, written with metadata in one file and read back.
//
// In Blender: Principled Volume with Density Attribute "density", Temperature Attribute
// "temperature" and Blackbody Intensity > 0; temperature is normalised to [0, 1] and Blender
// multiplies it by the node's Temperature (in kelvin, e.g. 1500).
//
//   fire_volume [OUT_DIR]     writes OUT_DIR/fire.vdb, ends with "fire_volume: OK"

#include <vdbnoise/field/Field.h>
#include <vdbnoise/vdb/Io.h>
#include <vdbnoise/vdb/Sampler.h>
#include <vdbnoise/vdb/VdbFile.h>

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>

namespace {

using namespace vdbnoise;

/// Names a sampled grid as a fog volume and attaches the library's metadata.
void finish(openvdb::FloatGrid& grid, const char* name, uint32_t seed, const SamplerStats& stats)
{
    grid.setName(name);
    grid.setGridClass(openvdb::GRID_FOG_VOLUME);
    stampMetadata(grid, seed, stats);
}

/// True when b holds the same active voxels and values as a, and the same metadata.
bool sameGrid(const openvdb::FloatGrid& a, const openvdb::FloatGrid& b)
{
    if (a.activeVoxelCount() != b.activeVoxelCount() || a.getGridClass() != b.getGridClass())
        return false;
    auto acc = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it) {
        if (!acc.isValueOn(it.getCoord()) || acc.getValue(it.getCoord()) != *it) return false;
    }
    for (const char* key : {meta::kGenerator, meta::kStats}) {
        const auto x = a.getMetadata<openvdb::StringMetadata>(key);
        const auto y = b.getMetadata<openvdb::StringMetadata>(key);
        if (!x || !y || x->value() != y->value()) return false;
    }
    const auto x = a.getMetadata<openvdb::DoubleMetadata>(meta::kOctaves);
    const auto y = b.getMetadata<openvdb::DoubleMetadata>(meta::kOctaves);
    return x && y && x->value() == y->value();
}

}  // namespace

int main(int argc, char** argv)
{
    const std::string dir = argc > 1 ? argv[1] : ".";
    try {
        openvdb::initialize();
        const uint32_t seed = 9;

        // The plume: an ellipsoid standing on the floor of the unit cube, with a soft edge.
        const FieldPtr plume = ellipsoidField({0.5, 0.5, 0.40}, {0.20, 0.20, 0.38}, 0.6);
        // Detail: turbulence (sum of |Perlin|), 5 cells per unit; octaves follow the voxel size.
        NoiseSpec turbulence;
        turbulence.type = NoiseType::Turbulence;
        turbulence.fractal.maxOctaves = 5;
        turbulence.fractal.seed = seed;
        const FieldPtr detail = noiseField(turbulence, 5.0);
        // Smoke: plume eroded by the detail. Heat: the same, times 1 at the base falling to 0
        // at z = 0.81 (flames are hottest low down).
        const FieldPtr density =
            clampField(mulField(plume, affineField(detail, 2.0, 0.1)), 0.0, 1.0);
        const FieldPtr heat = clampField(affineField(coordinateField(2), -1.6, 1.3), 0.0, 1.0);
        const FieldPtr temperature =
            clampField(mulField(mulField(plume, heat), affineField(detail, 2.0, 0.2)), 0.0, 1.0);

        SamplerSettings settings;
        settings.voxelSize = 1.0 / 96;
        settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(95));
        SamplerStats densityStats, temperatureStats;
        const openvdb::FloatGrid::Ptr d = sampleField(*density, settings, &densityStats);
        const openvdb::FloatGrid::Ptr t = sampleField(*temperature, settings, &temperatureStats);
        finish(*d, "density", seed, densityStats);
        finish(*t, "temperature", seed, temperatureStats);
        t->insertMeta("vdbnoise_temperature_unit",
                      openvdb::StringMetadata("normalised: 1 is the renderer's flame temperature"));
        for (const auto& [grid, stats] :
             {std::pair{d, densityStats}, std::pair{t, temperatureStats}}) {
            float lo = 1, hi = 0;
            for (auto it = grid->cbeginValueOn(); it; ++it)
                lo = std::min(lo, *it), hi = std::max(hi, *it);
            std::printf(
                "fire_volume: %s: %llu active voxels, values in [%.3f, %.3f], %.1f%% of the "
                "domain evaluated, %.2f octaves\n",
                grid->getName().c_str(), (unsigned long long)grid->activeVoxelCount(), lo, hi,
                100.0 * double(stats.voxelsEvaluated) / double(stats.voxelsInDomain),
                stats.octaves);
        }

        // Write both grids to one file (atomically) and read them back.
        const std::string path = dir + "/fire.vdb";
        writeVdb(path, {d, t});
        const openvdb::GridPtrVecPtr back = readVdb(path);
        bool ok = back->size() == 2;
        std::string names;
        for (size_t i = 0; ok && i < 2; ++i) {
            const openvdb::FloatGrid::Ptr original = i == 0 ? d : t;
            const auto read = openvdb::gridPtrCast<openvdb::FloatGrid>((*back)[i]);
            ok = read && read->getName() == original->getName() && sameGrid(*original, *read);
            if (read) {
                names += (i ? ", " : "") + read->getName() + " (" + read->valueType() + ", " +
                         openvdb::GridBase::gridClassToString(read->getGridClass()) + ")";
            }
        }
        std::printf("fire_volume: wrote %s; read back %zu grids: %s; voxels and metadata %s\n",
                    path.c_str(), back->size(), names.c_str(), ok ? "identical" : "DIFFER");
        ok = ok && d->activeVoxelCount() > 0 && t->activeVoxelCount() > 0;
        std::printf("fire_volume: %s\n", ok ? "OK" : "FAIL");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fire_volume: error: %s\n", e.what());
        return 1;
    }
}
