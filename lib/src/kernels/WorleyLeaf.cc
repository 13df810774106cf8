// The leaf-coherent exact Worley search: one gather of feature points serves all 512 voxels.
//
// Why it is exact (the argument of searchNearest in Worley.cc, applied to a box of cubes). Every
// voxel v has cube index c(v) and fraction f(v) exactly as worleyNearest splits it, and every
// key below is computed as the point search computes it: for a point at offset o in the cube C,
// displacement component fl(fl(double(C − c) − f) + o), combined by the metric in the same order.
//  (1) After the points of every cube of the box B_m = [lo − m, hi + m]³ (lo, hi: the smallest
//      and largest voxel cube per axis) have been tested, a voxel's k smallest keys over B_m are
//      exact when no point outside B_m can be strictly smaller. A cube outside B_m has, on some
//      axis, an offset d ≤ lo − m − 1 − c or d ≥ hi + m + 1 − c, and the per-axis gap of
//      axisOffset is non-decreasing in |d|, so every point in it has a key of at least
//      key(L, 0, 0), L the least of those six boundary gaps. If key(L, 0, 0) is not below the
//      voxel's k-th key, the voxel is done.
//  (2) The voxels not done get the next shell B_{m+1} \ B_m. A shell cube is skipped when
//      key(gx, gy, gz), with g_a the least per-axis gap from any pending voxel to the cube, is not
//      below the largest pending k-th key: every key of the cube is at least that, for every
//      pending voxel. Then (1) again with m + 1.
// The k smallest keys of a multiset do not depend on the order in which it is visited, so the
// result is the point search's, bit for bit.

#include "vdbnoise/detail/LeafKernels.h"

#include "kernels/WorleyKeys.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace vdbnoise::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Leaves spanning more cubes than this per axis (voxels more than ~1.6 cubes apart) take the
/// per-voxel search: the box of candidate cubes grows as the cube of the span. Measured at
/// density 1 (F1, one thread), the leaf search costs 57 ns per voxel at 0.7 cubes per voxel and
/// 126 at 1.0 against the per-voxel search's 360, and both meet near 2 cubes per voxel; the
/// coarse levels of a LOD pyramid and the finest octaves of Worley FBm live there.
constexpr int64_t kMaxSpan = 12;

/// Shells beyond the first before the few voxels still pending go to the per-voxel search.
constexpr int kMaxShells = 4;

/// The least |displacement| on one axis of any point in a cube at offset d (as searchNearest).
inline double axisGap(int64_t d, double f)
{
    const double base = double(d) - f;
    return d > 0 ? base : d < 0 ? -(base + 1.0) : 0.0;
}

struct Split {
    int64_t cube[3][kLeafDim];
    double frac[3][kLeafDim];
    int64_t lo[3], hi[3];
    bool monotone = true;  ///< every axis's coordinates non-decreasing or non-increasing in t
};

/// splitWorleyPoint per axis; false for non-finite coordinates or too wide a leaf. The box
/// (lo, hi) spans the cubes of the coordinates used[a] names (bit t: some voxel searched lies in
/// plane t of axis a): the search's argument holds for the voxels inside it, and the others of a
/// row it computes get distances to some of the points (not below their own), which nobody reads.
bool splitAxes(const double* const q[3], const unsigned used[3], Split& s)
{
    for (int a = 0; a < 3; ++a) {
        s.lo[a] = std::numeric_limits<int64_t>::max();
        s.hi[a] = std::numeric_limits<int64_t>::min();
        int64_t all[2] = {s.lo[a], s.hi[a]};
        for (int t = 0; t < kLeafDim; ++t) {
            if (!std::isfinite(q[a][t])) return false;
            const double x = std::clamp(q[a][t], -kWorleyCoordinateLimit, kWorleyCoordinateLimit);
            const double fl = std::floor(x);
            s.frac[a][t] = x - fl;
            s.cube[a][t] = static_cast<int64_t>(fl);
            all[0] = std::min(all[0], s.cube[a][t]);
            all[1] = std::max(all[1], s.cube[a][t]);
            if (!((used[a] >> t) & 1u)) continue;
            s.lo[a] = std::min(s.lo[a], s.cube[a][t]);
            s.hi[a] = std::max(s.hi[a], s.cube[a][t]);
        }
        // Spans in unsigned arithmetic (int64 differences of far cubes overflow). Every plane's
        // cube offsets from the box (the search tabulates them all) stay far inside int64.
        if (uint64_t(s.hi[a]) - uint64_t(s.lo[a]) > uint64_t(kMaxSpan)) return false;
        if (uint64_t(all[1]) - uint64_t(all[0]) > (uint64_t(1) << 40)) return false;
        bool up = true, down = true;
        for (int t = 1; t < kLeafDim; ++t) {
            up = up && q[a][t] >= q[a][t - 1];
            down = down && q[a][t] <= q[a][t - 1];
        }
        s.monotone = s.monotone && (up || down);
    }
    return true;
}

struct GatheredPoint {
    int64_t cube[3];
    double offset[3];
};

/// The Poisson CDF values WorleyPointProcess::drawCount walks, tabulated once per density:
/// drawCount(u) = the first n with u < cdf[n], or cdf.size() when u is beyond every entry (the
/// walk stops where a term no longer changes the sum), the same arithmetic in the same order.
struct CountTable {
    double density = -1;
    std::vector<double> cdf;

    void build(double d)
    {
        density = d;
        cdf.clear();
        double term = expNegative(d), sum = term;
        cdf.push_back(sum);
        for (int n = 1;; ++n) {
            term *= d * (n < 256 ? kReciprocals.value[n] : 1.0 / n);
            const double next = sum + term;
            if (next == sum) break;
            sum = next;
            cdf.push_back(sum);
        }
    }

    int count(double u) const
    {
        int n = 0;
        const int size = int(cdf.size());
        while (n < size && !(u < cdf[size_t(n)])) ++n;
        return n;
    }

    /// count(u[c]) for n uniforms. The table ascends strictly, so the first n with u < cdf[n] is
    /// the number of entries not above u: counted without branches over the first eight (where
    /// nearly every count ends at the densities of clouds), walked beyond.
    void counts(const double* u, int n, int32_t* out) const
    {
        constexpr int kHead = 8;
        double head[kHead];
        const int size = int(cdf.size());
        for (int j = 0; j < kHead; ++j) head[j] = j < size ? cdf[size_t(j)] : kInf;
        for (int c = 0; c < n; ++c) {
            int k = 0;
            for (int j = 0; j < kHead; ++j) k += !(u[c] < head[j]);
            if (k == kHead) k = count(u[c]);
            out[c] = k;
        }
    }
};

const CountTable& countTable(double density)
{
    thread_local CountTable table;
    if (table.density != density) table.build(density);
    return table;
}

/// Appends the feature points of cube c (hashes built axis by axis, as the search does).
inline void gatherCube(const WorleyPointProcess& process, uint64_t hxy, const int64_t c[3],
                       std::vector<GatheredPoint>& out)
{
    process.forEachOffsetOfHash(worleyHashStep(hxy, c[2]), [&](const glm::dvec3& o) {
        out.push_back(GatheredPoint{{c[0], c[1], c[2]}, {o.x, o.y, o.z}});
    });
}

/// Inserts key into an ascending list of k keys (keeps the k smallest of the multiset).
inline void insertKey(double* best, int stride, int k, double key)
{
    for (int m = 0; m < k; ++m) {
        double& b = best[m * stride];
        const double lo = key < b ? key : b;
        key = key < b ? b : key;
        b = lo;
    }
}

/// The points of a core box B_1 (gatherCore), per axis: cube coordinate relative to the box and
/// offset; a function of the process and the box alone.
struct CoreGather {
    uint64_t seedKey = 0;
    double density = -1;
    int64_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
    std::vector<int32_t> cube[3];
    std::vector<double> offset[3];
    int count = 0;

    bool holds(const Split& s, const WorleyPointProcess& process) const
    {
        return seedKey == process.seedKey() && density == process.density() && lo[0] == s.lo[0] &&
               lo[1] == s.lo[1] && lo[2] == s.lo[2] && hi[0] == s.hi[0] && hi[1] == s.hi[1] &&
               hi[2] == s.hi[2];
    }
};

struct Scratch {
    std::vector<GatheredPoint> shell;
    // The last core boxes gathered, direct-mapped by process and box: neighbouring leaves (and
    // a cloud's coarse octaves over a whole node) share their box, and each octave of a fractal
    // is its own process.
    static constexpr int kGathers = 64;
    CoreGather gathers[kGathers];
    CoreGather wide;
    std::vector<uint64_t> cubeKey, cubeHash, states;
    std::vector<int32_t> cubeAt;  // per core cube: its coordinates relative to the box, 3 each
    std::vector<double> cubeU;
    std::vector<int32_t> cubeCount;
    std::vector<double> keys;  // x, y, z tables, 8 per point each
    std::vector<int> pending;
    std::vector<std::pair<int, WorleyResult>> resolved;  // voxels the per-voxel search found
};

/// The calling thread's scratch. Not inlined: a caller that saw the thread-local object itself
/// would look its address up (__tls_get_addr, in a shared library) at every use.
[[gnu::noinline]] Scratch& scratch()
{
    thread_local Scratch s;
    return s;
}

/// The cubes of the core box B_1 (the leaf's own first, then the ring), box of them: their hash
/// keys in sc.cubeKey and their coordinates relative to the box in sc.cubeAt; returns their number.
int listCoreCubes(const Split& s, uint64_t seedKey, int64_t box, Scratch& sc)
{
    constexpr int m = 1;
    sc.cubeKey.resize(size_t(box));
    sc.cubeAt.resize(size_t(3 * box));
    uint64_t* key = sc.cubeKey.data();
    int32_t* at = sc.cubeAt.data();
    int cubes = 0;
    const auto column = [&](uint64_t hxy, int32_t ux, int32_t uy, int64_t cz0, int64_t cz1) {
        for (int64_t cz = cz0; cz <= cz1; ++cz, ++cubes) {
            key[cubes] = hxy ^ uint64_t(cz);
            at[3 * cubes] = ux;
            at[3 * cubes + 1] = uy;
            at[3 * cubes + 2] = int32_t(cz - (s.lo[2] - m));
        }
    };
    for (int ring = 0; ring < 2; ++ring) {
        for (int64_t cx = s.lo[0] - m; cx <= s.hi[0] + m; ++cx) {
            const bool xIn = cx >= s.lo[0] && cx <= s.hi[0];
            if (ring == 0 && !xIn) continue;
            const uint64_t hx = worleyHashStep(seedKey, cx);
            const int32_t ux = int32_t(cx - (s.lo[0] - m));
            for (int64_t cy = s.lo[1] - m; cy <= s.hi[1] + m; ++cy) {
                const bool yIn = cy >= s.lo[1] && cy <= s.hi[1];
                if (ring == 0 && !yIn) continue;
                const uint64_t hxy = worleyHashStep(hx, cy);
                const int32_t uy = int32_t(cy - (s.lo[1] - m));
                if (ring == 0) {
                    column(hxy, ux, uy, s.lo[2], s.hi[2]);
                } else if (xIn && yIn) {
                    column(hxy, ux, uy, s.lo[2] - m, s.lo[2] - m);
                    column(hxy, ux, uy, s.hi[2] + m, s.hi[2] + m);
                } else {
                    column(hxy, ux, uy, s.lo[2] - m, s.hi[2] + m);
                }
            }
        }
    }
    return cubes;
}

/// The core box B_1 of the leaf, from the thread's last gathers when one holds it; else gathers
/// it: the leaf's own cubes first (the nearest: the first points are tested
/// against every voxel), then the ring around them. WorleyPointProcess::forEachOffsetOfHash for
/// every cube, in three passes the instruction-set kernels run side by side: the cube hashes and
/// count uniforms, the counts (the Poisson table), the points' offsets. SplitMix64 from state h
/// returns mix64(h + j·φ) as its j-th output (j = 0, 1, ...): the count from output 0, point i
/// from outputs 3i + 1 .. 3i + 3.
const CoreGather& gatherCore(const Split& s, const WorleyPointProcess& process, Scratch& sc)
{
    constexpr int m = 1;
    int64_t box = 1;
    for (int a = 0; a < 3; ++a) box *= s.hi[a] - s.lo[a] + 1 + 2 * m;
    // Boxes expecting many points (wide leaves at high densities) use one entry that is never
    // kept, so that the kept entries stay small.
    uint64_t h = process.seedKey();
    for (int a = 0; a < 3; ++a) h = (h ^ uint64_t(s.lo[a])) * 0x100000001B3ull;
    const bool wide = double(box) * process.density() > 2048.0;
    CoreGather& g = wide ? sc.wide : sc.gathers[(h ^ (h >> 29)) % Scratch::kGathers];
    if (!wide && g.holds(s, process)) return g;
    g.density = -1;  // holds nothing until it is filled
    constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;
    const int cubes = listCoreCubes(s, process.seedKey(), box, sc);
    const uint64_t* key = sc.cubeKey.data();
    const int32_t* at = sc.cubeAt.data();
    sc.cubeHash.resize(size_t(cubes));
    sc.cubeU.resize(size_t(cubes));
    sc.cubeCount.resize(size_t(cubes));
    const LeafKernelTable& kernels = leafKernels();
    kernels.worleyCubeHashes(key, cubes, sc.cubeHash.data(), sc.cubeU.data());
    const CountTable& table = countTable(process.density());
    table.counts(sc.cubeU.data(), cubes, sc.cubeCount.data());

    int points = 0;
    for (int c = 0; c < cubes; ++c) points += sc.cubeCount[size_t(c)];
    g.count = points;
    // Each cube writes kSlots points whatever its count (the next cube overwrites those past
    // its count), so that the loop has no branch on the counts (Poisson: unpredictable); the
    // rare cube with more points writes the rest one by one. The arrays hold kSlots spare
    // entries for the last cube's.
    constexpr int kSlots = 4;
    sc.states.resize(size_t(points + kSlots));
    for (int a = 0; a < 3; ++a) {
        g.cube[a].resize(size_t(points + kSlots));
        g.offset[a].resize(size_t(points));
    }
    int32_t* cube[3] = {g.cube[0].data(), g.cube[1].data(), g.cube[2].data()};
    uint64_t* states = sc.states.data();
    const int32_t* count = sc.cubeCount.data();
    for (int c = 0, p = 0; c < cubes; p += count[c], ++c) {
        const uint64_t state = sc.cubeHash[size_t(c)] + kGolden;
        for (int i = 0; i < kSlots; ++i) {
            states[p + i] = state + uint64_t(i) * (3 * kGolden);
            for (int a = 0; a < 3; ++a) cube[a][p + i] = at[3 * c + a];
        }
        for (int i = kSlots; i < count[c]; ++i) {
            states[p + i] = state + uint64_t(i) * (3 * kGolden);
            for (int a = 0; a < 3; ++a) cube[a][p + i] = at[3 * c + a];
        }
    }
    kernels.worleyOffsets(states, points, g.offset[0].data(), g.offset[1].data(),
                          g.offset[2].data());
    if (wide) return g;
    g.seedKey = process.seedKey();
    g.density = process.density();
    for (int a = 0; a < 3; ++a) g.lo[a] = s.lo[a], g.hi[a] = s.hi[a];
    return g;
}

/// Tests every voxel against the gathered core points: best = the k smallest keys per voxel.
/// Bit r set when some voxel of row r (voxels 8r … 8r + 7) is in mask (nullptr: all rows).
uint64_t wantedRows(const uint64_t* mask)
{
    if (!mask) return ~uint64_t(0);
    uint64_t rows = 0;
    for (int w = 0; w < kLeafVoxels / 64; ++w)
        for (int b = 0; b < 8; ++b)
            if ((mask[w] >> (8 * b)) & 0xFFu) rows |= uint64_t(1) << (8 * w + b);
    return rows;
}

bool wanted(const uint64_t* mask, int n)
{
    return !mask || ((mask[n >> 6] >> (n & 63)) & 1u);
}

template <WorleyMetric M>
void testCore(const Split& s, int k, const uint64_t* mask, const CoreGather& g, Scratch& sc,
              double* best)
{
    constexpr int m = 1;
    const int count = g.count;
    const int stride = (count + 7) & ~7;

    // Per-axis key tables, exactly the search's rounding: fl(fl(double(C − c) − f) + o), with
    // fl(double(C − c) − f) tabulated per cube coordinate and voxel.
    double base[3][2 * kMaxSpan + 3][kLeafDim];
    for (int a = 0; a < 3; ++a)
        for (int64_t u = 0; u <= s.hi[a] - s.lo[a] + 2 * m; ++u)
            for (int t = 0; t < kLeafDim; ++t)
                base[a][u][t] = double(s.lo[a] - m + u - s.cube[a][t]) - s.frac[a][t];
    sc.keys.resize(size_t(stride) * 16 + size_t(count) * 8);
    double* xt = sc.keys.data();
    double* yt = xt + size_t(stride) * 8;
    double* zt = yt + size_t(stride) * 8;
    WorleyTableInput in;
    for (int a = 0; a < 3; ++a) {
        in.base[a] = &base[a][0][0];
        in.cube[a] = g.cube[a].data();
        in.offset[a] = g.offset[a].data();
        in.width[a] = int(s.hi[a] - s.lo[a] + 1 + 2 * m);
    }
    in.count = count;
    in.stride = stride;
    in.square = M == WorleyMetric::Euclidean;
    in.chebyshev = M == WorleyMetric::Chebyshev;
    in.order = k;
    // Leaf-level pruning pays where the leaf lies within about a cube (a few of its points are
    // the nearest of every voxel); a wider leaf keeps nearly all of them. Its bounds need the
    // coordinates monotone along each axis (a grid's always are; the API allows any).
    in.prune = s.monotone;
    for (int a = 0; a < 3; ++a) {
        const double extent = std::fabs(double(s.cube[a][kLeafDim - 1] - s.cube[a][0]) +
                                        (s.frac[a][kLeafDim - 1] - s.frac[a][0]));
        in.prune = in.prune && extent < 1.0;
    }
    const int kept = leafKernels().worleyTables(in, xt, yt, zt);
    const int keptStride = (kept + 7) & ~7;
    for (int t = 0; t < kLeafDim; ++t)
        for (int p = kept; p < keptStride; ++p)
            xt[size_t(stride) * t + p] = yt[size_t(stride) * t + p] = kInf;
    const int first = std::min(kept, 8);
    leafKernels().worleyKeys(WorleyLeafPoints{xt, yt, zt, kept, stride, first, wantedRows(mask)}, k,
                             M == WorleyMetric::Chebyshev, best);
}

/// The least boundary gap per axis and voxel of the box B_margin (argument (1)).
using BoundaryGaps = double[3][kLeafDim];

void boundaryGaps(const Split& s, int margin, BoundaryGaps& gap)
{
    for (int a = 0; a < 3; ++a)
        for (int t = 0; t < kLeafDim; ++t) {
            const int64_t c = s.cube[a][t];
            const double f = s.frac[a][t];
            gap[a][t] = std::min(double(s.hi[a] + margin + 1 - c) - f,
                                 -((double(s.lo[a] - margin - 1 - c) - f) + 1.0));
        }
}

/// key(L, 0, 0) of voxel n's least gap L ≥ 0: L² (Euclidean) or L.
template <WorleyMetric M>
double boundKey(const BoundaryGaps& gap, int n)
{
    const double g = std::min(std::min(gap[0][n >> 6], gap[1][(n >> 3) & 7]), gap[2][n & 7]);
    return M == WorleyMetric::Euclidean ? g * g : g;
}

/// sc.pending = the voxels whose k-th key B_1 does not prove (argument (1) with m = 1).
template <WorleyMetric M>
void pendingAfterCore(const Split& s, const double* kth, const uint64_t* mask, Scratch& sc)
{
    BoundaryGaps gap;
    boundaryGaps(s, 1, gap);
    uint64_t open[kLeafVoxels / 64];
    leafKernels().worleyOpen(&gap[0][0], kth, M == WorleyMetric::Euclidean, open);
    sc.pending.clear();
    for (int w = 0; w < kLeafVoxels / 64; ++w) {
        uint64_t bits = mask ? open[w] & mask[w] : open[w];
        for (; bits; bits &= bits - 1) sc.pending.push_back(64 * w + __builtin_ctzll(bits));
    }
}

/// Tests the pending voxels against the points of one shell cube c.
template <WorleyMetric M>
void testShellCube(const Split& s, int k, const WorleyPointProcess& process, uint64_t hxy,
                   const int64_t c[3], Scratch& sc, double* best)
{
    sc.shell.clear();
    gatherCube(process, hxy, c, sc.shell);
    for (int n : sc.pending) {
        const int t[3] = {n >> 6, (n >> 3) & 7, n & 7};
        double base[3];
        for (int a = 0; a < 3; ++a) {
            base[a] = double(c[a] - s.cube[a][t[a]]) - s.frac[a][t[a]];
        }
        for (const GatheredPoint& g : sc.shell) {
            const double key =
                distanceKey<M>(base[0] + g.offset[0], base[1] + g.offset[1], base[2] + g.offset[2]);
            if (key < best[(k - 1) * kLeafVoxels + n]) insertKey(best + n, kLeafVoxels, k, key);
        }
    }
}

/// The shell B_m \ B_{m−1} for the pending voxels (argument (2)), then argument (1) for B_m.
template <WorleyMetric M>
void searchShell(const Split& s, int m, int k, const WorleyPointProcess& process, Scratch& sc,
                 double* best)
{
    double maxKth = 0;
    for (int n : sc.pending) maxKth = std::max(maxKth, best[(k - 1) * kLeafVoxels + n]);
    // Least per-axis gap from any pending voxel to each cube coordinate of B_m.
    std::vector<double> minGap[3];
    for (int a = 0; a < 3; ++a) {
        minGap[a].assign(size_t(s.hi[a] - s.lo[a] + 2 * m + 1), kInf);
        for (int64_t c = s.lo[a] - m; c <= s.hi[a] + m; ++c) {
            double g = kInf;
            for (int n : sc.pending) {
                const int t = a == 0 ? n >> 6 : a == 1 ? (n >> 3) & 7 : n & 7;
                g = std::min(g, axisGap(c - s.cube[a][t], s.frac[a][t]));
            }
            minGap[a][size_t(c - (s.lo[a] - m))] = g;
        }
    }
    const auto inner = [&](int a, int64_t c) {
        return c >= s.lo[a] - (m - 1) && c <= s.hi[a] + (m - 1);
    };
    const uint64_t seedKey = process.seedKey();
    for (int64_t cx = s.lo[0] - m; cx <= s.hi[0] + m; ++cx) {
        const double gx = minGap[0][size_t(cx - (s.lo[0] - m))];
        if (!(distanceKey<M>(gx, 0.0, 0.0) < maxKth)) continue;
        const uint64_t hx = worleyHashStep(seedKey, cx);
        for (int64_t cy = s.lo[1] - m; cy <= s.hi[1] + m; ++cy) {
            const double gy = minGap[1][size_t(cy - (s.lo[1] - m))];
            if (!(distanceKey<M>(gx, gy, 0.0) < maxKth)) continue;
            const uint64_t hxy = worleyHashStep(hx, cy);
            const bool xyInner = inner(0, cx) && inner(1, cy);
            for (int64_t cz = s.lo[2] - m; cz <= s.hi[2] + m; ++cz) {
                if (xyInner && inner(2, cz)) continue;  // in B_{m−1}: already tested
                const double gz = minGap[2][size_t(cz - (s.lo[2] - m))];
                if (!(distanceKey<M>(gx, gy, gz) < maxKth)) continue;
                const int64_t c[3] = {cx, cy, cz};
                testShellCube<M>(s, k, process, hxy, c, sc, best);
            }
        }
    }
    BoundaryGaps gap;
    boundaryGaps(s, m, gap);
    const double* kth = best + size_t(k - 1) * kLeafVoxels;
    size_t kept = 0;
    for (int n : sc.pending)
        if (boundKey<M>(gap, n) < kth[n]) sc.pending[kept++] = n;
    sc.pending.resize(kept);
}

template <WorleyMetric M>
void searchLeaf(const Split& s, int k, const WorleyPointProcess& process, const uint64_t* mask,
                double* best)
{
    Scratch& sc = scratch();
    const CoreGather& core = gatherCore(s, process, sc);
    testCore<M>(s, k, mask, core, sc, best);
    pendingAfterCore<M>(s, best + size_t(k - 1) * kLeafVoxels, mask, sc);

    // Shells for the pending voxels (argument (2)).
    for (int m = 2; !sc.pending.empty() && m <= kMaxShells + 1; ++m) {
        searchShell<M>(s, m, k, process, sc, best);
    }

    // Very sparse points around a few voxels: the per-voxel ring search (exact, same bits),
    // whose distances replace the keys after the caller's conversion.
    sc.resolved.clear();
    for (int n : sc.pending) {
        const int t[3] = {n >> 6, (n >> 3) & 7, n & 7};
        const glm::i64vec3 cube(s.cube[0][t[0]], s.cube[1][t[1]], s.cube[2][t[2]]);
        const glm::dvec3 frac(s.frac[0][t[0]], s.frac[1][t[1]], s.frac[2][t[2]]);
        sc.resolved.push_back({n, worleyNearest(cube, frac, k, M, process)});
    }
}

}  // namespace

void worleyLeafNearest(const double qx[kLeafDim], const double qy[kLeafDim],
                       const double qz[kLeafDim], int k, WorleyMetric metric,
                       const WorleyPointProcess& process, double* dist, const uint64_t* mask)
{
    // A mask of every voxel is no mask (the full search, without the per-voxel tests).
    if (mask && std::all_of(mask, mask + kLeafVoxels / 64, [](uint64_t w) { return w == ~0ull; }))
        mask = nullptr;
    // The planes of each axis the mask's voxels lie in (n = 64i + 8j + k: word i, byte j, bit k).
    unsigned used[3] = {0xFFu, 0xFFu, 0xFFu};
    if (mask && k >= 1 && k <= kWorleyMaxOrder) {
        uint64_t any = 0;
        used[0] = 0;
        for (int w = 0; w < kLeafVoxels / 64; ++w) {
            used[0] |= unsigned(mask[w] != 0) << w;
            any |= mask[w];
        }
        if (any == 0) {
            std::fill(dist, dist + k * kLeafVoxels, kInf);
            return;
        }
        used[1] = 0;
        for (int b = 0; b < 8; ++b) used[1] |= unsigned(((any >> (8 * b)) & 0xFFu) != 0) << b;
        for (int b = 0; b < 8; ++b) any |= any >> (8 * b);
        used[2] = unsigned(any & 0xFFu);
    }
    const double* q[3] = {qx, qy, qz};
    Split s;
    if (k < 1 || k > kWorleyMaxOrder || !splitAxes(q, used, s)) {
        for (int n = 0; n < kLeafVoxels; ++n) {
            if (!wanted(mask, n)) {
                for (int i = 0; i < k; ++i) dist[i * kLeafVoxels + n] = kInf;
                continue;
            }
            const WorleyResult r = worleyNearest(
                glm::dvec3(qx[n >> 6], qy[(n >> 3) & 7], qz[n & 7]), k, metric, process);
            for (int i = 0; i < k; ++i) dist[i * kLeafVoxels + n] = r.distance[i];
        }
        return;
    }
    switch (metric) {
        case WorleyMetric::Manhattan:
            searchLeaf<WorleyMetric::Manhattan>(s, k, process, mask, dist);
            break;
        case WorleyMetric::Chebyshev:
            searchLeaf<WorleyMetric::Chebyshev>(s, k, process, mask, dist);
            break;
        case WorleyMetric::Euclidean:
            searchLeaf<WorleyMetric::Euclidean>(s, k, process, mask, dist);
            break;
    }
    if (metric == WorleyMetric::Euclidean) leafKernels().sqrtArray(dist, k * kLeafVoxels, dist);
    for (const auto& [n, r] : scratch().resolved) {
        for (int i = 0; i < k; ++i) dist[i * kLeafVoxels + n] = r.distance[i];
    }
}

}  // namespace vdbnoise::detail
