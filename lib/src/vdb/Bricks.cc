#include "vdbnoise/vdb/Bricks.h"

#include "vdbnoise/Errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

namespace vdbnoise {

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using FloatTree = openvdb::FloatTree;
using LeafT = FloatTree::LeafNodeType;
using Internal1 = FloatTree::RootNodeType::ChildNodeType::ChildNodeType;  // 128³
using Internal2 = FloatTree::RootNodeType::ChildNodeType;                 // 4096³

constexpr int kBlock = int(Internal1::DIM);  // 128
constexpr int kSub = 32;                     // sub-box edge of the work estimate
constexpr int kMaxBricks = 1000000;

/// Parses a whole decimal integer in [0, kMaxBricks]; false otherwise.
bool parseCount(const std::string& text, long& value)
{
    if (text.empty() || text.size() > 9) return false;
    for (char c : text)
        if (c < '0' || c > '9') return false;
    value = std::strtol(text.c_str(), nullptr, 10);
    return value <= kMaxBricks;
}

/// World box of the voxel centres of an index box.
Box worldBox(const CoordBBox& b, const SamplerSettings& s)
{
    const auto world = [&](const Coord& c) {
        return s.origin + (glm::dvec3(c.x(), c.y(), c.z()) + 0.5) * s.voxelSize;
    };
    return {world(b.min()), world(b.max())};
}

uint64_t voxels(const CoordBBox& b)
{
    return uint64_t(b.dim().x()) * uint64_t(b.dim().y()) * uint64_t(b.dim().z());
}

/// True when the bound over box (clipped) leaves it to be evaluated (neither empty nor one value).
bool needsWork(const Field& field, const CoordBBox& box, const SamplerSettings& s)
{
    const Interval b = field.bound(worldBox(box, s), s.voxelSize);
    if (b.hi <= double(s.cutoff)) return false;
    return !(b.lo == b.hi && std::isfinite(b.lo));
}

/// Work (voxels) and memory (bytes, upper bound) of one block clipped to the domain.
void estimateBlock(const Field& field, const SamplerSettings& s, const Coord& origin,
                   uint64_t& work, uint64_t& memory)
{
    work = memory = 0;
    CoordBBox block(origin, origin.offsetBy(kBlock - 1));
    block.intersect(s.domain);
    const Interval b = field.bound(worldBox(block, s), s.voxelSize);
    if (b.hi <= double(s.cutoff)) return;
    memory = sizeof(Internal1);  // at most one node (a tile costs less)
    if (b.lo == b.hi && std::isfinite(b.lo)) return;
    const uint64_t leafBytes = sizeof(LeafT) + LeafT::SIZE * sizeof(float);
    for (int x = 0; x < kBlock; x += kSub)
        for (int y = 0; y < kBlock; y += kSub)
            for (int z = 0; z < kBlock; z += kSub) {
                const Coord lo = origin.offsetBy(x, y, z);
                CoordBBox sub(lo, lo.offsetBy(kSub - 1));
                sub.intersect(s.domain);
                if (sub.empty() || !needsWork(field, sub, s)) continue;
                work += voxels(sub);
                const Coord l = sub.min() >> 3, h = sub.max() >> 3;
                memory += uint64_t(h.x() - l.x() + 1) * uint64_t(h.y() - l.y() + 1) *
                          uint64_t(h.z() - l.z() + 1) * leafBytes;
            }
}

/// Parts needed to cut work into runs of at most limit each (consecutive, in order).
int runsNeeded(const std::vector<uint64_t>& work, uint64_t limit)
{
    int runs = 1;
    uint64_t sum = 0;
    for (uint64_t w : work) {
        if (sum + w > limit) {
            ++runs;
            sum = 0;
        }
        sum += w;
    }
    return runs;
}

}  // namespace

Brick parseBrick(const std::string& text)
{
    const size_t slash = text.find('/');
    long k = -1, n = -1;
    const bool parsed = slash != std::string::npos && parseCount(text.substr(0, slash), k) &&
                        parseCount(text.substr(slash + 1), n);
    if (!parsed) {
        throw ValueError("brick '" + text + "' is not K/N with whole numbers 0 <= K < N <= " +
                         std::to_string(kMaxBricks));
    }
    if (n < 1) throw ValueError("brick '" + text + "': the brick count N must be at least 1");
    if (k >= n) {
        throw ValueError("brick '" + text + "': the index K must be below N (bricks are 0 to " +
                         std::to_string(n - 1) + ")");
    }
    return {int(k), int(n)};
}

std::string brickName(const Brick& brick)
{
    return std::to_string(brick.index) + "/" + std::to_string(brick.count);
}

Brick brickFromEnvironment()
{
    const auto get = [](const char* name, bool required, long fallback) {
        const char* v = std::getenv(name);
        if (!v || !*v) {
            if (!required) return fallback;
            throw ValueError(std::string("--brick auto needs the environment variable ") + name +
                             ", which Slurm sets in a job array (sbatch --array); it is not set");
        }
        long value = 0;
        if (!parseCount(v, value)) {
            throw ValueError(std::string(name) + " = '" + v + "' is not a whole number");
        }
        return value;
    };
    const long id = get("SLURM_ARRAY_TASK_ID", true, 0);
    const long count = get("SLURM_ARRAY_TASK_COUNT", true, 0);
    const long min = get("SLURM_ARRAY_TASK_MIN", false, 0);
    if (id < min) throw ValueError("SLURM_ARRAY_TASK_ID is below SLURM_ARRAY_TASK_MIN");
    return parseBrick(std::to_string(id - min) + "/" + std::to_string(count));
}

std::vector<Coord> BrickPartition::blocks(int k) const
{
    return {blockOrigins.begin() + long(first.at(k)), blockOrigins.begin() + long(first.at(k + 1))};
}

uint64_t BrickPartition::work(int k) const
{
    uint64_t sum = 0;
    for (size_t i = first.at(k); i < first.at(k + 1); ++i) sum += blockWork[i];
    return sum;
}

uint64_t BrickPartition::memoryEstimate(int k) const
{
    uint64_t sum = 0;
    std::set<Coord> upper;
    for (size_t i = first.at(k); i < first.at(k + 1); ++i) {
        sum += blockMemory[i];
        if (blockMemory[i]) upper.insert(blockOrigins[i] & ~(int(Internal2::DIM) - 1));
    }
    return sum + upper.size() * sizeof(Internal2);
}

double BrickPartition::imbalance() const
{
    uint64_t total = 0, most = 0;
    for (int k = 0; k < count(); ++k) {
        total += work(k);
        most = std::max(most, work(k));
    }
    return total ? double(most) * count() / double(total) : 0.0;
}

BrickPartition partitionBricks(const Field& field, const SamplerSettings& settings, int count)
{
    if (count < 1 || count > kMaxBricks) {
        throw ValueError("the brick count must be in 1.." + std::to_string(kMaxBricks) + ", got " +
                         std::to_string(count));
    }
    if (settings.domain.empty()) throw ValueError("the sampling domain is empty");
    if (!(std::isfinite(settings.voxelSize) && settings.voxelSize > 0)) {
        throw ValueError("voxel size must be finite and > 0");
    }
    BrickPartition p;
    const Coord lo = settings.domain.min() & ~(kBlock - 1), hi = settings.domain.max() & ~(kBlock - 1);
    const uint64_t n = uint64_t((int64_t(hi.x()) - lo.x()) / kBlock + 1) *
                       uint64_t((int64_t(hi.y()) - lo.y()) / kBlock + 1) *
                       uint64_t((int64_t(hi.z()) - lo.z()) / kBlock + 1);
    if (n > (uint64_t(1) << 26)) {
        throw ValueError("the sampling domain spans " + std::to_string(n) +
                         " blocks of 128³; it is too large to partition");
    }
    for (int64_t x = lo.x(); x <= hi.x(); x += kBlock)
        for (int64_t y = lo.y(); y <= hi.y(); y += kBlock)
            for (int64_t z = lo.z(); z <= hi.z(); z += kBlock)
                p.blockOrigins.emplace_back(int(x), int(y), int(z));
    p.blockWork.assign(p.blockOrigins.size(), 0);
    p.blockMemory.assign(p.blockOrigins.size(), 0);
    // Each block's estimate depends only on the block: the same for any thread count.
    const auto estimate = [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            estimateBlock(field, settings, p.blockOrigins[i], p.blockWork[i], p.blockMemory[i]);
        }
    };
    if (settings.threaded) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, p.blockOrigins.size()), estimate);
    } else {
        estimate(tbb::blocked_range<size_t>(0, p.blockOrigins.size()));
    }

    // The smallest limit on a run's work that count consecutive runs can meet (bisection), then
    // runs filled greedily up to it; the bricks past the last run are empty.
    uint64_t low = 0, high = 0;
    for (uint64_t w : p.blockWork) {
        low = std::max(low, w);
        high += w;
    }
    while (low < high) {
        const uint64_t mid = low + (high - low) / 2;
        if (runsNeeded(p.blockWork, mid) <= count) {
            high = mid;
        } else {
            low = mid + 1;
        }
    }
    p.first.assign(size_t(count) + 1, p.blockOrigins.size());
    p.first[0] = 0;
    int k = 0;
    uint64_t sum = 0;
    for (size_t i = 0; i < p.blockWork.size(); ++i) {
        if (sum + p.blockWork[i] > low && k + 1 < count) {
            p.first[size_t(++k)] = i;
            sum = 0;
        }
        sum += p.blockWork[i];
    }
    return p;
}

SamplerSettings brickSettings(const SamplerSettings& settings, const BrickPartition& partition,
                              int k)
{
    if (k < 0 || k >= partition.count()) {
        throw ValueError("brick " + std::to_string(k) + " is not in 0.." +
                         std::to_string(partition.count() - 1));
    }
    SamplerSettings s = settings;
    s.blocks = partition.blocks(k);
    return s;
}

}  // namespace vdbnoise
