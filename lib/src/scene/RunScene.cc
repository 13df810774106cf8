// Running a scene: sampling its grids (curl noise's velocity too; every level of a LOD pyramid),
// metadata, writing the file (.vdb, or .nvdb for NanoVDB).

#include "vdbnoise/scene/Scene.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/vdb/Bricks.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Lod.h"
#include "vdbnoise/vdb/Nano.h"
#include "vdbnoise/vdb/Sampler.h"

#include <openvdb/tools/Prune.h>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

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
                if (d > settings.cutoff)
                    leaf->setValueOn(n, d);
                else
                    leaf->setValueOff(n, 0.0f);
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
    stats.seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return {density, velocity};
}

/// The brick a scene asks for ("K/N" or "auto"), or none.
std::optional<Brick> sceneBrick(const VolumeSettings& v)
{
    if (v.brick.empty()) return std::nullopt;
    return v.brick == "auto" ? brickFromEnvironment() : parseBrick(v.brick);
}

/// Where the unit cube lies in the world: world = origin + size·p.
struct Placement {
    double size = 1.0;
    glm::dvec3 origin{0.0};
};

/// Samples the density grid, and the colour or velocity grid of marble or curl noise (only the
/// blocks of `brick` when one is given: vdb/Bricks.h); placement is set to where the unit cube
/// lies in the world.
openvdb::GridPtrVec sampleGrids(const Scene& scene, SamplerSettings settings, SamplerStats& stats,
                                const std::optional<Brick>& brick, Placement& placement)
{
    const FieldVolumeParams* field = std::get_if<FieldVolumeParams>(&scene.params);
    const bool curl = field && isCurl(field->noise);
    placement.size = worldSize(scene);
    FieldPtr density;
    if (const CloudParams* cloud = std::get_if<CloudParams>(&scene.params)) {
        const CloudVolume v = makeCloudVolume(*cloud, scene.volume.res, placement.size);
        density = v.density;
        placement = {v.size, v.origin};
    } else if (field && !curl)
        density = makeNoiseVolumeField(*field, sceneVoxelSize(scene.volume));
    else if (const MarbleVolumeParams* m = std::get_if<MarbleVolumeParams>(&scene.params))
        density = makeMarbleDensityField(*m);
    else if (const CloudscapeParams* c = std::get_if<CloudscapeParams>(&scene.params))
        density = makeCloudscapeField(*c);
    else
        density = constantField(1.0);
    if (brick) {
        settings = brickSettings(settings, partitionBricks(*density, settings, brick->count),
                                 brick->index);
    }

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
        stats.octaves =
            octaveCount(settings.voxelSize * m->frequency * m->scale, m->fractal.maxOctaves);
        grids.push_back(c);
    }
    return grids;
}

/// Scales the unit-cube grids to the scene's world size and moves them to its origin: the
/// transform (voxel size and origin), and velocities, which are lengths per second. The voxels
/// keep their values and topology.
void scaleToWorld(const openvdb::GridPtrVec& grids, const SamplerSettings& settings,
                  const Placement& placement)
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
    return std::visit(
        [](const auto& p) {
            if constexpr (std::is_same_v<std::decay_t<decltype(p)>, CloudscapeParams>)
                return p.cloud.fractal.seed;
            else
                return p.fractal.seed;
        },
        scene.params);
}

/// The scene's grids at one voxel size, scaled to the world size, each stamped with the
/// statistics of this sampling.
openvdb::GridPtrVec sampleStamped(const Scene& scene, const SamplerSettings& settings,
                                  const std::string& parameters, SamplerStats& stats,
                                  const std::optional<Brick>& brick)
{
    Placement placement;
    const openvdb::GridPtrVec grids = sampleGrids(scene, settings, stats, brick, placement);
    scaleToWorld(grids, settings, placement);
    for (const auto& g : grids) {
        stampMetadata(*g, seedOf(scene), stats, parameters);
        if (brick) g->insertMeta(meta::kBrick, openvdb::StringMetadata(brickName(*brick)));
    }
    return grids;
}

// -------------------------------------------------------------------------------------------------
// Level-of-detail pyramids (vdb/Lod.h): every grid of the volume at each level, sampled directly.

/// Levels lod.first..lod.last of every grid of the scene, level by level: each sampled at its own
/// voxel size (lodLevelSettings; colour and velocity on that level's density), scaled to the
/// world size like a single grid, stamped with its own statistics (octaves), named NAME_level_K
/// and carrying meta::kLodLevel and kVoxelSize (in world units, as the transform), as
/// sampleLod's grids do. stats: the counts and time summed over the levels, the octaves of the
/// finest level.
openvdb::GridPtrVec sampleLevels(const Scene& scene, const SamplerSettings& level0,
                                 const std::string& parameters, SamplerStats& stats,
                                 const std::optional<Brick>& brick)
{
    const LodRange range{scene.volume.lod.first, scene.volume.lod.last};
    checkLodRange(range, level0);
    openvdb::GridPtrVec all;
    const LodProgress progress(level0.interrupter, range);
    for (int k = range.first; k <= range.last; ++k) {
        SamplerSettings settings = lodLevelSettings(level0, k);
        settings.interrupter = progress.level(k);
        SamplerStats s;
        for (const auto& g : sampleStamped(scene, settings, parameters, s, brick)) {
            g->setName(lodGridName(g->getName(), k));
            g->insertMeta(meta::kLodLevel, openvdb::Int64Metadata(k));
            g->insertMeta(meta::kVoxelSize, openvdb::DoubleMetadata(g->voxelSize()[0]));
            all.push_back(g);
        }
        if (k == range.first) stats.octaves = s.octaves;
        stats.voxelsInDomain += s.voxelsInDomain;
        stats.voxelsEvaluated += s.voxelsEvaluated;
        stats.voxelsActive += s.voxelsActive;
        stats.leavesEvaluated += s.leavesEvaluated;
        stats.leavesSkipped += s.leavesSkipped;
        stats.tiles += s.tiles;
        stats.leavesUniform += s.leavesUniform;
        stats.memoryEstimate += s.memoryEstimate;
        stats.seconds += s.seconds;
    }
    return all;
}

/// The NanoVDB type of a .nvdb output (Default: float).
NanoType nanoTypeOf(NanoEncoding encoding)
{
    return parseNanoType(paramName(encoding));
}

SceneResult runSceneHere(const Scene& scene, openvdb::util::NullInterrupter* interrupter)
{
    const VolumeSettings& v = scene.volume;
    checkWritable(v.output);

    SamplerSettings settings;
    settings.voxelSize = v.voxelSize > 0 ? v.voxelSize : 1.0 / v.res;
    // The domain [0, extent] in domain units: the unit cube, or a cloudscape's box.
    const glm::dvec3 extent = domainExtent(scene);
    openvdb::Coord last;
    for (int a = 0; a < 3; ++a) {
        const double cells = std::max(1.0, std::ceil(extent[a] / settings.voxelSize - 1e-9));
        if (!(cells <= 65536)) throw ValueError("voxel size gives more than 65536 voxels per axis");
        last[a] = int(cells) - 1;
    }
    settings.domain = openvdb::CoordBBox(openvdb::Coord(0), last);
    settings.interrupter = interrupter;
    settings.threaded = v.threads != 1;
    settings.maxMemoryBytes = uint64_t(v.maxMemoryGiB * double(1ull << 30));

    SceneResult result;
    // The metadata records the world size used, not 0 for "default"; a shape file places the
    // cloud itself, and a cloudscape's extent gives its size (both stay 0, so `vdbnoise run` on
    // the metadata places them again).
    Scene resolved = scene;
    const CloudParams* cloud = std::get_if<CloudParams>(&scene.params);
    const bool placesItself = (cloud && cloud->shape == CloudShape::File) ||
                              scene.kind() == VolumeKind::Cloudscape;  // its extent
    if (!placesItself) resolved.volume.size = worldSize(scene);
    // The bricks of a volume record one scene: their output names differ, so none is recorded
    // (`vdbnoise run` of a brick's or merged file's parameters takes -o).
    if (!v.brick.empty()) resolved.volume.output.clear();
    const std::string parameters = sceneToJson(resolved);
    const std::optional<Brick> brick = sceneBrick(v);
    const openvdb::GridPtrVec grids =
        v.lod.enabled ? sampleLevels(scene, settings, parameters, result.density, brick)
                      : sampleStamped(scene, settings, parameters, result.density, brick);
    // A cancel that arrived after sampling still leaves no file.
    if (interrupter && interrupter->wasInterrupted()) throw Cancelled();
    const openvdb::GridCPtrVec written(grids.begin(), grids.end());
    if (isNvdbPath(v.output)) {
        NanoOptions nano;
        nano.type = nanoTypeOf(v.nanoType);
        writeNvdb(v.output, written, nano);
        return result;
    }
    WriteOptions options;
    options.compression = v.compression;
    options.halfFloat = v.half;
    writeVdb(v.output, written, options);
    return result;
}

}  // namespace

SceneResult runScene(const Scene& scene, openvdb::util::NullInterrupter* interrupter)
{
    validate(scene);
    // The library, not only the CLI, keeps to the thread count: everything runs in an arena of
    // that many threads (the calling thread included). More threads than cores are the caller's
    // to ask for: TBB's process-wide limit is raised to them for the run, or the arena would get
    // no more workers than cores (and TBB would print a warning).
    std::unique_ptr<tbb::global_control> above;
    if (scene.volume.threads > tbb::info::default_concurrency()) {
        above = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      size_t(scene.volume.threads));
    }
    tbb::task_arena arena(scene.volume.threads > 0 ? scene.volume.threads
                                                   : tbb::task_arena::automatic);
    SceneResult result;
    arena.execute([&] { result = runSceneHere(scene, interrupter); });
    return result;
}

}  // namespace vdbnoise
