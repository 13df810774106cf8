// Running a scene: sampling its grids (curl noise's velocity too), metadata, writing the file.

#include "vdbnoise/scene/Scene.h"

#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/tools/Prune.h>

#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>

namespace vdbnoise {

// -------------------------------------------------------------------------------------------------
// Curl noise (`field --noise curl`): velocity over the whole domain, density = |v| / max |v|.

namespace {

/// Samples curl-noise velocity at every active voxel of block and returns {density, velocity};
/// stats are updated to describe the velocity sampling.
openvdb::GridPtrVec curlGrids(const FieldVolumeParams& p, const openvdb::FloatGrid& block,
                               const SamplerSettings& settings, SamplerStats& stats)
{
    const auto start = std::chrono::steady_clock::now();
    // Velocity (12 bytes), its float topology copy and the density (4 bytes each) per voxel.
    const uint64_t estimate = block.activeVoxelCount() * 20 + (uint64_t(1) << 20);
    checkMemoryEstimate(estimate, settings);
    const double amplitude = std::get<CurlNoise>(p.noise).amplitude;
    const VectorFieldPtr field = curlVelocityField(p.fractal, p.frequency, amplitude);
    openvdb::Vec3SGrid::Ptr velocity = sampleVectorField(*field, block, settings);
    velocity->setName("velocity");
    velocity->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);

    // Density: the speed normalised by its maximum (exact, so independent of the thread count).
    double maxSpeed = 0;
    for (auto it = velocity->cbeginValueOn(); it; ++it) {
        maxSpeed = std::max(maxSpeed, openvdb::Vec3d(*it).length());
    }
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setTransform(velocity->transform().copy());
    density->setName("density");
    density->setGridClass(openvdb::GRID_FOG_VOLUME);
    if (maxSpeed > 0) {
        density->tree().topologyUnion(velocity->tree());
        for (auto leaf = density->tree().beginLeaf(); leaf; ++leaf) {
            const auto* v = velocity->tree().probeConstLeaf(leaf->origin());
            for (openvdb::Index n = 0; n < openvdb::FloatTree::LeafNodeType::SIZE; ++n) {
                if (!leaf->isValueOn(n)) continue;
                const float d = float(openvdb::Vec3d(v->getValue(n)).length() / maxSpeed);
                if (d > settings.cutoff) leaf->setValueOn(n, d);
                else leaf->setValueOff(n, 0.0f);
            }
        }
        openvdb::tools::pruneInactive(density->tree());
    }
    density->insertMeta(meta::kMaxSpeed, openvdb::DoubleMetadata(maxSpeed));

    stats.octaves = octaveCount(glm::dvec3(settings.voxelSize * p.frequency, 0.0, 0.0),
                                glm::dvec3(0.0), p.fractal);
    stats.voxelsEvaluated = velocity->activeVoxelCount();
    stats.leavesEvaluated = velocity->tree().leafCount();
    stats.voxelsActive = density->activeVoxelCount();
    stats.tiles = 0;
    stats.memoryEstimate += estimate;
    stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return {density, velocity};
}


/// Where the unit cube lies in the world: world = origin + size·p.
struct Placement {
    double size = 1.0;
    glm::dvec3 origin{0.0};
};

/// Samples the density grid, and the colour or velocity grid of marble or curl noise; placement
/// is set to where the unit cube lies in the world.
openvdb::GridPtrVec sampleGrids(const Scene& scene, const SamplerSettings& settings, SamplerStats& stats,
                                Placement& placement)
{
    const FieldVolumeParams* field = std::get_if<FieldVolumeParams>(&scene.params);
    const bool curl = field && isCurl(field->noise);
    placement.size = worldSize(scene);
    FieldPtr density;
    if (const CloudParams* cloud = std::get_if<CloudParams>(&scene.params)) {
        const CloudVolume v = makeCloudVolume(*cloud, scene.volume.res, placement.size);
        density = v.density;
        placement = {v.size, v.origin};
    } else if (field && !curl) density = makeNoiseVolumeField(*field);
    else if (const MarbleVolumeParams* m = std::get_if<MarbleVolumeParams>(&scene.params))
        density = makeMarbleDensityField(*m);
    else density = constantField(1.0);

    openvdb::FloatGrid::Ptr grid = sampleField(*density, settings, &stats);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    if (curl) return curlGrids(*field, *grid, settings, stats);
    openvdb::GridPtrVec grids{grid};
    if (const MarbleVolumeParams* m = std::get_if<MarbleVolumeParams>(&scene.params)) {
        MarbleParams mp;
        mp.scale = m->scale;
        mp.variation = m->variation;
        mp.fractal = FractalParams{m->fractal.omega, m->fractal.maxOctaves, 0.0, m->fractal.seed,
                                   Compat::Default};
        const VectorFieldPtr colour = marbleColorField(mp, m->frequency);
        openvdb::Vec3SGrid::Ptr c = sampleVectorField(*colour, *grid, settings);
        c->setName("color");
        c->setVectorType(openvdb::VEC_INVARIANT);
        stats.octaves = octaveCount(settings.voxelSize * m->frequency * m->scale, m->fractal.maxOctaves);
        grids.push_back(c);
    }
    return grids;
}

/// Scales the unit-cube grids to the scene's world size and moves them to its origin: the
/// transform (voxel size and origin), and velocities, which are lengths per second. The voxels
/// keep their values and topology.
void scaleToWorld(const openvdb::GridPtrVec& grids, const SamplerSettings& settings, const Placement& placement)
{
    const double size = placement.size;
    const bool moved = placement.origin != glm::dvec3(0.0);
    if (size == 1.0 && !moved) return;
    SamplerSettings world = settings;
    world.voxelSize = settings.voxelSize * size;
    world.origin = settings.origin * size;
    if (moved) world.origin += placement.origin;
    for (const auto& g : grids) {
        g->setTransform(samplerTransform(world));
        if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
            if (v->getName() != "velocity") continue;
            for (auto leaf = v->tree().beginLeaf(); leaf; ++leaf) {
                for (auto it = leaf->beginValueOn(); it; ++it) it.setValue(*it * float(size));
            }
        }
    }
}

/// The seed recorded in a scene's metadata.
uint32_t seedOf(const Scene& scene)
{
    return std::visit([](const auto& p) { return p.fractal.seed; }, scene.params);
}

SceneResult runSceneHere(const Scene& scene, openvdb::util::NullInterrupter* interrupter)
{
    const VolumeSettings& v = scene.volume;
    checkWritable(v.output);

    SamplerSettings settings;
    settings.voxelSize = v.voxelSize > 0 ? v.voxelSize : 1.0 / v.res;
    const double cells = std::ceil(1.0 / settings.voxelSize - 1e-9);
    if (!(cells <= 65536)) throw ValueError("voxel size gives more than 65536 voxels per axis");
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(int(cells) - 1));
    settings.interrupter = interrupter;
    settings.threaded = v.threads != 1;
    settings.maxMemoryBytes = uint64_t(v.maxMemoryGiB * double(1ull << 30));

    SceneResult result;
    Placement placement;
    const openvdb::GridPtrVec grids = sampleGrids(scene, settings, result.density, placement);
    scaleToWorld(grids, settings, placement);
    // The metadata records the world size used, not 0 for "default"; a shape file places the
    // cloud itself (its size stays 0, so `vdbnoise run` on the metadata places it again).
    Scene resolved = scene;
    const CloudParams* cloud = std::get_if<CloudParams>(&scene.params);
    if (!cloud || cloud->shape != CloudShape::File) resolved.volume.size = worldSize(scene);
    const std::string parameters = sceneToJson(resolved);
    for (const auto& g : grids) stampMetadata(*g, seedOf(scene), result.density, parameters);
    // A cancel that arrived after sampling still leaves no file.
    if (interrupter && interrupter->wasInterrupted()) throw Cancelled();
    WriteOptions options;
    options.compression = v.compression;
    options.halfFloat = v.half;
    writeVdb(v.output, openvdb::GridCPtrVec(grids.begin(), grids.end()), options);
    return result;
}

}  // namespace

SceneResult runScene(const Scene& scene, openvdb::util::NullInterrupter* interrupter)
{
    validate(scene);
    // The library, not only the CLI, keeps to the thread count: everything runs in an arena of
    // that many threads (the calling thread included).
    tbb::task_arena arena(scene.volume.threads > 0 ? scene.volume.threads : tbb::task_arena::automatic);
    SceneResult result;
    arena.execute([&] { result = runSceneHere(scene, interrupter); });
    return result;
}

}  // namespace vdbnoise
