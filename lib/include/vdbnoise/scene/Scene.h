#pragma once

/// @file Scene.h
/// @brief The volumes the CLI makes — a cloud, a marble block, a single noise field — as plain
///        parameter structs, their JSON form (`vdbnoise run SCENE.json`, and the metadata that
///        lets any output be regenerated), and the function that samples and writes them.
///
/// @code
/// vdbnoise::Scene scene;                            // the default cloud (cumulus, 128³)
/// scene.volume.output = "cloud.vdb";
/// scene.volume.res = 64;
/// scene.cloud.coverage = 0.7;
/// vdbnoise::SceneResult r = vdbnoise::runScene(scene);  // as `vdbnoise cloud --res 64
///                                                       //    --coverage 0.7 -o cloud.vdb`
/// // Scene files: runScene(parseScene(json)) is `vdbnoise run`; sceneToJson(scene) is the JSON
/// // stored in the file's vdbnoise_parameters metadata.
/// @endcode

#include "vdbnoise/field/Field.h"
#include "vdbnoise/vdb/Settings.h"

#include <cstdint>
#include <limits>
#include <string>

namespace vdbnoise {

/// Grid and file settings shared by every volume.
struct VolumeSettings {
    /// Output file (.vdb).
    std::string output;
    /// Voxels per axis over the unit cube [0, 1]³ (voxel size 1/res unless voxelSize is set).
    int res = 128;
    /// Voxel size in world units (0: 1/res). The domain stays the unit cube.
    double voxelSize = 0.0;
    /// Worker threads (0: all cores).
    int threads = 0;
    /// Memory limit in GiB for the estimate checked before allocation (0: 80% of RAM).
    double maxMemoryGiB = 0.0;
    /// File compression.
    Compression compression = Compression::Blosc;
    /// Store float grids as half floats.
    bool half = false;
};

/// A cumulus-like cloud after Schneider & Vos, "The Real-Time Volumetric Cloudscapes of Horizon
/// Zero Dawn" (SIGGRAPH 2015): Perlin-Worley base, shape × height gradient, coverage, erosion.
struct CloudParams {
    /// Shape mask: "sphere", "box" or "cumulus" (a few spheres on a flat base).
    std::string shape = "cumulus";
    /// Seed of every noise in the cloud.
    uint32_t seed = 0;
    /// Most octaves of the base FBm (the voxel size may allow fewer).
    int octaves = 8;
    /// Base noise frequency: noise cells per world unit.
    double frequency = 4.0;
    /// FBm weight ratio ω.
    double omega = 0.5;
    /// Octaves added to pbrt's count −1 − log2(footprint).
    double octaveBias = kGridOctaveBias;
    /// Fraction of the shape that is filled, in [0, 1].
    double coverage = 0.8;
    /// Strength of the Worley detail eroding the edges, in [0, 1).
    double erosion = 0.45;
    /// Frequency of the erosion detail.
    double detailFrequency = 12.0;
    /// Gain applied to the final density before clamping to [0, 1].
    double density = 2.0;
};

/// pbrt's marble over a solid block: density 1 inside, `color` from the marble spline.
struct MarbleVolumeParams {
    /// Marble's scale.
    double scale = 1.0;
    /// Marble's variation.
    double variation = 0.2;
    /// FBm octaves (maximum).
    int octaves = 8;
    /// FBm ω.
    double omega = 0.5;
    /// Noise cells per world unit.
    double frequency = 10.0;
    /// Seed.
    uint32_t seed = 0;
};

/// One noise sampled over the unit cube and mapped linearly from [low, high] to density [0, 1].
struct FieldVolumeParams {
    /// The noise (type, octaves, omega, bias, seed, Worley settings, marble scale/variation).
    /// Its octave bias is a number, never kAutoOctaveBias: 0 until parseScene or
    /// applyFieldDefaults give the grid default.
    NoiseSpec noise = [] { NoiseSpec n; n.fractal.octaveBias = 0.0; return n; }();
    /// Noise cells per world unit.
    double frequency = 4.0;
    /// Noise value mapped to density 0 (NaN: the noise's natural lower end).
    double low = std::numeric_limits<double>::quiet_NaN();
    /// Noise value mapped to density 1 (NaN: the natural upper end).
    double high = std::numeric_limits<double>::quiet_NaN();
    /// Curl noise (noise "curl") instead of noise.type: a Vec3SGrid `velocity` from
    /// curlVelocityField over the potential FBm noise.fractal, and `density` = |v| / max |v|
    /// (low and high must stay NaN).
    bool curl = false;
    /// Curl only: scale of the potential; velocity = amplitude·frequency·curlNoise, in world
    /// units per unit time.
    double amplitude = 1.0;
};

/// A complete, resolved description of one output file.
struct Scene {
    /// "cloud", "marble" or "field".
    std::string command = "cloud";
    /// Grid and file settings.
    VolumeSettings volume{};
    /// Used when command is "cloud".
    CloudParams cloud{};
    /// Used when command is "marble".
    MarbleVolumeParams marble{};
    /// Used when command is "field".
    FieldVolumeParams field{};
};

/// Parses a scene from JSON text, strictly: unknown keys, wrong types and bad values throw
/// ValueError naming the key ("scene: 'cloud.coverage' must be a number").
Scene parseScene(const std::string& json);

/// Resolves the field defaults that depend on the noise (scene files and `vdbnoise field` alike):
/// the octave bias becomes gridOctaveBias(noise type) unless biasGiven, and curl's potential ω
/// kCurlPotentialOmega (Curl.h) unless omegaGiven.
void applyFieldDefaults(FieldVolumeParams& params, bool biasGiven, bool omegaGiven);

/// The resolved scene as JSON (every parameter, defaults included); parseScene reads it back.
/// The thread count is left out: it does not change the result, and files must not depend on it.
std::string sceneToJson(const Scene& scene);

/// Checks every value of a scene; throws ValueError naming the first bad one.
void validate(const Scene& scene);

/// The density field of a cloud.
FieldPtr makeCloudField(const CloudParams& params);

/// The density field of a noise volume, mapped to [0, 1].
FieldPtr makeNoiseVolumeField(const FieldVolumeParams& params);

/// What a run produced.
struct SceneResult {
    SamplerStats density;  ///< statistics of the density grid
};

/// Samples the scene and writes its file atomically. Throws ValueError, openvdb::IoError,
/// Cancelled (no file is left behind in any of these cases).
SceneResult runScene(const Scene& scene, openvdb::util::NullInterrupter* interrupter = nullptr);

}  // namespace vdbnoise
