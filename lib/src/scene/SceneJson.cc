// Scenes as JSON: the strict reader and the writer, both driven by the parameter tables
// (visitParams in Scene.h; docs/CLI.md, "Scene files").

#include "vdbnoise/scene/Scene.h"

#include "scene/SceneChecks.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/version.h"

#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <set>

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
                fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                              "], got " + std::to_string(x));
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

    void vector(const char* key, glm::dvec3& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_array() || v->size() != 3)
                fail(key, "must be an array [x, y, z], got " + typeName(*v));
            for (int a = 0; a < 3; ++a) {
                if (!(*v)[a].is_number()) fail(key, "must hold numbers, got " + typeName((*v)[a]));
                out[a] = (*v)[a].get<double>();
                if (!std::isfinite(out[a])) fail(key, "must be finite");
            }
        }
    }

    void boolean(const char* key, bool& out)
    {
        if (const json* v = find(key)) {
            if (!v->is_boolean()) fail(key, "must be true or false, got " + typeName(*v));
            out = v->get<bool>();
        }
    }

    /// [first, last]: two non-negative integer levels, first <= last.
    void levels(const char* key, LodLevels& out)
    {
        if (const json* v = find(key)) {
            const char* form = "must be [first, last] with integer levels 0 <= first <= last";
            if (!v->is_array() || v->size() != 2)
                fail(key, std::string(form) + ", got " + typeName(*v));
            for (const json& level : *v) {
                if (!level.is_number_integer())
                    fail(key, std::string(form) + ", got " + level.dump());
            }
            const long long first = (*v)[0].get<long long>(), last = (*v)[1].get<long long>();
            if (first < 0 || last < first || last > INT_MAX)
                fail(key, std::string(form) + ", got " + v->dump());
            out = LodLevels{true, int(first), int(last)};
        }
    }

    /// True when the object has key.
    bool has(const char* key) const { return mObject.contains(key); }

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
        const std::string where =
            key.empty() ? (mPath.empty() ? "the scene" : mPath) : path(key.c_str());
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

/// Whether key is one of the volume settings (a top-level key of a scene).
bool isVolumeKey(const std::string& key)
{
    VolumeSettings v;
    bool found = false;
    visitParams(v, [&](const ParamInfo& info, const auto&) { found = found || key == info.key; });
    return found;
}

/// Reads each visited parameter from its key, when present.
struct JsonRead {
    Reader& r;

    void operator()(const ParamInfo& i, double& v) { r.number(i.key, v); }
    void operator()(const ParamInfo& i, int& v)
    {
        const bool ranged = i.range.kind == ParamRange::Closed;
        r.integer(i.key, v, ranged ? long(i.range.lo) : INT_MIN,
                  ranged ? long(i.range.hi) : INT_MAX);
    }
    void operator()(const ParamInfo& i, uint32_t& v) { r.seed(i.key, v); }
    void operator()(const ParamInfo& i, bool& v) { r.boolean(i.key, v); }
    void operator()(const ParamInfo& i, std::string& v) { r.string(i.key, v); }
    void operator()(const ParamInfo& i, LodLevels& v) { r.levels(i.key, v); }
    /// Only when present: absent is Default (not given), which no name parses to.
    void operator()(const ParamInfo& i, NanoEncoding& v)
    {
        std::string name;
        r.string(i.key, name);
        if (r.has(i.key)) named(r, i.key, [&] { parseParam(name, v); });
    }
    void operator()(const ParamInfo& i, glm::dvec3& v) { r.vector(i.key, v); }
    template <typename Named>
    void operator()(const ParamInfo& i, Named& v)
    {
        std::string name = paramName(v);
        r.string(i.key, name);
        named(r, i.key, [&] { parseParam(name, v); });
    }
};

/// Writes each visited parameter under its key.
struct JsonWrite {
    json& out;

    /// Levels only when enabled, so scenes without them read and write as before.
    void operator()(const ParamInfo& i, const LodLevels& v)
    {
        if (i.written && v.enabled) out[i.key] = json::array({v.first, v.last});
    }

    template <typename T>
    void operator()(const ParamInfo& i, const T& v)
    {
        if (!i.written) return;
        // A NanoVDB type only when given, likewise.
        if constexpr (std::is_same_v<T, NanoEncoding>) {
            if (v == NanoEncoding::Default) return;
        }
        if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>)
            out[i.key] = v;
        else if constexpr (std::is_same_v<T, glm::dvec3>)
            out[i.key] = {v.x, v.y, v.z};
        else
            out[i.key] = paramName(v);
    }
};

/// Reads the section key of the scene into params, if present.
template <typename P>
void readSection(Reader& r, const char* key, P& params)
{
    if (const json* section = r.object(key)) {
        Reader sr(*section, key);
        visitParams(params, JsonRead{sr});
        sr.finish();
    }
}

void readFieldSection(Reader& r, FieldVolumeParams& p)
{
    if (const json* f = r.object("field")) {
        Reader fr(*f, "field");
        const bool biasGiven = f->contains("octave_bias"), omegaGiven = f->contains("omega");
        visitParams(p, JsonRead{fr});
        applyFieldDefaults(p, biasGiven, omegaGiven);
        visitMappingParams(p, JsonRead{fr});
        fr.finish();
    }
}

std::string notValidJson(const json::exception& e)
{
    // parse_error, or out_of_range for a number beyond double ("1e400"); the message quotes the
    // input, so it is clipped and made printable.
    std::string what = e.what();
    if (what.size() > 200) what = what.substr(0, 200) + "...";
    for (char& c : what)
        if ((unsigned char)c < 0x20 || (unsigned char)c >= 0x7f) c = '?';
    return "scene: not valid JSON: " + what;
}

}  // namespace

// -------------------------------------------------------------------------------------------------

Scene parseScene(const std::string& text)
{
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {
        throw ValueError(notValidJson(e));
    }
    Scene s;
    Reader r(doc, "");
    std::string generator;  // informational: which version wrote the scene
    r.string("generator", generator);
    std::string command = volumeKindName(s.kind());
    r.string("command", command);
    visitParams(s.volume, JsonRead{r});
    if (command != "cloud" && command != "marble" && command != "field" &&
        command != "cloudscape") {
        r.fail("command", "must be \"cloud\", \"marble\", \"field\" or \"cloudscape\", got \"" +
                              command + "\"");
    }
    // Every section present is read and checked; the command's is the scene's.
    CloudParams cloud;
    MarbleVolumeParams marble;
    FieldVolumeParams field;
    CloudscapeParams cloudscape;
    readSection(r, "cloud", cloud);
    readSection(r, "marble", marble);
    readFieldSection(r, field);
    readSection(r, "cloudscape", cloudscape);
    r.finish();
    if (command == "cloud")
        s.params = cloud;
    else if (command == "marble")
        s.params = marble;
    else if (command == "cloudscape")
        s.params = cloudscape;
    else
        s.params = field;
    try {
        detail::validateParsedScene(s);
    } catch (const ParamError& e) {
        // A volume key (top level) is named as itself, a parameter by the command's section.
        if (isVolumeKey(e.key())) r.fail(e.key(), e.problem());
        r.fail(command, std::string("is invalid: ") + e.what());
    } catch (const ValueError& e) {
        r.fail(command, std::string("is invalid: ") + e.what());
    }
    return s;
}

std::string sceneToJson(const Scene& scene)
{
    Scene s = scene;
    json doc{{"generator", std::string("vdbnoise ") + kVersionString},
             {"command", volumeKindName(s.kind())}};
    visitParams(s.volume, JsonWrite{doc});
    json section;
    if (CloudParams* cloud = std::get_if<CloudParams>(&s.params))
        visitParams(*cloud, JsonWrite{section});
    if (MarbleVolumeParams* m = std::get_if<MarbleVolumeParams>(&s.params))
        visitParams(*m, JsonWrite{section});
    if (CloudscapeParams* c = std::get_if<CloudscapeParams>(&s.params))
        visitParams(*c, JsonWrite{section});
    if (FieldVolumeParams* field = std::get_if<FieldVolumeParams>(&s.params)) {
        // The mapping is written resolved: NaN (the natural range) as its values.
        if (!isCurl(field->noise)) {
            const Interval natural = defaultFieldRange(*field, sceneVoxelSize(s.volume));
            if (std::isnan(field->low)) field->low = natural.lo;
            if (std::isnan(field->high)) field->high = natural.hi;
        }
        visitParams(*field, JsonWrite{section});
        visitMappingParams(*field, JsonWrite{section});
        if (isCurl(field->noise)) section.erase("low"), section.erase("high");
    }
    doc[volumeKindName(s.kind())] = section;
    return doc.dump();
}

}  // namespace vdbnoise
