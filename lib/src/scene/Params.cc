#include "vdbnoise/scene/Params.h"

#include "vdbnoise/scene/Scene.h"

#include "noise/NameTable.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace vdbnoise {

namespace {

std::string labelOf(const char* key)
{
    std::string label = key;
    for (char& c : label)
        if (c == '_') c = ' ';
    return label;
}

template <typename T>
std::string text(T value)
{
    std::ostringstream s;
    s << value;
    return s.str();
}

}  // namespace

std::string flagOf(const ParamInfo& info)
{
    if (info.flag) return info.flag;
    std::string flag = std::string("--") + info.key;
    for (char& c : flag)
        if (c == '_') c = '-';
    return flag;
}

ParamError::ParamError(const ParamInfo& info, const std::string& problem)
    : ValueError(labelOf(info.key) + " " + problem),
      mKey(info.key),
      mFlag(flagOf(info)),
      mProblem(problem)
{}

void checkRange(const ParamInfo& info, double v)
{
    const ParamRange& r = info.range;
    switch (r.kind) {
        case ParamRange::Any: return;
        case ParamRange::Finite:
            if (!std::isfinite(v)) throw ParamError(info, "must be finite, got " + text(v));
            return;
        case ParamRange::Positive:
            if (!(std::isfinite(v) && v > 0))
                throw ParamError(info, "must be finite and > 0, got " + text(v));
            return;
        case ParamRange::NonNegative:
            if (!(std::isfinite(v) && v >= 0))
                throw ParamError(info, "must be finite and >= 0, got " + text(v));
            return;
        case ParamRange::Closed:
        case ParamRange::HalfOpen: {
            const bool open = r.kind == ParamRange::HalfOpen;
            if (!(v >= r.lo && (open ? v < r.hi : v <= r.hi))) {
                throw ParamError(info, "must be in [" + text(r.lo) + ", " + text(r.hi) +
                                           (open ? ")" : "]") + ", got " + text(v));
            }
            return;
        }
    }
}

void checkRange(const ParamInfo& info, long long v)
{
    const ParamRange& r = info.range;
    if (r.kind == ParamRange::Closed && !(v >= r.lo && v <= r.hi)) {
        throw ParamError(info, "must be in [" + text((long long)r.lo) + ", " +
                                   text((long long)r.hi) + "], got " + text(v));
    }
    if (r.kind != ParamRange::Closed && r.kind != ParamRange::Any) checkRange(info, double(v));
}

// -------------------------------------------------------------------------------------------------
// Names of the named parameters.

namespace {

using detail::NamedValue;
using detail::nameOf;

/// Parses name from table into value (exact case); throws ValueError listing the names.
template <typename E, size_t N>
void parseNamed(const std::string& name, E& value, const NamedValue<E> (&table)[N],
                const char* what)
{
    value = detail::valueNamed(table, name, what, /*ignoreCase=*/false);
}

constexpr NamedValue<CloudShape> kShapes[] = {{CloudShape::Sphere, "sphere"},
                                              {CloudShape::Box, "box"},
                                              {CloudShape::Cumulus, "cumulus"},
                                              {CloudShape::File, "file"}};
constexpr NamedValue<UpAxis> kUpAxes[] = {{UpAxis::Z, "z"}, {UpAxis::Y, "y"}};
constexpr NamedValue<Compat> kCompats[] = {{Compat::Default, "default"}, {Compat::Pbrt, "pbrt"}};
constexpr NamedValue<VolumeKind> kKinds[] = {{VolumeKind::Cloud, "cloud"},
                                             {VolumeKind::Marble, "marble"},
                                             {VolumeKind::Field, "field"},
                                             {VolumeKind::Cloudscape, "cloudscape"}};
// Default (not given) is float; its name is never parsed back to Default.
constexpr NamedValue<NanoEncoding> kNanoEncodings[] = {{NanoEncoding::Float, "float"},
                                                       {NanoEncoding::Fp16, "fp16"},
                                                       {NanoEncoding::Fp8, "fp8"},
                                                       {NanoEncoding::Fp4, "fp4"},
                                                       {NanoEncoding::FpN, "fpn"}};

}  // namespace

const char* volumeKindName(VolumeKind kind)
{
    return nameOf(kKinds, kind);
}

const char* paramName(CloudShape shape)
{
    return nameOf(kShapes, shape);
}
const char* paramName(UpAxis up)
{
    return nameOf(kUpAxes, up);
}
const char* paramName(Compression compression)
{
    return compressionName(compression);
}
const char* paramName(Compat compat)
{
    return nameOf(kCompats, compat);
}
const char* paramName(NoiseType type)
{
    return noiseTypeName(type);
}
const char* paramName(WorleyFeature feature)
{
    return worleyFeatureName(feature);
}
const char* paramName(WorleyMetric metric)
{
    return worleyMetricName(metric);
}
const char* paramName(NanoEncoding encoding)
{
    return encoding == NanoEncoding::Default ? "float" : nameOf(kNanoEncodings, encoding);
}
const char* paramName(const FieldNoise& noise)
{
    return isCurl(noise) ? "curl" : noiseTypeName(std::get<NoiseType>(noise));
}

void parseParam(const std::string& name, CloudShape& value)
{
    parseNamed(name, value, kShapes, "shape");
}
void parseParam(const std::string& name, UpAxis& value)
{
    parseNamed(name, value, kUpAxes, "up axis");
}
void parseParam(const std::string& name, Compression& value)
{
    value = parseCompression(name);
}
void parseParam(const std::string& name, Compat& value)
{
    parseNamed(name, value, kCompats, "compat");
}
void parseParam(const std::string& name, NoiseType& value)
{
    value = parseNoiseType(name);
}
void parseParam(const std::string& name, WorleyFeature& value)
{
    value = parseWorleyFeature(name);
}
void parseParam(const std::string& name, WorleyMetric& value)
{
    value = parseWorleyMetric(name);
}
void parseParam(const std::string& name, NanoEncoding& value)
{
    parseNamed(name, value, kNanoEncodings, "NanoVDB type");
}
void parseParam(const std::string& name, FieldNoise& value)
{
    if (name == "curl") {
        if (!isCurl(value)) value = CurlNoise{};
        return;
    }
    value = parseNoiseType(name);
}

}  // namespace vdbnoise
