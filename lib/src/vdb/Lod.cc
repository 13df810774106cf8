#include "vdbnoise/vdb/Lod.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/vdb/Io.h"

#include <openvdb/util/NullInterrupter.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

namespace vdbnoise {

namespace {

/// A non-negative decimal integer, the whole of text; -1 when it is not one.
int parseLevel(const std::string& text)
{
    if (text.empty() || text.size() > 4) return -1;
    int v = 0;
    for (const char c : text) {
        if (c < '0' || c > '9') return -1;
        v = 10 * v + (c - '0');
    }
    return v;
}

/// The interrupter of one level of a pyramid: the level's percent mapped into its share
/// [lo, hi] of the whole, one start and one end for all the levels.
class LevelProgress final : public openvdb::util::NullInterrupter {
public:
    LevelProgress(openvdb::util::NullInterrupter* whole, double lo, double hi, bool first,
                  bool last)
        : mWhole(whole), mLo(lo), mHi(hi), mFirst(first), mLast(last)
    {}

    void start(const char* name) override
    {
        if (mFirst) mWhole->start(name);
    }
    void end() override
    {
        if (mLast) mWhole->end();
    }
    bool wasInterrupted(int percent) override
    {
        if (percent < 0) return mWhole->wasInterrupted(percent);
        return mWhole->wasInterrupted(int(mLo + (mHi - mLo) * std::min(percent, 100) / 100.0));
    }

private:
    openvdb::util::NullInterrupter* mWhole;
    double mLo, mHi;
    bool mFirst, mLast;
};

/// floor(a / b) for b > 0.
int64_t floorDiv(int64_t a, int64_t b)
{
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace

LodRange parseLodRange(const std::string& text)
{
    const size_t dash = text.find('-', 1);
    const std::string a = text.substr(0, dash),
                      b = dash == std::string::npos ? a : text.substr(dash + 1);
    const int first = parseLevel(a), last = parseLevel(b);
    if (first < 0 || last < 0) {
        throw ValueError("LOD range '" + text +
                         "' is not A-B or A with non-negative integer levels (e.g. 0-3)");
    }
    if (last < first) {
        throw ValueError("LOD range '" + text + "' is reversed: level " + std::to_string(last) +
                         " < " + std::to_string(first));
    }
    return {first, last};
}

void checkLodRange(const LodRange& range, const SamplerSettings& level0)
{
    if (range.first < 0 || range.last < 0) {
        throw ValueError("LOD level " + std::to_string(std::min(range.first, range.last)) +
                         " is negative");
    }
    if (range.last < range.first) {
        throw ValueError("LOD range " + std::to_string(range.first) + "-" +
                         std::to_string(range.last) + " is reversed");
    }
    if (range.last > kMaxLodLevel) {
        throw ValueError("LOD level " + std::to_string(range.last) + " exceeds the deepest level " +
                         std::to_string(kMaxLodLevel));
    }
    const openvdb::Coord dim = level0.domain.dim();
    const int64_t extent = std::max({int64_t(dim.x()), int64_t(dim.y()), int64_t(dim.z())});
    if ((int64_t(1) << range.last) > extent) {
        std::ostringstream m;
        m << "LOD level " << range.last
          << " is coarser than one voxel over the domain (its voxels are "
          << (int64_t(1) << range.last) << " level-0 voxels wide, the domain " << extent << ")";
        throw ValueError(m.str());
    }
    const double size = std::ldexp(level0.voxelSize, range.last);
    if (!std::isfinite(size)) {
        throw ValueError("LOD level " + std::to_string(range.last) +
                         " has a voxel size out of range");
    }
}

std::string lodGridName(const std::string& name, int level)
{
    return name + "_level_" + std::to_string(level);
}

SamplerSettings lodLevelSettings(const SamplerSettings& level0, int level)
{
    SamplerSettings s = level0;
    if (level <= 0) return s;
    const int64_t scale = int64_t(1) << level;
    s.voxelSize = std::ldexp(level0.voxelSize, level);
    // Centre of voxel 0 fixed: origin + h/2 = origin_K + 2^K·h/2.
    s.origin = level0.origin + 0.5 * level0.voxelSize - 0.5 * s.voxelSize;
    // Level-0 voxel j spans [j − ½, j + ½] in level-0 centre units; coarse voxel i spans
    // [2^K·i − 2^(K−1), 2^K·i + 2^(K−1)]. Round outward: the coarse voxels holding the box's ends.
    const int64_t half = scale / 2;
    openvdb::Coord lo, hi;
    for (int a = 0; a < 3; ++a) {
        // lo: largest i with 2^K·i − 2^(K−1) ≤ min − ½, i.e. 2^K·i ≤ min − ½ + 2^(K−1); in
        // half-voxel units to stay integral.
        const int64_t mn = level0.domain.min()[a], mx = level0.domain.max()[a];
        lo[a] = int(floorDiv(2 * mn - 1 + 2 * half, 2 * scale));
        // hi: smallest i with 2^K·i + 2^(K−1) ≥ max + ½.
        hi[a] = int(-floorDiv(-(2 * mx + 1 - 2 * half), 2 * scale));
    }
    s.domain = openvdb::CoordBBox(lo, hi);
    return s;
}

LodProgress::LodProgress(openvdb::util::NullInterrupter* whole, const LodRange& range)
    : mFirst(range.first)
{
    if (!whole) return;
    // Each level's share: a sparse volume's work lies on its surface, about a quarter of the
    // level before it.
    double total = 0;
    for (int k = range.first; k <= range.last; ++k) total += std::ldexp(1.0, -2 * k);
    double done = 0;
    for (int k = range.first; k <= range.last; ++k) {
        const double share = std::ldexp(1.0, -2 * k) / total;
        mLevels.push_back(std::make_unique<LevelProgress>(whole, 100 * done,
                                                          100 * std::min(1.0, done + share),
                                                          k == range.first, k == range.last));
        done += share;
    }
}

LodProgress::~LodProgress() = default;

openvdb::util::NullInterrupter* LodProgress::level(int k) const
{
    const size_t i = size_t(k - mFirst);
    return i < mLevels.size() ? mLevels[i].get() : nullptr;
}

std::vector<LodLevel> sampleLod(const Field& field, const SamplerSettings& level0,
                                const LodRange& range, const std::string& name)
{
    checkLodRange(range, level0);
    std::vector<LodLevel> levels;
    const LodProgress progress(level0.interrupter, range);
    for (int k = range.first; k <= range.last; ++k) {
        SamplerSettings s = lodLevelSettings(level0, k);
        s.interrupter = progress.level(k);
        LodLevel level;
        level.level = k;
        level.grid = sampleField(field, s, &level.stats);
        level.grid->setName(lodGridName(name, k));
        level.grid->insertMeta(meta::kOctaves,
                               openvdb::DoubleMetadata(field.octavesUsed(s.voxelSize)));
        level.grid->insertMeta(meta::kLodLevel, openvdb::Int64Metadata(k));
        level.grid->insertMeta(meta::kVoxelSize, openvdb::DoubleMetadata(s.voxelSize));
        levels.push_back(std::move(level));
    }
    return levels;
}

}  // namespace vdbnoise
