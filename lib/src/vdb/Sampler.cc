#include "vdbnoise/vdb/Sampler.h"

#include "vdbnoise/Errors.h"
#include "vdbnoise/detail/LeafKernels.h"

#include <openvdb/tools/Prune.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

namespace vdbnoise {

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using FloatTree = openvdb::FloatTree;
using LeafT = FloatTree::LeafNodeType;
using Internal1 = FloatTree::RootNodeType::ChildNodeType::ChildNodeType;  // 128³
using Internal2 = FloatTree::RootNodeType::ChildNodeType;                 // 4096³

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr int kDim[3] = {int(LeafT::DIM), int(Internal1::DIM), int(Internal2::DIM)};

/// A region of the tree: an aligned node box at a level (0 leaf, 1 and 2 internal).
struct Region {
    Coord origin;
    int level;
};

/// A constant region to write as a tile (level ≥ 1) or a filled leaf (level 0).
struct Tile {
    Region region;
    float value;
};

/// The result of classifying one region by its bound.
enum class Verdict { Empty, Constant, Descend };

/// Runs f(i) for i in [0, n), on TBB threads when threaded; f must not depend on the order.
template <typename F>
void forEachIndex(size_t n, bool threaded, size_t grain, F&& f)
{
    const auto work = [&](const tbb::blocked_range<size_t>& range) {
        for (size_t i = range.begin(); i != range.end(); ++i) f(i);
    };
    if (threaded) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain), work);
    } else {
        work(tbb::blocked_range<size_t>(0, n));
    }
}

class Walker {
public:
    /// blocks: the sorted 128³ block origins to sample (nullptr: all).
    Walker(const Field& field, const SamplerSettings& s, const std::vector<Coord>* blocks)
        : mField(field), mS(s), mBlocks(blocks), mLattice{s.origin, s.voxelSize}
    {}

    /// True when the region (level ≤ 1) lies in a selected 128³ block.
    bool selected(const Region& r) const
    {
        if (!mBlocks) return true;
        return std::binary_search(mBlocks->begin(), mBlocks->end(), r.origin & ~(kDim[1] - 1));
    }

    /// World position of the centre of voxel ijk.
    glm::dvec3 world(const Coord& ijk) const
    {
        return {mLattice.centre(ijk.x(), 0), mLattice.centre(ijk.y(), 1),
                mLattice.centre(ijk.z(), 2)};
    }

    CoordBBox clip(const Region& r) const
    {
        CoordBBox box(r.origin, r.origin.offsetBy(kDim[r.level] - 1));
        box.intersect(mS.domain);
        return box;
    }

    /// Leaf slots of the domain that a clipped box overlaps.
    static uint64_t leafSlots(const CoordBBox& clipped)
    {
        const Coord lo = clipped.min() >> 3, hi = clipped.max() >> 3;
        return uint64_t(hi.x() - lo.x() + 1) * uint64_t(hi.y() - lo.y() + 1) *
               uint64_t(hi.z() - lo.z() + 1);
    }

    /// The field's bound over the voxel centres of a clipped box. Only whether values pass the
    /// cutoff matters, and exact values (tiles) above it.
    Interval cutoffBound(const CoordBBox& clipped) const
    {
        const Box box{world(clipped.min()), world(clipped.max()), &mLattice};
        return mField.boundIn(box, mS.voxelSize, Interval{double(mS.cutoff), kInfinity});
    }

    Verdict classify(const Region& r, float& value) const
    {
        const CoordBBox clipped = clip(r);
        if (clipped.empty()) return Verdict::Empty;
        const Interval b = cutoffBound(clipped);
        if (b.hi <= double(mS.cutoff)) return Verdict::Empty;
        const bool whole = clipped == CoordBBox(r.origin, r.origin.offsetBy(kDim[r.level] - 1));
        if (whole && b.lo == b.hi && std::isfinite(b.lo)) {
            value = float(b.lo);
            if (float(b.lo) == b.lo) return Verdict::Constant;
        }
        return Verdict::Descend;
    }

    /// Whether the bound of a clipped box proves every value in it at or below the cutoff.
    bool provedEmpty(const CoordBBox& clipped) const
    {
        return cutoffBound(clipped).hi <= double(mS.cutoff);
    }

    /// The children of parent (level ≥ 1) by their bounds, into kids, tiles and skipped (leaf
    /// slots). A 128³ node is first split into blocks of kBlock³ voxels: a block whose bound
    /// proves every value at or below the cutoff skips its leaves' bounds all at once. The grid is
    /// the same (none of the block's voxels would be kept); fewer leaves are evaluated.
    void classifyChildren(const Region& parent, std::vector<Region>& kids, std::vector<Tile>& tiles,
                          uint64_t& skipped) const
    {
        constexpr int kBlock = 32;
        const int child = parent.level - 1, step = kDim[child];
        const CoordBBox clipped = clip(parent);
        const int blockStep = child == 0 ? kBlock : kDim[parent.level];
        const Coord bLo = clipped.min() & ~(blockStep - 1), bHi = clipped.max() & ~(blockStep - 1);
        for (int bx = bLo.x(); bx <= bHi.x(); bx += blockStep)
            for (int by = bLo.y(); by <= bHi.y(); by += blockStep)
                for (int bz = bLo.z(); bz <= bHi.z(); bz += blockStep) {
                    const Coord o(bx, by, bz);
                    CoordBBox block(o, o.offsetBy(blockStep - 1));
                    block.intersect(clipped);
                    if (child == 0 && provedEmpty(block)) {
                        skipped += leafSlots(block);
                        continue;
                    }
                    const Coord lo = block.min() & ~(step - 1), hi = block.max() & ~(step - 1);
                    for (int x = lo.x(); x <= hi.x(); x += step)
                        for (int y = lo.y(); y <= hi.y(); y += step)
                            for (int z = lo.z(); z <= hi.z(); z += step) {
                                const Region r{Coord(x, y, z), child};
                                if (child == 1 && !selected(r)) continue;
                                float value = 0;
                                switch (classify(r, value)) {
                                    case Verdict::Empty: skipped += leafSlots(clip(r)); break;
                                    case Verdict::Constant: tiles.push_back({r, value}); break;
                                    case Verdict::Descend: kids.push_back(r); break;
                                }
                            }
                }
    }

    /// Classifies the children of parents (level ≥ 1) in parallel; keeps the order.
    std::vector<Region> descend(const std::vector<Region>& parents, std::vector<Tile>& tiles,
                                uint64_t& skipped) const
    {
        std::vector<std::vector<Region>> kids(parents.size());
        std::vector<std::vector<Tile>> kidTiles(parents.size());
        std::vector<uint64_t> kidSkipped(parents.size(), 0);
        forEachIndex(parents.size(), mS.threaded, 1, [&](size_t p) {
            classifyChildren(parents[p], kids[p], kidTiles[p], kidSkipped[p]);
        });
        std::vector<Region> out;
        for (size_t p = 0; p < parents.size(); ++p) {
            out.insert(out.end(), kids[p].begin(), kids[p].end());
            tiles.insert(tiles.end(), kidTiles[p].begin(), kidTiles[p].end());
            skipped += kidSkipped[p];
        }
        return out;
    }

    /// Evaluates one leaf into a new LeafNode; nullptr when no voxel is active. A leaf inside the
    /// domain whose voxels are all active with one value (the saturated interior the bounds could
    /// not prove) is not allocated: its value goes to uniform, and prune would have made it that
    /// tile.
    LeafT* evaluateLeaf(const Coord& origin, std::optional<float>& uniform) const
    {
        // Only values above the cutoff are kept, so fractals may stop early (evaluateLeafAbove).
        const LeafPoints points{world(origin), mS.voxelSize, &mLattice};
        const CoordBBox leafBox(origin, origin.offsetBy(LeafT::DIM - 1));
        const bool inside = mS.domain.isInside(leafBox);
        if (inside) {
            // Buffer and value mask straight from the field (the same test as the loop below),
            // which writes every voxel and mask word. Most leaves evaluated keep no voxel: their
            // node stays the thread's spare for the next leaf instead of being freed.
            thread_local std::unique_ptr<LeafT> spare;
            if (!spare) spare = std::make_unique<LeafT>(origin, 0.0f, false);
            spare->setOrigin(origin);
            uint64_t words[LeafT::NodeMaskType::WORD_COUNT];
            float* buffer = spare->buffer().data();
            const int kept = mField.evaluateLeafPacked(points, mS.cutoff, buffer, words);
            if (kept == 0) return nullptr;
            // The same bits (prune takes a median: of +0 and −0 mixed, either).
            if (kept == kLeafVoxels && std::all_of(buffer, buffer + kLeafVoxels, [&](float v) {
                    return std::memcmp(&v, buffer, sizeof v) == 0;
                })) {
                uniform = buffer[0];
                return nullptr;
            }
            auto& mask = spare->getValueMask();
            for (openvdb::Index w = 0; w < LeafT::NodeMaskType::WORD_COUNT; ++w) {
                mask.template getWord<openvdb::Index64>(w) = words[w];
            }
            return spare.release();
        }
        double values[kLeafVoxels];
        mField.evaluateLeafAbove(points, double(mS.cutoff), values);
        auto leaf = std::make_unique<LeafT>(origin, 0.0f, false);
        float* buffer = leaf->buffer().data();
        bool any = false;
        for (int n = 0; n < kLeafVoxels; ++n) {
            const float v = float(values[n]);
            if (!(v > mS.cutoff) || !std::isfinite(v)) continue;  // NaN and Inf stay background
            if (!inside && !mS.domain.isInside(origin.offsetBy(n >> 6, (n >> 3) & 7, n & 7))) {
                continue;
            }
            buffer[n] = v;
            leaf->setValueOn(openvdb::Index(n));
            any = true;
        }
        return any ? leaf.release() : nullptr;
    }

private:
    const Field& mField;
    const SamplerSettings& mS;
    const std::vector<Coord>* mBlocks;
    VoxelLattice mLattice;
};

/// The settings' blocks, checked (multiples of 128) and sorted.
std::vector<Coord> sortedBlocks(const SamplerSettings& s)
{
    std::vector<Coord> blocks = s.blocks.value_or(std::vector<Coord>());
    for (const Coord& b : blocks) {
        if ((b & ~(kDim[1] - 1)) != b) {
            std::ostringstream m;
            m << "sampler block " << b << " is not a multiple of " << kDim[1];
            throw ValueError(m.str());
        }
    }
    std::sort(blocks.begin(), blocks.end());
    blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
    return blocks;
}

/// The selected 128³ blocks (sorted) of a 4096³ region, as level-1 regions.
std::vector<Region> selectedChildren(const Region& r, const std::vector<Coord>& blocks)
{
    std::vector<Region> out;
    const Coord hi = r.origin.offsetBy(kDim[2] - 1);
    for (auto it = std::lower_bound(blocks.begin(), blocks.end(), r.origin); it != blocks.end();
         ++it) {
        if (it->x() > hi.x()) break;
        if (CoordBBox(r.origin, hi).isInside(*it)) out.push_back({*it, 1});
    }
    return out;
}

/// The 4096³ regions covering the domain that need descending; their constant ones go to tiles
/// (as tiles of their blocks when restricted), empty ones to skipped.
std::vector<Region> topRegions(const Walker& walker, const SamplerSettings& settings,
                               const std::vector<Coord>* restrictTo, std::vector<Tile>& tiles,
                               uint64_t& skipped)
{
    std::vector<Region> level2;
    const int step = kDim[2];
    const Coord lo = settings.domain.min() & ~(step - 1), hi = settings.domain.max() & ~(step - 1);
    const uint64_t count = uint64_t((int64_t(hi.x()) - lo.x()) / step + 1) *
                           uint64_t((int64_t(hi.y()) - lo.y()) / step + 1) *
                           uint64_t((int64_t(hi.z()) - lo.z()) / step + 1);
    if (count > (uint64_t(1) << 24)) {
        throw ValueError("the sampling domain spans " + std::to_string(count) +
                         " top-level nodes; it is too large to walk");
    }
    for (int64_t x = lo.x(); x <= hi.x(); x += step)
        for (int64_t y = lo.y(); y <= hi.y(); y += step)
            for (int64_t z = lo.z(); z <= hi.z(); z += step) {
                const Region r{Coord(int(x), int(y), int(z)), 2};
                // Restricted to blocks: a region without any is skipped, a constant one
                // becomes tiles of its blocks (the same voxels as the whole tile).
                std::vector<Region> parts;
                if (restrictTo && (parts = selectedChildren(r, *restrictTo)).empty()) continue;
                float value = 0;
                switch (walker.classify(r, value)) {
                    case Verdict::Empty: skipped += Walker::leafSlots(walker.clip(r)); break;
                    case Verdict::Constant:
                        if (!restrictTo) parts.push_back(r);
                        for (const Region& part : parts) tiles.push_back({part, value});
                        break;
                    case Verdict::Descend: level2.push_back(r); break;
                }
            }
    return level2;
}

void validateSettings(const SamplerSettings& s)
{
    if (!(std::isfinite(s.voxelSize) && s.voxelSize > 0)) {
        std::ostringstream m;
        m << "voxel size must be finite and > 0, got " << s.voxelSize;
        throw ValueError(m.str());
    }
    if (s.voxelSize < kMinVoxelSize) {
        std::ostringstream m;
        m << "voxel size " << s.voxelSize << " is below " << kMinVoxelSize
          << ", the smallest an OpenVDB transform can represent";
        throw ValueError(m.str());
    }
    if (!(std::isfinite(s.origin.x) && std::isfinite(s.origin.y) && std::isfinite(s.origin.z))) {
        throw ValueError("grid origin must be finite");
    }
    if (s.domain.empty()) throw ValueError("the sampling domain is empty");
    if (!std::isfinite(s.cutoff)) throw ValueError("cutoff must be finite");
}

std::string gib(uint64_t bytes)
{
    std::ostringstream m;
    m.precision(3);
    m << double(bytes) / double(1ull << 30) << " GiB";
    return m.str();
}

/// Calls the interrupter from worker threads at most every few leaves; remembers a cancel.
class Progress {
public:
    Progress(openvdb::util::NullInterrupter* i, uint64_t total) : mI(i), mTotal(total) {}

    bool cancelled() const { return mCancelled.load(std::memory_order_relaxed); }

    void step()
    {
        const uint64_t done = ++mDone;
        if (mI && (done % 64 == 0 || done == mTotal)) {
            if (mI->wasInterrupted(int(100 * done / std::max<uint64_t>(mTotal, 1))))
                mCancelled = true;
        }
    }

    /// Reports 100% when there was nothing to step through (step reports it otherwise).
    void finish()
    {
        if (mI && mTotal == 0 && mI->wasInterrupted(100)) mCancelled = true;
    }

private:
    openvdb::util::NullInterrupter* mI;
    uint64_t mTotal;
    std::atomic<uint64_t> mDone{0};
    std::atomic<bool> mCancelled{false};
};

}  // namespace

std::string SamplerStats::toJson() const
{
    std::ostringstream o;
    o.precision(17);
    o << "{\"voxels_in_domain\":" << voxelsInDomain << ",\"voxels_evaluated\":" << voxelsEvaluated
      << ",\"voxels_active\":" << voxelsActive << ",\"leaves_evaluated\":" << leavesEvaluated
      << ",\"leaves_skipped\":" << leavesSkipped << ",\"leaves_uniform\":" << leavesUniform
      << ",\"tiles\":" << tiles << ",\"memory_estimate\":" << memoryEstimate
      << ",\"octaves\":" << octaves << "}";
    return o.str();
}

void checkMemoryEstimate(uint64_t estimate, const SamplerSettings& s)
{
    const uint64_t limit = s.maxMemoryBytes ? s.maxMemoryBytes : defaultMemoryLimit();
    if (estimate > limit) {
        throw ValueError("memory estimate " + gib(estimate) + " exceeds the limit of " +
                         gib(limit) + " (use fewer voxels or raise the limit)");
    }
}

uint64_t defaultMemoryLimit()
{
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    if (pages <= 0 || page <= 0) return uint64_t(4) << 30;
    return uint64_t(double(pages) * double(page) * 0.8);
}

openvdb::math::Transform::Ptr samplerTransform(const SamplerSettings& s)
{
    auto xform = openvdb::math::Transform::createLinearTransform(s.voxelSize);
    const glm::dvec3 t = s.origin + 0.5 * s.voxelSize;
    xform->postTranslate(openvdb::Vec3d(t.x, t.y, t.z));
    return xform;
}

openvdb::FloatGrid::Ptr sampleField(const Field& field, const SamplerSettings& settings,
                                    SamplerStats* statsOut)
{
    validateSettings(settings);
    const auto start = std::chrono::steady_clock::now();
    SamplerStats stats;
    const openvdb::Coord dim = settings.domain.dim();
    stats.voxelsInDomain = uint64_t(dim.x()) * uint64_t(dim.y()) * uint64_t(dim.z());
    stats.octaves = field.octavesUsed(settings.voxelSize);

    const std::vector<Coord> blocks = sortedBlocks(settings);
    const std::vector<Coord>* restrictTo = settings.blocks ? &blocks : nullptr;
    Walker walker(field, settings, restrictTo);
    std::vector<Tile> tiles;

    // Level 2 (4096³ regions) covering the domain.
    const std::vector<Region> level2 =
        topRegions(walker, settings, restrictTo, tiles, stats.leavesSkipped);
    // Bound the memory of the nodes before enumerating their children.
    checkMemoryEstimate(level2.size() * sizeof(Internal2), settings);
    const std::vector<Region> level1 = walker.descend(level2, tiles, stats.leavesSkipped);
    checkMemoryEstimate(level2.size() * sizeof(Internal2) + level1.size() * sizeof(Internal1),
                        settings);
    const std::vector<Region> leaves = walker.descend(level1, tiles, stats.leavesSkipped);

    stats.memoryEstimate = level2.size() * sizeof(Internal2) + level1.size() * sizeof(Internal1) +
                           leaves.size() * (sizeof(LeafT) + LeafT::SIZE * sizeof(float));
    checkMemoryEstimate(stats.memoryEstimate, settings);

    // Evaluate the leaves in parallel; each result depends only on its origin.
    std::vector<LeafT*> built(leaves.size(), nullptr);
    std::vector<std::optional<float>> uniform(leaves.size());
    Progress progress(settings.interrupter, leaves.size());
    if (settings.interrupter) settings.interrupter->start("sampling");
    forEachIndex(leaves.size(), settings.threaded, 8, [&](size_t i) {
        if (progress.cancelled()) return;
        built[i] = walker.evaluateLeaf(leaves[i].origin, uniform[i]);
        progress.step();
    });
    progress.finish();
    if (settings.interrupter) settings.interrupter->end();
    if (progress.cancelled()) {
        for (LeafT* leaf : built) delete leaf;
        throw Cancelled();
    }

    // Assemble the tree in a fixed order.
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setTransform(samplerTransform(settings));
    FloatTree& tree = grid->tree();
    // A region of level L is a tile stored in a node of level L + 1 (OpenVDB's tile levels).
    for (const Tile& t : tiles) tree.addTile(t.region.level + 1, t.region.origin, t.value, true);
    for (size_t i = 0; i < leaves.size(); ++i) {
        if (built[i]) {
            tree.addLeaf(built[i]);
        } else if (uniform[i]) {
            tree.addTile(1, leaves[i].origin, *uniform[i], true);
            ++stats.leavesUniform;
        }
    }
    openvdb::tools::prune(tree);

    stats.leavesEvaluated = leaves.size();
    stats.voxelsEvaluated = leaves.size() * uint64_t(kLeafVoxels);
    stats.tiles = tiles.size();
    stats.voxelsActive = tree.activeVoxelCount();
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (statsOut) *statsOut = stats;
    return grid;
}

namespace {

glm::dvec3 leafOriginWorld(const openvdb::math::Transform& xform, const Coord& origin)
{
    const openvdb::Vec3d w = xform.indexToWorld(origin);
    return {w.x(), w.y(), w.z()};
}

void checkUniform(const openvdb::math::Transform& xform)
{
    const auto& map = *xform.baseMap();
    const bool axisAligned = map.isType<openvdb::math::UniformScaleTranslateMap>() ||
                             map.isType<openvdb::math::UniformScaleMap>() ||
                             map.isType<openvdb::math::ScaleTranslateMap>() ||
                             map.isType<openvdb::math::ScaleMap>();
    if (!xform.isLinear() || !xform.hasUniformScale() || !axisAligned) {
        throw ValueError(
            "sampling into a grid needs an axis-aligned transform with uniform voxels");
    }
}

}  // namespace

openvdb::Vec3SGrid::Ptr sampleVectorField(const VectorField& field,
                                          const openvdb::FloatGrid& topology,
                                          const SamplerSettings& settings)
{
    checkUniform(topology.transform());
    const double h = topology.voxelSize()[0];
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setTransform(topology.transform().copy());
    // The topology with its active tiles voxelized, so every active voxel gets its own value.
    FloatTree dense(topology.tree(), 0.0f, openvdb::TopologyCopy());
    dense.voxelizeActiveTiles(settings.threaded);
    std::vector<const LeafT*> leaves;
    dense.getNodes(leaves);
    std::vector<openvdb::Vec3STree::LeafNodeType*> out(leaves.size(), nullptr);
    forEachIndex(leaves.size(), settings.threaded, 8, [&](size_t i) {
        const LeafT& leaf = *leaves[i];
        glm::dvec3 values[kLeafVoxels];
        field.evaluateLeaf(LeafPoints{leafOriginWorld(topology.transform(), leaf.origin()), h},
                           values);
        auto* v = new openvdb::Vec3STree::LeafNodeType(leaf.origin(), openvdb::Vec3s(0.0f), false);
        for (auto it = leaf.cbeginValueOn(); it; ++it) {
            const glm::dvec3& c = values[it.pos()];
            const openvdb::Vec3s s(float(c.x), float(c.y), float(c.z));
            const bool finite =
                std::isfinite(s.x()) && std::isfinite(s.y()) && std::isfinite(s.z());
            v->setValueOn(it.pos(), finite ? s : openvdb::Vec3s(0.0f));
        }
        out[i] = v;
    });
    for (auto* leaf : out)
        if (leaf) grid->tree().addLeaf(leaf);
    return grid;
}

void sampleIntoTopology(const Field& field, openvdb::FloatGrid& grid,
                        const SamplerSettings& settings)
{
    checkUniform(grid.transform());
    const double h = grid.voxelSize()[0];
    grid.tree().voxelizeActiveTiles(settings.threaded);
    std::vector<LeafT*> leaves;
    grid.tree().getNodes(leaves);
    forEachIndex(leaves.size(), settings.threaded, 8, [&](size_t i) {
        double values[kLeafVoxels];
        LeafT& leaf = *leaves[i];
        field.evaluateLeaf(LeafPoints{leafOriginWorld(grid.transform(), leaf.origin()), h}, values);
        float* buffer = leaf.buffer().data();
        for (auto it = leaf.beginValueOn(); it; ++it) {
            const float v = float(values[it.pos()]);
            buffer[it.pos()] = std::isfinite(v) ? v : 0.0f;
        }
    });
}

}  // namespace vdbnoise
