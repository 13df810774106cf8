#pragma once

/// @file Scene.h
/// @brief The volumes the CLI makes — a cloud, a marble block, a single noise field — as plain
///        parameter structs, their JSON form (`vdbnoise run SCENE.json`, and the metadata that
///        lets any output be regenerated; docs/CLI.md, "Scene files"), and the function that
///        samples and writes them.
///
/// @code
/// vdbnoise::Scene scene;                            // the default cloud (cumulus, 128³)
/// scene.volume.output = "cloud.vdb";
/// scene.volume.res = 64;
/// std::get<vdbnoise::CloudParams>(scene.params).coverage = 0.7;
/// vdbnoise::SceneResult r = vdbnoise::runScene(scene);  // as `vdbnoise cloud --res 64
///                                                       //    --coverage 0.7 -o cloud.vdb`
/// // Scene files: runScene(parseScene(json)) is `vdbnoise run`; sceneToJson(scene) is the JSON
/// // stored in the file's vdbnoise_parameters metadata.
/// @endcode

#include "vdbnoise/field/Field.h"
#include "vdbnoise/scene/Params.h"
#include "vdbnoise/vdb/Settings.h"
#include "vdbnoise/vdb/Shape.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <variant>

namespace vdbnoise {

/// Levels of a level-of-detail pyramid (vdb/Lod.h): grids NAME_level_K for K = first..last,
/// level K sampled directly at 2^K times the level-0 voxel size. Off unless enabled.
struct LodLevels {
    bool enabled = false;
    int first = 0;
    int last = 0;
};

/// Reads "A-B" or "A" (vdb/Lod.h's parseLodRange) into enabled levels; throws ValueError naming
/// the text.
LodLevels parseLodLevels(const std::string& text);

/// The value encoding of a .nvdb output (vdb/Nano.h's NanoType, by the same names). Default: not
/// given, which is float; a type given for a .vdb output is an error.
enum class NanoEncoding { Default, Float, Fp16, Fp8, Fp4, FpN };

/// Grid and file settings shared by every volume.
struct VolumeSettings {
    /// Output file (.vdb, or .nvdb for NanoVDB).
    std::string output;
    /// Voxels along the longest side of the domain: the unit cube [0, 1]³, or a cloudscape's extent
    /// (voxel size 1/res unless voxelSize is set).
    int res = 128;
    /// Voxel size in domain units (0: 1/res). The domain stays the unit cube.
    double voxelSize = 0.0;
    /// World extent of the domain in metres (Blender's 1 unit = 1 m): the grid transform scales the
    /// unit cube by it (0: the kind's default, defaultWorldSize).
    double size = 0.0;
    /// Worker threads (0: all cores).
    int threads = 0;
    /// Memory limit in GiB for the estimate checked before allocation (0: 80% of RAM).
    double maxMemoryGiB = 0.0;
    /// File compression.
    Compression compression = Compression::Blosc;
    /// Store float grids as half floats.
    bool half = false;
    /// Write only brick K of N ("K/N"), or the brick of a Slurm array task ("auto"); empty: the
    /// whole volume (vdb/Bricks.h; `vdbnoise merge` joins the parts). Not in the scene JSON: every
    /// brick belongs to the same scene.
    std::string brick;
    /// Level-of-detail pyramid instead of one grid per quantity.
    LodLevels lod{};
    /// Value encoding of a .nvdb output.
    NanoEncoding nanoType = NanoEncoding::Default;
};

/// The kinds of volume a scene describes, in the order of Scene::params' alternatives.
enum class VolumeKind { Cloud, Marble, Field, Cloudscape };

/// The shape mask of a cloud: a built-in shape over the unit cube, or the artist's own from a
/// file (CloudParams::shapeFile), in the file's own coordinates.
enum class CloudShape {
    Sphere,   ///< one sphere
    Box,      ///< a rounded box
    Cumulus,  ///< a few spheres on a flat base
    File,     ///< a mesh or .vdb level set or fog volume (vdb/Shape.h, loadShape)
};

/// A cumulus after Schneider & Vos, "The Real-Time Volumetric Cloudscapes of Horizon Zero Dawn"
/// (SIGGRAPH 2015), baked: the shape's signed distance displaced by inverted-Worley billows at
/// several scales and a low-frequency FBm, cut flat at the base, a sharp boundary around a
/// saturated interior, and Worley erosion at the edges (docs/NOISE.md, "Clouds"). Lengths are in
/// units of the domain (the unit cube); the world size (VolumeSettings::size) scales them.
struct CloudParams {
    /// Shape mask.
    CloudShape shape = CloudShape::Cumulus;
    /// CloudShape::File: the mesh (.obj, .ply, .stl, .gltf, .glb) or .vdb file, the .vdb grid to
    /// use (empty: loadShape's choice) and the file's up axis. The cloud then lies in the file's
    /// coordinates: the unit cube maps to the shape's box padded by the displacements' reach.
    std::string shapeFile;
    std::string shapeGrid;
    UpAxis up = UpAxis::Z;
    /// Wind in world units per second: every noise's domain moves by wind·time (fractal.time, in
    /// seconds, evolves the noise itself; frame F of an animation at fps frames per second is
    /// time F / fps). The shape stays where it is.
    glm::dvec3 wind{0.0};
    /// The large-scale FBm displacement: ω, most octaves (the voxel size may allow fewer),
    /// octaves added to pbrt's count −1 − log2(footprint), and the seed of every noise in the
    /// cloud (compat is not used: clouds follow Compat::Default).
    FractalParams fractal{0.5, 8, kGridOctaveBias, 0, Compat::Default};
    /// Noise cells of the large-scale FBm per domain unit.
    double frequency = 3.0;
    /// Amplitude of the large-scale FBm displacement (domain units).
    double warp = 0.03;
    /// How much of the shape the cloud fills, in [0, 1]: scales every part of the shape
    /// (0.8: as designed).
    double coverage = 0.8;
    /// Billows: amplitude of their displacement (domain units), cells of the largest ones per
    /// domain unit, their number of scales and the weight ratio between scales.
    double billow = 0.24;
    double billowFrequency = 3.0;
    int billowOctaves = 5;
    double billowOmega = 0.65;
    /// Width of the boundary over which density rises to full (domain units).
    double edge = 0.006;
    /// Strength of the Worley detail eroding the edges (wisps at the base), in [0, 1).
    double erosion = 0.15;
    /// Cells of the erosion detail per domain unit.
    double detailFrequency = 30.0;
    /// Density of the saturated interior: the extinction coefficient per metre there when a
    /// renderer multiplies the grid by 1 (Blender's Principled Volume density 1).
    double density = 1.0;
};

/// pbrt's marble over a solid block: `color` from the marble spline, and a density that follows
/// the colour's darkness (density·(1/4 + 3/4·darkness), docs/NOISE.md, Textures), so the veins
/// show even without a colour and the block is opaque.
struct MarbleVolumeParams {
    /// Marble's scale.
    double scale = 1.0;
    /// Marble's variation.
    double variation = 0.2;
    /// The marble's FBm: ω, most octaves and seed (octave bias and compat are not used: pbrt's
    /// rule, Compat::Default).
    FractalParams fractal{};
    /// Noise cells per domain unit.
    double frequency = 10.0;
    /// Density of the veins (the extinction per metre at renderer density 1); the rock between
    /// them has a quarter of it.
    double density = 8.0;
};

/// Many cumulus over a rectangular area, in the spirit of Horizon Zero Dawn's weather map. The
/// area's ground plane is divided into cells about cloudSize wide; a cell holds a cloud with a
/// probability from the coverage c: with a coverage map of value w there, min(1, 2cw) (at c = 0.5
/// the map's value); without one, c + 2c(1 − c)(2w − 1) clamped to [0, 1], w a low-frequency
/// weather noise of mean 0.5, so clouds gather in fields with clear sky between (c = 0: clear,
/// c = 1: overcast).
/// Each cloud is the cloud recipe (`cloud`'s parameters, in units of that cloud's size) with its
/// own seed and its own random puffs, cloudSize·(0.6…1.4) across, its flat base at `base` metres.
/// World coordinates: [0, X] × [0, Y] × [0, Z] metres, Z up; `res` counts voxels along the
/// longest side of the extent.
struct CloudscapeParams {
    /// Size of the area in metres: X, Y across, Z up.
    glm::dvec3 extent{2000.0, 2000.0, 400.0};
    /// Typical size of one cloud (metres).
    double cloudSize = 250.0;
    /// How much of the sky holds clouds, in [0, 1] (0: none).
    double coverage = 0.5;
    /// A 2D map of where clouds are (.png or .exr, values 0..1, first channel; its width spans X
    /// and its height Y, the top row at Y); empty: the weather noise.
    std::string coverageMap;
    /// Altitude of the clouds' flat bases (metres above the bottom of the extent).
    double base = 80.0;
    /// The recipe of every cloud (its shape and coverage keys are not used; the seed seeds the
    /// whole cloudscape).
    CloudParams cloud{};
};

/// A cloudscape's clouds are cloudSize times a factor between these (uniform per cloud).
inline constexpr double kCloudscapeMinSize = 0.6, kCloudscapeMaxSize = 1.4;

/// Curl noise (noise/Curl.h): a divergence-free velocity field, the curl of a vector potential
/// of three FBm noises. It has three components, so it is a field noise but not a NoiseType.
struct CurlNoise {
    /// Scale of the potential; velocity = amplitude·frequency·curlNoise, in world units per unit
    /// time.
    double amplitude = 1.0;
};

/// The noise of a field volume: one of the scalar noises, or curl noise.
using FieldNoise = std::variant<NoiseType, CurlNoise>;

/// True for curl noise.
inline bool isCurl(const FieldNoise& noise)
{
    return std::holds_alternative<CurlNoise>(noise);
}

/// One noise sampled over the unit cube and mapped linearly from [low, high] to density [0, 1];
/// or, for curl noise, a Vec3SGrid `velocity` from curlVelocityField over the potential FBm
/// `fractal`, and `density` = |v| / max |v| (low and high must stay NaN).
struct FieldVolumeParams {
    /// The noise.
    FieldNoise noise = NoiseType::FBm;
    /// Octaves, ω, octave bias, seed (Worley's too) and compatibility (curl: of the potential).
    /// Scene files and `vdbnoise field` resolve the bias and curl's ω with applyFieldDefaults.
    FractalParams fractal{};
    /// Marble's scale.
    double scale = 1.0;
    /// Marble's variation.
    double variation = 0.2;
    /// Worley's density, metric and feature (its seed is fractal.seed).
    WorleyParams worley{};
    /// Noise cells per world unit.
    double frequency = 4.0;
    /// Noise value mapped to density 0 (NaN: the noise's natural lower end).
    double low = std::numeric_limits<double>::quiet_NaN();
    /// Noise value mapped to density 1 (NaN: the natural upper end).
    double high = std::numeric_limits<double>::quiet_NaN();
};

/// The scalar noise of a field (curl: its potential, FBm) with the field's parameters.
NoiseSpec noiseSpec(const FieldVolumeParams& params);

/// The noise values a field maps to density 0 and 1 when it gives no low or high: the noise's
/// natural range at the octave count a grid of voxelSize uses (naturalRange in noise/Noise.h:
/// ±3.5 standard deviations for Perlin and FBm, the mean ± 4 for turbulence and wrinkled, so at
/// most 1 voxel in 1000 is clamped; windy ±0.15; the others [0, 1]).
Interval defaultFieldRange(const FieldVolumeParams& params, double voxelSize);

/// The voxel size of a scene's grid in domain units (of level 0 with a LOD pyramid):
/// volume.voxelSize, or 1/res.
double sceneVoxelSize(const VolumeSettings& volume);

/// The parameters of one volume, by kind.
using VolumeParams =
    std::variant<CloudParams, MarbleVolumeParams, FieldVolumeParams, CloudscapeParams>;

/// A complete, resolved description of one output file.
struct Scene {
    /// Grid and file settings.
    VolumeSettings volume{};
    /// The volume's parameters; their alternative is the volume's kind.
    VolumeParams params{};

    VolumeKind kind() const { return VolumeKind(params.index()); }
};

/// The name of a volume kind in scene files ("command") and on the command line: "cloud",
/// "marble", "field", "cloudscape".
const char* volumeKindName(VolumeKind kind);

/// Names of the choices of named parameters, as scene files and the CLI write them.
const char* paramName(CloudShape shape);
const char* paramName(UpAxis up);
const char* paramName(Compression compression);
const char* paramName(Compat compat);
const char* paramName(NoiseType type);
const char* paramName(WorleyFeature feature);
const char* paramName(WorleyMetric metric);
const char* paramName(const FieldNoise& noise);
const char* paramName(NanoEncoding encoding);

/// Parses a name from paramName into value; throws ValueError listing the valid names.
void parseParam(const std::string& name, CloudShape& value);
void parseParam(const std::string& name, UpAxis& value);
void parseParam(const std::string& name, Compression& value);
void parseParam(const std::string& name, Compat& value);
void parseParam(const std::string& name, NoiseType& value);
void parseParam(const std::string& name, WorleyFeature& value);
void parseParam(const std::string& name, WorleyMetric& value);
void parseParam(const std::string& name, FieldNoise& value);
void parseParam(const std::string& name, NanoEncoding& value);

// -------------------------------------------------------------------------------------------------
// The parameter tables. visitParams(params, v) calls v(const ParamInfo&, member&) once for each
// parameter, in the order the CLI lists them; members are double, int, uint32_t (seeds), bool,
// std::string, glm::dvec3 (scene files: [x, y, z]; the CLI: X,Y,Z), a named type above or LodLevels
// (an [A, B] pair in scene files, left out when not enabled; "A-B" on the command line). Adding a
// parameter is one line here.

/// Grid and file settings.
template <typename V>
void visitParams(VolumeSettings& s, V&& v)
{
    v(ParamInfo{"output", {}, "output .vdb file (.nvdb: NanoVDB)", "-o,--output"}, s.output);
    v(ParamInfo{"res", ParamRange::closed(1, 65536),
                "voxels per axis over the unit cube, 1..65536"},
      s.res);
    // `vdbnoise field` offers --voxel-size; validate() checks it against kMinVoxelSize.
    v(ParamInfo{"voxel_size", {}, "voxel size (0: 1/res)", ""}, s.voxelSize);
    v(ParamInfo{"size", ParamRange::nonNegative(),
                "world extent in metres (0: cloud 30, marble 6, field 1)"},
      s.size);
    v(ParamInfo{"brick",
                {},
                "write brick K/N of the volume only, or 'auto' (SLURM_ARRAY_TASK_ID/COUNT)",
                nullptr,
                false},
      s.brick);
    v(ParamInfo{"threads", ParamRange::closed(0, 4096), "worker threads (0: all cores)", nullptr,
                false},
      s.threads);
    v(ParamInfo{"half", {}, "store floats as 16-bit halves"}, s.half);
    v(ParamInfo{"compression", {}, "none|blosc|zip (.vdb outputs)"}, s.compression);
    v(ParamInfo{"max_memory_gib", ParamRange::nonNegative(),
                "refuse when the memory estimate exceeds this many GiB (0: 80% of RAM)",
                "--max-memory"},
      s.maxMemoryGiB);
    v(ParamInfo{"lod", {}, "levels A-B of a level-of-detail pyramid: grids NAME_level_K"}, s.lod);
    v(ParamInfo{"nano_type", {}, ".nvdb output: float|fp16|fp8|fp4|fpn (default float)"},
      s.nanoType);
}

/// The cloud recipe's parameters (a cloud's, and every cloud's of a cloudscape).
template <typename V>
void visitRecipeParams(CloudParams& p, V&& v)
{
    v(ParamInfo{"seed", {}, "seed of every noise in the cloud"}, p.fractal.seed);
    v(ParamInfo{"octaves", ParamRange::closed(0, kMaxOctaveLimit),
                "most FBm octaves (the voxel size may allow fewer)"},
      p.fractal.maxOctaves);
    v(ParamInfo{"frequency", ParamRange::positive(), "large-scale FBm cells per unit"},
      p.frequency);
    v(ParamInfo{"omega", ParamRange::closed(0, 1), "FBm weight ratio"}, p.fractal.omega);
    v(ParamInfo{"octave_bias", ParamRange::finite(), "octaves added to pbrt's count"},
      p.fractal.octaveBias);
    v(ParamInfo{"warp", ParamRange::nonNegative(), "large-scale FBm displacement, domain units"},
      p.warp);
    v(ParamInfo{"billow", ParamRange::nonNegative(), "billow displacement, domain units"},
      p.billow);
    v(ParamInfo{"billow_frequency", ParamRange::positive(),
                "cells of the largest billows per unit"},
      p.billowFrequency);
    v(ParamInfo{"billow_octaves", ParamRange::closed(1, 8), "scales of billows, 1..8"},
      p.billowOctaves);
    v(ParamInfo{"billow_omega", ParamRange::closed(0, 1), "weight ratio between billow scales"},
      p.billowOmega);
    v(ParamInfo{"edge", ParamRange::positive(), "boundary width, domain units"}, p.edge);
    v(ParamInfo{"erosion", ParamRange::halfOpen(0, 1), "Worley erosion of the edges, 0..1"},
      p.erosion);
    v(ParamInfo{"detail_frequency", ParamRange::positive(), "erosion detail cells per unit"},
      p.detailFrequency);
    v(ParamInfo{"density", ParamRange::positive(),
                "interior density: extinction per metre at renderer density 1"},
      p.density);
    // The CLI sets the time from --frame/--frames and --fps (cli/CloudCommand.cc).
    v(ParamInfo{"time", ParamRange::finite(), "time in seconds: the noise evolves", ""},
      p.fractal.time);
    v(ParamInfo{"wind", ParamRange::finite(), "wind X,Y,Z in world units per second"}, p.wind);
}

template <typename V>
void visitParams(CloudParams& p, V&& v)
{
    // The CLI's --shape takes a built-in name or a file (cli/CloudCommand.cc).
    v(ParamInfo{"shape", {}, "sphere|box|cumulus|file", ""}, p.shape);
    v(ParamInfo{"shape_file", {}, "shape file (shape 'file'): mesh or .vdb", ""}, p.shapeFile);
    v(ParamInfo{"shape_grid", {}, ".vdb shape: the level set or fog grid (default: the first)"},
      p.shapeGrid);
    v(ParamInfo{"up", {}, "shape file's up axis: z|y (y: exported Y-up)"}, p.up);
    v(ParamInfo{"coverage", ParamRange::closed(0, 1), "how much of the shape is filled, 0..1"},
      p.coverage);
    visitRecipeParams(p, v);
}

template <typename V>
void visitParams(MarbleVolumeParams& p, V&& v)
{
    v(ParamInfo{"scale", ParamRange::positive(), "marble scale"}, p.scale);
    v(ParamInfo{"variation", ParamRange::finite(), "marble variation"}, p.variation);
    v(ParamInfo{"octaves", ParamRange::closed(0, kMaxOctaveLimit), "most FBm octaves"},
      p.fractal.maxOctaves);
    v(ParamInfo{"omega", ParamRange::closed(0, 1), "FBm weight ratio"}, p.fractal.omega);
    v(ParamInfo{"frequency", ParamRange::positive(), "noise cells per unit"}, p.frequency);
    v(ParamInfo{"seed", {}, "seed"}, p.fractal.seed);
    v(ParamInfo{"density", ParamRange::positive(), "vein density: extinction per metre"},
      p.density);
}

template <typename V>
void visitParams(CloudscapeParams& p, V&& v)
{
    v(ParamInfo{"extent", ParamRange::positive(), "size of the area X,Y,Z in metres (Z up)"},
      p.extent);
    v(ParamInfo{"cloud_size", ParamRange::positive(), "typical size of one cloud, metres"},
      p.cloudSize);
    v(ParamInfo{"coverage", ParamRange::closed(0, 1), "how much of the sky holds clouds, 0..1"},
      p.coverage);
    v(ParamInfo{"coverage_map", {}, "2D map of where clouds are: .png or .exr, values 0..1"},
      p.coverageMap);
    v(ParamInfo{"base", ParamRange::nonNegative(), "altitude of the cloud bases, metres"}, p.base);
    visitRecipeParams(p.cloud, v);
}

/// The noise parameters `vdbnoise sample` and `vdbnoise field` share (after the noise itself).
template <typename V>
void visitNoiseParams(FractalParams& f, double& scale, double& variation, WorleyParams& w, V&& v)
{
    v(ParamInfo{"octaves", ParamRange::closed(0, kMaxOctaveLimit),
                "most octaves (the footprint may allow fewer); at most 64"},
      f.maxOctaves);
    v(ParamInfo{"omega", ParamRange::closed(0, 1), "weight ratio between octaves, in [0, 1]"},
      f.omega);
    v(ParamInfo{"octave_bias", ParamRange::finite(), "octaves added to pbrt's count -1-log2(len)"},
      f.octaveBias);
    v(ParamInfo{"seed", {}, "seed (0 is pbrt's noise)"}, f.seed);
    v(ParamInfo{"scale", ParamRange::positive(), "marble: scale"}, scale);
    v(ParamInfo{"variation", ParamRange::finite(), "marble: variation"}, variation);
    v(ParamInfo{"compat", {}, "default|pbrt (pbrt: its Log2, float literals and turbulence)"},
      f.compat);
    v(ParamInfo{"feature", {}, "worley: F1|F2|F3|F4|F2-F1"}, w.feature);
    v(ParamInfo{"metric", {}, "worley: euclidean|manhattan|chebyshev"}, w.metric);
    v(ParamInfo{"density", ParamRange::closed(kWorleyMinDensity, kWorleyMaxDensity),
                "worley: mean feature points per unit cube, in [0.01, 64]"},
      w.density);
}

/// Curl noise's amplitude: read and written only for curl noise.
inline constexpr ParamInfo kCurlAmplitudeParam{
    "amplitude", ParamRange::finite(),
    "curl: potential scale; velocity = amplitude*frequency*curl (world units per second)"};

/// A field volume. The mapping `low`, `high` and curl's amplitude are visited by
/// visitMappingParams, since they depend on the noise.
template <typename V>
void visitParams(FieldVolumeParams& p, V&& v)
{
    v(ParamInfo{"noise", {}, "perlin|fbm|turbulence|windy|wrinkled|dots|dots3d|marble|worley|curl"},
      p.noise);
    visitNoiseParams(p.fractal, p.scale, p.variation, p.worley, v);
    v(ParamInfo{"frequency", ParamRange::positive(), "noise cells per unit"}, p.frequency);
    v(
        ParamInfo{
            "time", ParamRange::finite(),
            "time in seconds: fractal octaves drift apart, the noise evolves (noise/Animation.h)"},
        p.fractal.time);
}

/// The parameters of a field that apply to its noise only: curl's amplitude, or the mapping of
/// other noises to density (NaN: the natural range; not in a ParamRange, checked by validate()).
template <typename V>
void visitMappingParams(FieldVolumeParams& p, V&& v)
{
    if (CurlNoise* curl = std::get_if<CurlNoise>(&p.noise)) v(kCurlAmplitudeParam, curl->amplitude);
    v(ParamInfo{"low", {}, "noise value mapped to density 0 (default: per noise)"}, p.low);
    v(ParamInfo{"high", {}, "noise value mapped to density 1 (default: per noise)"}, p.high);
}

/// Parses a scene from JSON text, strictly: unknown keys, wrong types and bad values throw
/// ValueError naming the key ("scene: 'cloud.coverage' must be a number"). The output's format
/// options (nano type and half floats against the output's extension, no brick of a .nvdb) are
/// left to runScene's validate(), so that an output given elsewhere may replace the scene's.
Scene parseScene(const std::string& json);

/// Resolves the field defaults that depend on the noise (scene files and `vdbnoise field` alike):
/// the octave bias becomes gridOctaveBias(noise type) unless biasGiven, and curl's potential ω
/// kCurlPotentialOmega (Curl.h) unless omegaGiven.
void applyFieldDefaults(FieldVolumeParams& params, bool biasGiven, bool omegaGiven);

/// The resolved scene as JSON (every parameter, defaults included); parseScene reads it back.
/// The thread count is left out: it does not change the result, and files must not depend on it.
std::string sceneToJson(const Scene& scene);

/// Checks every value of a scene; throws ValueError naming the first bad one (ParamError for a
/// value outside its parameter's range).
void validate(const Scene& scene);

/// The density field of a cloud, over the unit cube (a built-in shape; a shape file is placed
/// by makeCloudVolume). worldSize converts the wind to unit-cube lengths.
FieldPtr makeCloudField(const CloudParams& params, double worldSize = 30.0);

/// A cloud's density over the unit cube and where the unit cube lies in the world:
/// world = origin + size·p.
struct CloudVolume {
    FieldPtr density;
    double size = 1.0;
    glm::dvec3 origin{0.0};
};

/// The cloud of params at res voxels along the longest side. A built-in shape is the unit cube
/// scaled by worldSize; a shape file (loadShape) keeps its coordinates: the unit cube maps to its
/// box padded by the reach of the billows and warp and a few voxels (size = the padded box's
/// longest side, origin = its min), the base cut flat a little above the shape's bottom.
CloudVolume makeCloudVolume(const CloudParams& params, int res, double worldSize);

/// The density field of a marble block, over the unit cube.
FieldPtr makeMarbleDensityField(const MarbleVolumeParams& params);

/// The density field of a cloudscape over [0, X/L] × [0, Y/L] × [0, Z/L], L the longest side of
/// the extent (the world is L times that): every cloud's recipe placed in its cell, their union,
/// with bounds that skip the empty sky. Throws ValueError for a coverage map it cannot read.
FieldPtr makeCloudscapeField(const CloudscapeParams& params);

/// The domain of a scene in domain units (world / worldSize): the unit cube, or a cloudscape's
/// extent over its longest side.
glm::dvec3 domainExtent(const Scene& scene);

/// The world extent of a scene's domain in metres: volume.size, or the kind's default when 0
/// (a cloud 30 m: optically thick like a real cumulus at density 1 per metre; a marble block
/// 6 m; a field the unit cube, 1); a cloudscape's is the longest side of its extent.
double defaultWorldSize(VolumeKind kind);
double worldSize(const Scene& scene);

/// The density field of a noise volume, mapped to [0, 1] (defaultFieldRange at voxelSize where the
/// field gives no low or high).
FieldPtr makeNoiseVolumeField(const FieldVolumeParams& params, double voxelSize);

/// What a run produced.
struct SceneResult {
    SamplerStats density;  ///< statistics of the density grid
};

/// Samples the scene and writes its file atomically, in a task arena of volume.threads threads
/// (0: all cores; more than the cores raise TBB's process-wide limit for the run; the result is
/// the same for any count, see docs/NOISE.md, "Sampling into sparse grids"). Throws ValueError,
/// openvdb::IoError, Cancelled (no file is left behind in any of these cases).
SceneResult runScene(const Scene& scene, openvdb::util::NullInterrupter* interrupter = nullptr);

}  // namespace vdbnoise
