#include "vdbnoise/vdb/Merge.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Bricks.h"
#include "vdbnoise/vdb/Io.h"
#include "vdbnoise/vdb/VdbFile.h"

#include "vdbnoise/vdb/Nano.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>

#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <map>
#include <sstream>

namespace vdbnoise {

namespace {

/// Grid types a brick may hold (what the sampler and scenes write, and a few more).
using MergeGridTypes = openvdb::TypeList<openvdb::FloatGrid, openvdb::DoubleGrid,
                                         openvdb::Int32Grid, openvdb::Int64Grid, openvdb::Vec3SGrid,
                                         openvdb::Vec3DGrid, openvdb::BoolGrid, openvdb::MaskGrid>;

std::string stringMeta(const openvdb::GridBase& grid, const char* name)
{
    const auto m = grid.getMetadata<openvdb::StringMetadata>(name);
    return m ? m->value() : std::string();
}

/// The scene a grid stores (meta::kParameters) as a JSON object; empty when it is not one.
nlohmann::json storedScene(const openvdb::GridBase& grid)
{
    nlohmann::json scene =
        nlohmann::json::parse(stringMeta(grid, meta::kParameters), nullptr, false);
    return scene.is_object() ? scene : nlohmann::json::object();
}

/// What every grid of one part says about its brick.
struct PartInfo {
    Brick brick;
    std::string scene, generator;
};

PartInfo describePart(const std::string& path, const openvdb::GridPtrVec& grids)
{
    if (grids.empty()) throw ValueError("'" + path + "' holds no grids; it is not a brick");
    PartInfo info;
    for (size_t i = 0; i < grids.size(); ++i) {
        const openvdb::GridBase& g = *grids[i];
        const std::string generator = stringMeta(g, meta::kGenerator);
        if (generator.empty()) {
            throw ValueError("'" + path + "' is not vdbnoise output (grid '" + g.getName() +
                             "' has no " + meta::kGenerator + ")");
        }
        const std::string brick = stringMeta(g, meta::kBrick);
        if (brick.empty()) {
            throw ValueError("'" + path + "' is not a brick (grid '" + g.getName() + "' has no " +
                             meta::kBrick + "); write parts with --brick K/N");
        }
        const std::string scene = stringMeta(g, meta::kParameters);
        if (scene.empty()) {
            throw ValueError("'" + path + "' carries no scene (" + meta::kParameters + ")");
        }
        Brick b;
        try {
            b = parseBrick(brick);
        } catch (const ValueError& e) {
            throw ValueError("'" + path + "': " + e.what());
        }
        if (i == 0) {
            info = {b, scene, generator};
        } else if (brickName(b) != brickName(info.brick) || scene != info.scene ||
                   generator != info.generator) {
            throw ValueError("'" + path + "': its grids disagree about their brick or scene");
        }
    }
    return info;
}

/// Throws unless part has the grids of first: same names, types and transforms, in order.
void checkSameGrids(const std::string& firstPath, const openvdb::GridPtrVec& first,
                    const std::string& path, const openvdb::GridPtrVec& part)
{
    const auto names = [](const openvdb::GridPtrVec& grids) {
        std::string s;
        for (const auto& g : grids) s += (s.empty() ? "" : ", ") + g->getName() + ":" + g->type();
        return s;
    };
    bool same = first.size() == part.size();
    for (size_t i = 0; same && i < first.size(); ++i) {
        same = first[i]->getName() == part[i]->getName() && first[i]->type() == part[i]->type();
    }
    if (!same) {
        throw ValueError("'" + path + "' has grids [" + names(part) + "], '" + firstPath +
                         "' has [" + names(first) + "]");
    }
    for (size_t i = 0; i < first.size(); ++i) {
        if (first[i]->transform() != part[i]->transform()) {
            throw ValueError("'" + path + "' grid '" + part[i]->getName() +
                             "' has another transform than in '" + firstPath + "'");
        }
    }
}

/// Moves the nodes of part's tree into into's (disjoint bricks: no voxel is combined).
void stealInto(openvdb::GridBase& into, openvdb::GridBase& part)
{
    const bool known = into.apply<MergeGridTypes>([&](auto& grid) {
        using GridT = typename std::decay<decltype(grid)>::type;
        grid.tree().merge(static_cast<GridT&>(part).tree(), openvdb::MERGE_ACTIVE_STATES);
    });
    if (!known)
        throw ValueError("cannot merge grid '" + into.getName() + "' of type " + into.type());
}

void pruneGrid(openvdb::GridBase& grid)
{
    grid.apply<MergeGridTypes>([](auto& g) { openvdb::tools::prune(g.tree()); });
}

bool sameFile(const std::string& a, const std::string& b)
{
    struct stat sa, sb;
    return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

}  // namespace

namespace {

/// Merges the parts into grids ready to write to output (checked first: not a part, writable).
openvdb::GridPtrVec mergeParts(const std::vector<std::string>& paths, const std::string& output)
{
    if (paths.empty()) throw ValueError("merge needs at least one part");
    for (const std::string& p : paths) {
        if (sameFile(p, output))
            throw ValueError("the output '" + output + "' is one of the parts");
    }
    checkWritable(output);
    openvdb::initialize();

    openvdb::GridPtrVec merged;
    PartInfo first;
    std::map<int, std::string> seen;  // brick index → its file
    for (const std::string& path : paths) {
        openvdb::GridPtrVecPtr grids = readVdb(path);
        const PartInfo info = describePart(path, *grids);
        if (merged.empty()) {
            first = info;
            merged = *grids;
        } else {
            if (info.scene != first.scene || info.generator != first.generator) {
                throw ValueError("'" + path + "' is from another scene than '" + paths[0] +
                                 "' (their " + meta::kParameters + " or " + meta::kGenerator +
                                 " differ)");
            }
            if (info.brick.count != first.brick.count) {
                throw ValueError("'" + path + "' is brick " + brickName(info.brick) + ", '" +
                                 paths[0] + "' is brick " + brickName(first.brick) +
                                 ": the brick counts differ");
            }
            checkSameGrids(paths[0], merged, path, *grids);
        }
        const auto [it, fresh] = seen.emplace(info.brick.index, path);
        if (!fresh) {
            throw ValueError("brick " + brickName(info.brick) + " is given twice: '" + it->second +
                             "' and '" + path + "'");
        }
        if (seen.size() > 1) {
            for (size_t i = 0; i < merged.size(); ++i) stealInto(*merged[i], *(*grids)[i]);
        }
    }
    if (int(seen.size()) != first.brick.count) {
        std::ostringstream m;
        m << "missing bricks of " << first.brick.count << ":";
        int listed = 0;
        for (int k = 0; k < first.brick.count && listed < 10; ++k) {
            if (!seen.count(k)) m << (listed++ ? ", " : " ") << k;
        }
        if (first.brick.count - int(seen.size()) > listed) m << ", ...";
        throw ValueError(m.str());
    }

    for (const auto& grid : merged) {
        pruneGrid(*grid);
        grid->removeMeta(meta::kBrick);
        grid->removeMeta(meta::kStats);
    }
    return merged;
}

}  // namespace

void mergeBricks(const std::vector<std::string>& paths, const std::string& output,
                 const WriteOptions& options, const std::optional<NanoOptions>& nanoGiven)
{
    const openvdb::GridPtrVec merged = mergeParts(paths, output);
    const openvdb::GridCPtrVec grids(merged.begin(), merged.end());
    if (isNvdbPath(output)) {
        // A volume written at once refuses half floats for .nvdb; its bricks do the same. The
        // scene's nano type (kept by bricks written as .vdb) is the merged file's by default.
        NanoOptions nano = nanoGiven.value_or(NanoOptions{});
        for (const auto& grid : merged) {
            const nlohmann::json scene = storedScene(*grid);
            const auto half = scene.find("half");
            if (half != scene.end() && half->is_boolean() && half->get<bool>()) {
                throw ValueError(
                    "the parts are stored as half floats, which a .nvdb does not "
                    "take: write the bricks without --half (and give merge "
                    "--nano-type fp16 for 16-bit values)");
            }
            const auto type = scene.find("nano_type");
            if (!nanoGiven && type != scene.end() && type->is_string()) {
                try {
                    nano.type = parseNanoType(type->get<std::string>());
                } catch (const ValueError& e) {
                    throw ValueError("the parts' scene: nano_type: " + std::string(e.what()));
                }
            }
        }
        writeNvdb(output, grids, nano);
        return;
    }
    // The stored scene says how the merged file is stored, so that it makes this file again.
    for (const auto& grid : merged) {
        nlohmann::json scene = storedScene(*grid);
        if (scene.empty()) continue;
        scene["half"] = options.halfFloat;
        scene["compression"] = compressionName(options.compression);
        scene.erase("nano_type");  // the whole's, had it been a .nvdb
        grid->insertMeta(meta::kParameters, openvdb::StringMetadata(scene.dump()));
    }
    writeVdb(output, grids, options);
}

}  // namespace vdbnoise
