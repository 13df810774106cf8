// Scene values: the checks of every parameter, the defaults that depend on the noise.

#include "vdbnoise/scene/Scene.h"

#include "scene/SceneChecks.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/vdb/Lod.h"
#include "vdbnoise/vdb/Sampler.h"  // kMinVoxelSize

#include <cmath>
#include <sstream>

namespace vdbnoise {

namespace {

/// Checks each visited number against its parameter's range.
struct RangeCheck {
    void operator()(const ParamInfo& info, double value) const { checkRange(info, value); }
    void operator()(const ParamInfo& info, int value) const { checkRange(info, (long long)value); }
    void operator()(const ParamInfo& info, const glm::dvec3& value) const
    {
        for (int a = 0; a < 3; ++a) checkRange(info, value[a]);
    }
    template <typename T>
    void operator()(const ParamInfo&, const T&) const
    {}
};

void validateVolume(VolumeSettings v)
{
    visitParams(v, RangeCheck{});
    const ParamInfo voxelSize{"voxel_size", {}, ""};
    if (!(std::isfinite(v.voxelSize) && v.voxelSize >= 0)) {
        std::ostringstream m;
        m << "must be finite and >= 0 (0: 1/res), got " << v.voxelSize;
        throw ParamError(voxelSize, m.str());
    }
    if (v.voxelSize > 0 && v.voxelSize < kMinVoxelSize) {
        std::ostringstream m;
        m << v.voxelSize << " is below " << kMinVoxelSize
          << ", the smallest an OpenVDB transform can represent";
        throw ParamError(voxelSize, m.str());
    }
}

/// The LOD range in order (its depth is checked against the domain by runScene).
void validateLodRange(const VolumeSettings& v)
{
    if (v.lod.enabled &&
        (v.lod.first < 0 || v.lod.last < v.lod.first || v.lod.last > kMaxLodLevel)) {
        std::ostringstream m;
        m << "must be levels A to B with 0 <= A <= B <= " << kMaxLodLevel << ", got " << v.lod.first
          << " to " << v.lod.last;
        throw ParamError(ParamInfo{"lod", {}, ""}, m.str());
    }
}

/// The output's format options against the output: a NanoVDB type and no half floats only for
/// a .nvdb output, and no brick of one.
void validateOutputFormat(const VolumeSettings& v)
{
    const bool nano = isNvdbPath(v.output);
    // A brick is a .vdb part whatever the whole will be: it keeps the nano type for merge.
    if (!nano && v.nanoType != NanoEncoding::Default && v.brick.empty()) {
        throw ParamError(ParamInfo{"nano_type", {}, ""},
                         v.output.empty()
                             ? std::string("applies to .nvdb outputs only, and there is no output")
                             : "applies to .nvdb outputs only, not '" + v.output + "'");
    }
    if (nano && v.half) {
        throw ParamError(ParamInfo{"half", {}, ""},
                         "applies to .vdb outputs only (for .nvdb, nano type fp16)");
    }
    // merge reads .vdb parts (and writes the whole as .nvdb when asked).
    if (nano && !v.brick.empty()) {
        throw ParamError(ParamInfo{"brick", {}, ""},
                         "parts are .vdb files: write each brick as .vdb and give merge -o "
                         "OUT.nvdb");
    }
}

void validateField(FieldVolumeParams p, double voxelSize)
{
    // The noise library's own checks first (its messages: "octaves must be >= 0, got -1").
    validate(noiseSpec(p));
    visitParams(p, RangeCheck{});
    if (const CurlNoise* curl = std::get_if<CurlNoise>(&p.noise)) {
        if (!std::isnan(p.low) || !std::isnan(p.high)) {
            throw ValueError("low and high do not apply to curl noise (density is |v| / max |v|)");
        }
        checkRange(kCurlAmplitudeParam, curl->amplitude);
    } else {
        const Interval natural = defaultFieldRange(p, voxelSize);
        const double lo = std::isnan(p.low) ? natural.lo : p.low;
        const double hi = std::isnan(p.high) ? natural.hi : p.high;
        if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
            throw ValueError("field needs low < high");
    }
}

/// A shape file goes with shape 'file', and places the cloud itself.
void validateCloudShape(const CloudParams& p, const VolumeSettings& v)
{
    if (p.shape == CloudShape::File) {
        if (p.shapeFile.empty()) throw ValueError("shape 'file' needs a shape file");
        if (v.voxelSize > 0) throw ValueError("a shape file takes res, not a voxel size");
        if (v.size > 0) throw ValueError("a shape file gives the world size (its own coordinates)");
    } else if (!p.shapeFile.empty() || !p.shapeGrid.empty() || p.up != UpAxis::Z) {
        throw ValueError("shape file, shape grid and up apply to shape 'file' only");
    }
}

}  // namespace

LodLevels parseLodLevels(const std::string& text)
{
    const LodRange range = parseLodRange(text);
    return {true, range.first, range.last};
}

NoiseSpec noiseSpec(const FieldVolumeParams& p)
{
    NoiseSpec spec;
    spec.type = isCurl(p.noise) ? NoiseType::FBm : std::get<NoiseType>(p.noise);
    spec.fractal = p.fractal;
    spec.scale = p.scale;
    spec.variation = p.variation;
    spec.worley = p.worley;
    spec.worley.seed = p.fractal.seed;
    return spec;
}

Interval defaultFieldRange(const FieldVolumeParams& p, double voxelSize)
{
    const NoiseSpec spec = noiseSpec(p);
    const double n = noiseField(spec, p.frequency)->octavesUsed(voxelSize);
    const ValueRange r = naturalRange(spec, n);
    return {r.low, r.high};
}

double sceneVoxelSize(const VolumeSettings& v)
{
    return v.voxelSize > 0 ? v.voxelSize : 1.0 / v.res;
}

namespace {

/// A cloudscape's extent holds its clouds: the size comes from the extent, the smallest cloud
/// fits the area and above the base.
void validateCloudscape(const CloudscapeParams& p, const VolumeSettings& v)
{
    if (v.size > 0) throw ValueError("a cloudscape's extent gives the world size");
    if (p.cloud.shape != CloudShape::Cumulus || !p.cloud.shapeFile.empty())
        throw ValueError("a cloudscape's clouds are cumulus (no shape keys)");
    std::ostringstream m;
    if (!(p.cloudSize <= std::min(p.extent.x, p.extent.y))) {
        m << p.cloudSize << " m is larger than the extent across (" << p.extent.x << " x "
          << p.extent.y << " m)";
        throw ParamError(ParamInfo{"cloud_size", {}, ""}, m.str());
    }
    // A cloud's base sits a quarter of its size above the bottom of its cube (CloudRecipe.h).
    const double smallest = kCloudscapeMinSize * p.cloudSize;
    if (!(p.base + 0.75 * smallest <= p.extent.z)) {
        m << p.base << " m leaves no room for clouds of " << smallest
          << " m below the top of the extent (" << p.extent.z << " m)";
        throw ParamError(ParamInfo{"base", {}, ""}, m.str());
    }
}

}  // namespace

void applyFieldDefaults(FieldVolumeParams& p, bool biasGiven, bool omegaGiven)
{
    if (!biasGiven) p.fractal.octaveBias = gridOctaveBias(noiseSpec(p).type);
    if (isCurl(p.noise) && !omegaGiven) p.fractal.omega = kCurlPotentialOmega;
}

void validate(const Scene& s)
{
    detail::validateParsedScene(s);
    validateOutputFormat(s.volume);
}

void detail::validateParsedScene(const Scene& s)
{
    validateVolume(s.volume);
    validateLodRange(s.volume);
    switch (s.kind()) {
        case VolumeKind::Cloud: {
            CloudParams p = std::get<CloudParams>(s.params);
            visitParams(p, RangeCheck{});
            validateCloudShape(p, s.volume);
            break;
        }
        case VolumeKind::Marble: {
            MarbleVolumeParams p = std::get<MarbleVolumeParams>(s.params);
            visitParams(p, RangeCheck{});
            break;
        }
        case VolumeKind::Field:
            validateField(std::get<FieldVolumeParams>(s.params), sceneVoxelSize(s.volume));
            break;
        case VolumeKind::Cloudscape: {
            CloudscapeParams p = std::get<CloudscapeParams>(s.params);
            visitParams(p, RangeCheck{});
            validateCloudscape(p, s.volume);
            break;
        }
    }
}

}  // namespace vdbnoise
