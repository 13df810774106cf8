// The text and JSON forms of GridInfo (vdbnoise info): numbers, vectors, sizes and the
// metadata vdbnoise writes.

#include "vdbnoise/vdb/VdbFile.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace vdbnoise {

namespace {

// ---- formatting -----------------------------------------------------------------------------

std::string number(double v)
{
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", v);
    return text;
}

template <typename VecT>
std::string vec3Text(const VecT& v)
{
    return "[" + number(v[0]) + ", " + number(v[1]) + ", " + number(v[2]) + "]";
}

std::string bytesText(openvdb::Index64 bytes)
{
    const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    double v = double(bytes);
    int u = 0;
    while (v >= 1024.0 && u < 4) v /= 1024.0, ++u;
    char text[48];
    std::snprintf(text, sizeof(text), u == 0 ? "%.0f %s" : "%.3g %s", v, units[u]);
    return text;
}

/// A metadata value as info's text shows it (reals as number() does).
std::string metaText(const std::variant<int64_t, double, std::string>& value)
{
    if (const auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
    if (const auto* d = std::get_if<double>(&value)) return number(*d);
    return std::get<std::string>(value);
}

/// A metadata JSON string as a JSON value, or the string itself when it does not parse.
nlohmann::ordered_json embeddedJson(const std::string& text)
{
    nlohmann::ordered_json value = nlohmann::ordered_json::parse(text, nullptr, false);
    if (value.is_discarded()) return text;
    return value;
}

}  // namespace

std::string gridInfoJson(const std::string& path, const std::vector<GridInfo>& grids, int indent)
{
    using Json = nlohmann::ordered_json;
    const auto optional = [](const std::optional<double>& v) {
        return v ? Json(*v) : Json(nullptr);
    };
    const auto vec3 = [](const auto& v) { return Json::array({v[0], v[1], v[2]}); };
    Json list = Json::array();
    for (const GridInfo& g : grids) {
        Json j;
        j["name"] = g.name;
        j["type"] = g.valueType;
        j["class"] = g.gridClass;
        j["vector"] = g.isVector;
        j["voxel_size"] = vec3(g.voxelSize);
        j["active_voxel_count"] = g.activeVoxelCount;
        j["active_tile_count"] = g.activeTileCount;
        j["leaf_count"] = g.leafCount;
        if (g.indexBBox.empty()) {
            j["index_bbox"] = nullptr;
            j["world_bbox"] = nullptr;
        } else {
            j["index_bbox"] = {{"min", vec3(g.indexBBox.min())}, {"max", vec3(g.indexBBox.max())}};
            j["world_bbox"] = {{"min", vec3(g.worldBBox.min())}, {"max", vec3(g.worldBBox.max())}};
        }
        j["values_of"] = g.isVector ? "magnitude" : "value";
        j["min"] = optional(g.minValue);
        j["max"] = optional(g.maxValue);
        j["mean"] = optional(g.meanValue);
        j["memory_bytes"] = g.memoryBytes;
        Json ours = Json::object();
        if (g.generator) ours["generator"] = *g.generator;
        if (g.seed) ours["seed"] = *g.seed;
        if (g.octaves) ours["octaves"] = *g.octaves;
        if (g.parametersJson) ours["parameters"] = embeddedJson(*g.parametersJson);
        if (g.statsJson) ours["stats"] = embeddedJson(*g.statsJson);
        for (const auto& entry : g.otherMeta)
            std::visit([&](const auto& v) { ours[entry.first] = v; }, entry.second);
        j["vdbnoise"] = ours;
        list.push_back(j);
    }
    Json doc;
    doc["file"] = path;
    doc["grids"] = list;
    return doc.dump(indent, ' ', false, Json::error_handler_t::replace);
}

std::string gridInfoText(const std::string& path, const std::vector<GridInfo>& grids)
{
    std::ostringstream out;
    out << path << ": " << grids.size() << (grids.size() == 1 ? " grid" : " grids") << "\n";
    for (const GridInfo& g : grids) {
        const bool uniform = g.voxelSize[0] == g.voxelSize[1] && g.voxelSize[1] == g.voxelSize[2];
        out << "  " << g.name << ": " << g.valueType << ", " << g.gridClass << ", voxel size "
            << (uniform ? number(g.voxelSize[0]) : vec3Text(g.voxelSize)) << "\n";
        out << "    active voxels " << g.activeVoxelCount << " (" << g.leafCount << " leaves, "
            << g.activeTileCount << " active tiles), memory " << bytesText(g.memoryBytes) << "\n";
        if (g.indexBBox.empty()) {
            out << "    no active voxels\n";
        } else {
            const openvdb::Coord dim = g.indexBBox.dim();
            out << "    index bbox " << vec3Text(g.indexBBox.min()) << " -> "
                << vec3Text(g.indexBBox.max()) << " (" << dim[0] << " x " << dim[1] << " x "
                << dim[2] << ")\n";
            out << "    world bbox " << vec3Text(g.worldBBox.min()) << " -> "
                << vec3Text(g.worldBBox.max()) << "\n";
        }
        if (g.minValue) {
            out << "    " << (g.isVector ? "|value|" : "value") << " min " << number(*g.minValue)
                << ", max " << number(*g.maxValue) << ", mean " << number(*g.meanValue) << "\n";
        }
        std::string ours;
        if (g.generator) ours += "generator '" + *g.generator + "'";
        if (g.seed)
            ours += (ours.empty() ? "" : ", ") + std::string("seed ") + std::to_string(*g.seed);
        if (g.octaves)
            ours += (ours.empty() ? "" : ", ") + std::string("octaves ") + number(*g.octaves);
        for (const auto& [name, value] : g.otherMeta) {
            std::string label = name;
            for (char& c : label)
                if (c == '_') c = ' ';
            ours += (ours.empty() ? "" : ", ") + label + " " + metaText(value);
        }
        if (!ours.empty()) out << "    " << ours << "\n";
        if (g.parametersJson) out << "    parameters " << *g.parametersJson << "\n";
        if (g.statsJson) out << "    stats " << *g.statsJson << "\n";
    }
    return out.str();
}

}  // namespace vdbnoise
