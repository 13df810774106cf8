#include "vdbnoise/scene/Scene.h"

#include "vdbnoise/noise/Curl.h"
#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/Sampler.h"
#include "vdbnoise/version.h"

#include <nlohmann/json.hpp>

#include <openvdb/tools/Prune.h>

#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

namespace vdbnoise {

namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Strict JSON reading: every key known, every value of the right type.

class Reader {
public:
    Reader(const json& object, std::string path) : mObject(object), mPath(std::move(path))
    {
        if (!mObject.is_object()) fail("", "must be an object");
    }

    /// Throws for keys that were never asked for.
    void finish() const
    {
        for (auto it = mObject.begin(); it != mObject.end(); ++it) {
            if (!mKnown.count(it.key())) {
                std::string known;
                for (const auto& k : mKnown) known += (known.empty() ? "" : ", ") + k;
                fail(it.key(), "is not a known key (known here: " + known + ")");
            }
        }
    }

    void number(const char* key, double& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_number()) fail(key, "must be a number, got " + typeName(*v));
            out = v->get<double>();
            if (!std::isfinite(out)) fail(key, "must be finite");
        }
    }

    void integer(const char* key, int& out, long lo, long hi)
    {
        if (const json* v = find(key)) {
            if (!v->is_number_integer()) fail(key, "must be an integer, got " + typeName(*v));
            const long long x = v->get<long long>();
            if (x < lo || x > hi) {
                fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                              std::to_string(x));
            }
            out = int(x);
        }
    }

    void seed(const char* key, uint32_t& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_number_integer() || v->get<long long>() < 0 ||
                v->get<long long>() > 0xFFFFFFFFll) {
                fail(key, "must be an integer in [0, 4294967295]");
            }
            out = uint32_t(v->get<long long>());
        }
    }

    void string(const char* key, std::string& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_string()) fail(key, "must be a string, got " + typeName(*v));
            out = v->get<std::string>();
        }
    }

    void boolean(const char* key, bool& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_boolean()) fail(key, "must be true or false, got " + typeName(*v));
            out = v->get<bool>();
        }
    }

    /// A nested object, or nullptr when absent.
    const json* object(const char* key)
    {
        const json* v = find(key);
        if (v && !v->is_object()) fail(key, "must be an object, got " + typeName(*v));
        return v;
    }

    std::string path(const char* key) const { return mPath.empty() ? key : mPath + "." + key; }

    [[noreturn]] void fail(const std::string& key, const std::string& what) const
    {
        const std::string where = key.empty() ? (mPath.empty() ? "the scene" : mPath) : path(key.c_str());
        throw ValueError("scene: '" + where + "' " + what);
    }

private:
    const json* find(const char* key)
    {
        mKnown.insert(key);
        auto it = mObject.find(key);
        return it == mObject.end() ? nullptr : &*it;
    }

    static std::string typeName(const json& v) { return v.type_name(); }

    const json& mObject;
    std::string mPath;
    std::set<std::string> mKnown;
};

/// Runs f(message) converting ValueError from the library into one that names key.
template <typename F>
void named(const Reader& r, const char* key, F&& f)
{
    try {
        f();
    } catch (const ValueError& e) {
        r.fail(key, std::string("is invalid: ") + e.what());
    }
}

void readNoise(Reader& r, NoiseSpec& n, bool* curl = nullptr)
{
    std::string type = noiseTypeName(n.type), compat = n.fractal.compat == Compat::Pbrt ? "pbrt" : "default";
    std::string feature = worleyFeatureName(n.worley.feature), metric = worleyMetricName(n.worley.metric);
    r.string("noise", type);
    r.integer("octaves", n.fractal.maxOctaves, 0, kMaxOctaveLimit);
    r.number("omega", n.fractal.omega);
    r.number("octave_bias", n.fractal.octaveBias);
    r.seed("seed", n.fractal.seed);
    r.string("compat", compat);
    r.number("scale", n.scale);
    r.number("variation", n.variation);
    r.string("feature", feature);
    r.string("metric", metric);
    r.number("density", n.worley.density);
    // Curl noise is a vector field over an FBm potential, not a NoiseType (fields only).
    if (curl) *curl = type == "curl";
    if (curl && *curl) type = noiseTypeName(NoiseType::FBm);
    named(r, "noise", [&] { n.type = parseNoiseType(type); });
    named(r, "feature", [&] { n.worley.feature = parseWorleyFeature(feature); });
    named(r, "metric", [&] { n.worley.metric = parseWorleyMetric(metric); });
    if (compat != "default" && compat != "pbrt") r.fail("compat", "must be \"default\" or \"pbrt\"");
    n.fractal.compat = compat == "pbrt" ? Compat::Pbrt : Compat::Default;
    n.worley.seed = n.fractal.seed;
}

json noiseToJson(const NoiseSpec& n)
{
    return json{{"noise", noiseTypeName(n.type)},
                {"octaves", n.fractal.maxOctaves},
                {"omega", n.fractal.omega},
                {"octave_bias", n.fractal.octaveBias},
                {"seed", n.fractal.seed},
                {"compat", n.fractal.compat == Compat::Pbrt ? "pbrt" : "default"},
                {"scale", n.scale},
                {"variation", n.variation},
                {"feature", worleyFeatureName(n.worley.feature)},
                {"metric", worleyMetricName(n.worley.metric)},
                {"density", n.worley.density}};
}

void requireRange(const char* name, double v, double lo, double hi, bool openHigh = false)
{
    if (!(v >= lo && (openHigh ? v < hi : v <= hi))) {
        std::ostringstream m;
        m << name << " must be in [" << lo << ", " << hi << (openHigh ? ")" : "]") << ", got " << v;
        throw ValueError(m.str());
    }
}

void requirePositive(const char* name, double v)
{
    if (!(std::isfinite(v) && v > 0)) {
        std::ostringstream m;
        m << name << " must be finite and > 0, got " << v;
        throw ValueError(m.str());
    }
}

/// The natural range of a noise, mapped to density [0, 1] by default.
Interval naturalRange(const NoiseSpec& n)
{
    switch (n.type) {
    case NoiseType::Perlin:
    case NoiseType::FBm: return {-0.6, 0.6};
    case NoiseType::Windy: return {-0.15, 0.15};
    case NoiseType::Turbulence:
    case NoiseType::Wrinkled: return {0.0, 1.0};
    case NoiseType::Worley: return {0.0, 1.0};
    case NoiseType::Dots:
    case NoiseType::Dots3D:
    case NoiseType::Marble: return {0.0, 1.0};
    }
    return {0.0, 1.0};
}

glm::dvec3 unitCubeCentre() { return glm::dvec3(0.5); }

}  // namespace

// -------------------------------------------------------------------------------------------------

Scene parseScene(const std::string& text)
{
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {
        // parse_error, or out_of_range for a number beyond double ("1e400"); the message quotes
        // the input, so it is clipped and made printable.
        std::string what = e.what();
        if (what.size() > 200) what = what.substr(0, 200) + "...";
        for (char& c : what)
            if ((unsigned char)c < 0x20 || (unsigned char)c >= 0x7f) c = '?';
        throw ValueError("scene: not valid JSON: " + what);
    }
    Scene s;
    Reader r(doc, "");
    std::string compression = compressionName(s.volume.compression);
    std::string generator;  // informational: which version wrote the scene
    r.string("generator", generator);
    r.string("command", s.command);
    r.string("output", s.volume.output);
    r.integer("res", s.volume.res, 1, 65536);
    r.number("voxel_size", s.volume.voxelSize);
    r.integer("threads", s.volume.threads, 0, 4096);
    r.number("max_memory_gib", s.volume.maxMemoryGiB);
    r.string("compression", compression);
    r.boolean("half", s.volume.half);
    named(r, "compression", [&] { s.volume.compression = parseCompression(compression); });
    if (s.command != "cloud" && s.command != "marble" && s.command != "field") {
        r.fail("command", "must be \"cloud\", \"marble\" or \"field\", got \"" + s.command + "\"");
    }
    if (const json* c = r.object("cloud")) {
        Reader cr(*c, "cloud");
        CloudParams& p = s.cloud;
        cr.string("shape", p.shape);
        cr.seed("seed", p.seed);
        cr.integer("octaves", p.octaves, 0, kMaxOctaveLimit);
        cr.number("frequency", p.frequency);
        cr.number("omega", p.omega);
        cr.number("octave_bias", p.octaveBias);
        cr.number("coverage", p.coverage);
        cr.number("erosion", p.erosion);
        cr.number("detail_frequency", p.detailFrequency);
        cr.number("density", p.density);
        cr.finish();
    }
    if (const json* m = r.object("marble")) {
        Reader mr(*m, "marble");
        MarbleVolumeParams& p = s.marble;
        mr.number("scale", p.scale);
        mr.number("variation", p.variation);
        mr.integer("octaves", p.octaves, 0, kMaxOctaveLimit);
        mr.number("omega", p.omega);
        mr.number("frequency", p.frequency);
        mr.seed("seed", p.seed);
        mr.finish();
    }
    if (const json* f = r.object("field")) {
        Reader fr(*f, "field");
        FieldVolumeParams& p = s.field;
        const bool biasGiven = f->contains("octave_bias"), omegaGiven = f->contains("omega");
        readNoise(fr, p.noise, &p.curl);
        applyFieldDefaults(p, biasGiven, omegaGiven);
        if (p.curl) fr.number("amplitude", p.amplitude);
        fr.number("frequency", p.frequency);
        fr.number("low", p.low);
        fr.number("high", p.high);
        fr.finish();
    }
    r.finish();
    named(r, s.command.c_str(), [&] { validate(s); });
    return s;
}

void applyFieldDefaults(FieldVolumeParams& p, bool biasGiven, bool omegaGiven)
{
    if (!biasGiven) p.noise.fractal.octaveBias = gridOctaveBias(p.noise.type);
    if (p.curl && !omegaGiven) p.noise.fractal.omega = kCurlPotentialOmega;
}

std::string sceneToJson(const Scene& s)
{
    const Interval natural = naturalRange(s.field.noise);
    json doc{{"generator", std::string("vdbnoise ") + kVersionString},
             {"command", s.command},
             {"output", s.volume.output},
             {"res", s.volume.res},
             {"voxel_size", s.volume.voxelSize},
             {"max_memory_gib", s.volume.maxMemoryGiB},
             {"compression", compressionName(s.volume.compression)},
             {"half", s.volume.half}};
    if (s.command == "cloud") {
        const CloudParams& p = s.cloud;
        doc["cloud"] = json{{"shape", p.shape},         {"seed", p.seed},
                            {"octaves", p.octaves},     {"frequency", p.frequency},
                            {"omega", p.omega},         {"octave_bias", p.octaveBias},
                            {"coverage", p.coverage},   {"erosion", p.erosion},
                            {"detail_frequency", p.detailFrequency}, {"density", p.density}};
    } else if (s.command == "marble") {
        const MarbleVolumeParams& p = s.marble;
        doc["marble"] = json{{"scale", p.scale},   {"variation", p.variation}, {"octaves", p.octaves},
                             {"omega", p.omega},   {"frequency", p.frequency}, {"seed", p.seed}};
    } else {
        json f = noiseToJson(s.field.noise);
        f["frequency"] = s.field.frequency;
        if (s.field.curl) {
            f["noise"] = "curl";
            f["amplitude"] = s.field.amplitude;
        } else {
            f["low"] = std::isnan(s.field.low) ? natural.lo : s.field.low;
            f["high"] = std::isnan(s.field.high) ? natural.hi : s.field.high;
        }
        doc["field"] = f;
    }
    return doc.dump();
}

void validate(const Scene& s)
{
    const VolumeSettings& v = s.volume;
    if (v.res < 1 || v.res > 65536) throw ValueError("res must be in [1, 65536], got " + std::to_string(v.res));
    if (!(std::isfinite(v.voxelSize) && v.voxelSize >= 0)) throw ValueError("voxel size must be >= 0 (0: 1/res)");
    if (v.voxelSize > 0 && v.voxelSize < kMinVoxelSize) {
        std::ostringstream m;
        m << "voxel size " << v.voxelSize << " is below " << kMinVoxelSize
          << ", the smallest an OpenVDB transform can represent";
        throw ValueError(m.str());
    }
    if (!(std::isfinite(v.maxMemoryGiB) && v.maxMemoryGiB >= 0)) throw ValueError("max memory must be >= 0 GiB");
    if (v.threads < 0) throw ValueError("threads must be >= 0");
    if (s.command == "cloud") {
        const CloudParams& p = s.cloud;
        if (p.shape != "sphere" && p.shape != "box" && p.shape != "cumulus") {
            throw ValueError("unknown shape '" + p.shape + "' (valid: sphere, box, cumulus)");
        }
        if (p.octaves < 0 || p.octaves > kMaxOctaveLimit) throw ValueError("octaves must be in [0, 64]");
        requirePositive("frequency", p.frequency);
        requirePositive("detail frequency", p.detailFrequency);
        requireRange("omega", p.omega, 0, 1);
        requireRange("coverage", p.coverage, 0, 1);
        requireRange("erosion", p.erosion, 0, 1, true);
        requirePositive("density", p.density);
        if (!std::isfinite(p.octaveBias)) throw ValueError("octave bias must be finite");
    } else if (s.command == "marble") {
        const MarbleVolumeParams& p = s.marble;
        if (p.octaves < 0 || p.octaves > kMaxOctaveLimit) throw ValueError("octaves must be in [0, 64]");
        requirePositive("scale", p.scale);
        requirePositive("frequency", p.frequency);
        requireRange("omega", p.omega, 0, 1);
        if (!std::isfinite(p.variation)) throw ValueError("variation must be finite");
    } else if (s.command == "field") {
        validate(s.field.noise);
        if (s.field.noise.type == NoiseType::Worley) validate(s.field.noise.worley);
        requirePositive("frequency", s.field.frequency);
        if (s.field.curl) {
            if (!std::isnan(s.field.low) || !std::isnan(s.field.high)) {
                throw ValueError("low and high do not apply to curl noise (density is |v| / max |v|)");
            }
            if (!std::isfinite(s.field.amplitude)) throw ValueError("amplitude must be finite");
        } else {
            const Interval natural = naturalRange(s.field.noise);
            const double lo = std::isnan(s.field.low) ? natural.lo : s.field.low;
            const double hi = std::isnan(s.field.high) ? natural.hi : s.field.high;
            if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) throw ValueError("field needs low < high");
        }
    } else {
        throw ValueError("unknown command '" + s.command + "'");
    }
}

FieldPtr makeCloudField(const CloudParams& p)
{
    // 2. Shape: the mask times a height gradient (dense, flat-ish base; rounded, thin top).
    FieldPtr shape;
    double z0 = 0, z1 = 1;
    if (p.shape == "sphere") {
        const glm::dvec3 c = unitCubeCentre();
        const double r = 0.42;
        shape = sphereField(c, r, 0.3 * r);
        z0 = c.z - r, z1 = c.z + r;
    } else if (p.shape == "box") {
        shape = boxField(glm::dvec3(0.08, 0.08, 0.2), glm::dvec3(0.92, 0.92, 0.8), 0.12);
        z0 = 0.2, z1 = 0.8;
    } else {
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
    }
    shape = mulField(shape, heightGradientField(z0, z1, 0.06, 0.45));

    // 1. Base: Perlin-Worley, remap(perlinFBm, worleyFBm − 1, 1, 0, 1), clamped to [0, 1].
    NoiseSpec fbmSpec;
    fbmSpec.type = NoiseType::FBm;
    fbmSpec.fractal = FractalParams{p.omega, p.octaves, p.octaveBias, p.seed, Compat::Default};
    const FieldPtr perlin01 =
        clampField(affineField(noiseField(fbmSpec, p.frequency), 0.5, 0.5), 0.0, 1.0);
    WorleyParams worley;
    worley.seed = p.seed;
    const FractalParams worleyOctaves{0.5, 3, p.octaveBias, p.seed, Compat::Default};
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
    const Interval natural = naturalRange(p.noise);
    const double lo = std::isnan(p.low) ? natural.lo : p.low;
    const double hi = std::isnan(p.high) ? natural.hi : p.high;
    const FieldPtr noise = p.noise.type == NoiseType::Worley
                               ? worleyField(p.noise.worley, p.frequency)
                               : noiseField(p.noise, p.frequency);
    return clampField(affineField(noise, 1.0 / (hi - lo), -lo / (hi - lo)), 0.0, 1.0);
}

// -------------------------------------------------------------------------------------------------
// Curl noise (`field --noise curl`): velocity over the whole domain, density = |v| / max |v|.

namespace {

/// Samples curl-noise velocity at every active voxel of block and returns {density, velocity};
/// stats are updated to describe the velocity sampling.
openvdb::GridCPtrVec curlGrids(const FieldVolumeParams& p, const openvdb::FloatGrid& block,
                               const SamplerSettings& settings, SamplerStats& stats)
{
    const auto start = std::chrono::steady_clock::now();
    // Velocity (12 bytes), its float topology copy and the density (4 bytes each) per voxel.
    const uint64_t estimate = block.activeVoxelCount() * 20 + (uint64_t(1) << 20);
    checkMemoryEstimate(estimate, settings);
    const VectorFieldPtr field = curlVelocityField(p.noise.fractal, p.frequency, p.amplitude);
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
                                glm::dvec3(0.0), p.noise.fractal);
    stats.voxelsEvaluated = velocity->activeVoxelCount();
    stats.leavesEvaluated = velocity->tree().leafCount();
    stats.voxelsActive = density->activeVoxelCount();
    stats.tiles = 0;
    stats.memoryEstimate += estimate;
    stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return {density, velocity};
}

}  // namespace

SceneResult runScene(const Scene& scene, openvdb::util::NullInterrupter* interrupter)
{
    validate(scene);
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

    const bool curl = scene.command == "field" && scene.field.curl;
    FieldPtr density;
    if (scene.command == "cloud") density = makeCloudField(scene.cloud);
    else if (scene.command == "marble" || curl) density = constantField(1.0);
    else density = makeNoiseVolumeField(scene.field);

    SceneResult result;
    openvdb::FloatGrid::Ptr grid = sampleField(*density, settings, &result.density);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);

    openvdb::GridCPtrVec grids;
    grids.push_back(grid);
    if (scene.command == "marble") {
        const MarbleVolumeParams& m = scene.marble;
        MarbleParams mp;
        mp.scale = m.scale;
        mp.variation = m.variation;
        mp.fractal = FractalParams{m.omega, m.octaves, 0.0, m.seed, Compat::Default};
        const VectorFieldPtr colour = marbleColorField(mp, m.frequency);
        openvdb::Vec3SGrid::Ptr c = sampleVectorField(*colour, *grid, settings);
        c->setName("color");
        c->setVectorType(openvdb::VEC_INVARIANT);
        const double n = octaveCount(settings.voxelSize * m.frequency * m.scale, m.octaves);
        result.density.octaves = n;
        grids.push_back(c);
    }
    if (curl) grids = curlGrids(scene.field, *grid, settings, result.density);

    const std::string parameters = sceneToJson(scene);
    const int64_t seed = scene.command == "cloud"    ? scene.cloud.seed
                         : scene.command == "marble" ? scene.marble.seed
                                                     : scene.field.noise.fractal.seed;
    for (const auto& g : grids) {
        auto& m = const_cast<openvdb::GridBase&>(*g);
        m.insertMeta(meta::kGenerator, openvdb::StringMetadata(std::string("vdbnoise ") + kVersionString));
        m.insertMeta(meta::kSeed, openvdb::Int64Metadata(seed));
        m.insertMeta(meta::kParameters, openvdb::StringMetadata(parameters));
        m.insertMeta(meta::kOctaves, openvdb::DoubleMetadata(result.density.octaves));
        m.insertMeta(meta::kStats, openvdb::StringMetadata(result.density.toJson()));
    }
    // A cancel that arrived after sampling still leaves no file.
    if (interrupter && interrupter->wasInterrupted()) throw Cancelled();
    WriteOptions options;
    options.compression = v.compression;
    options.halfFloat = v.half;
    writeVdb(v.output, grids, options);
    return result;
}

}  // namespace vdbnoise
