// Worley: the k smallest keys per voxel over a gathered point list (part of LeafKernels.inl,
// included inside its per-ISA anonymous namespace; the search around it is WorleyLeaf.cc).

inline double combine(bool chebyshev, double a, double b)
{
    return chebyshev ? (a < b ? b : a) : a + b;
}

template <bool Chebyshev>
inline D8 combine8(D8 a, D8 b)
{
    if constexpr (Chebyshev) {
        return max8(a, b);
    } else {
        return add8(a, b);
    }
}

/// Inserts the keys xy ⊕ z[0..7] into the row's ascending lists b[0..K−1].
template <int K, bool Chebyshev>
inline void insertPoint(D8 (&b)[K], double xy, const double* __restrict z)
{
    D8 key = combine8<Chebyshev>(splat8(xy), load8(z));
    for (int m = 0; m < K; ++m) {
        const D8 lo = min8(key, b[m]);
        key = max8(key, b[m]);
        b[m] = lo;
    }
}

/// Inserts points i = from .. to − 1 (key parts xy(i) and z(i), 8 lanes) into the row's lists.
/// For F1, the least key of the multiset, in two chains of minima joined at the end: the same
/// value with half the latency.
template <int K, bool Chebyshev, typename XY, typename Z>
inline void insertPoints(D8 (&b)[K], int from, int to, XY&& xy, Z&& z)
{
    int i = from;
    if constexpr (K == 1) {
        D8 c[1] = {b[0]};
        for (; i + 1 < to; i += 2) {
            insertPoint<K, Chebyshev>(b, xy(i), z(i));
            insertPoint<K, Chebyshev>(c, xy(i + 1), z(i + 1));
        }
        b[0] = min8(b[0], c[0]);
    }
    for (; i < to; ++i) insertPoint<K, Chebyshev>(b, xy(i), z(i));
}

/// No point: the k smallest keys of a row before any point, and those of rows not wanted.
constexpr double kNoKey = __builtin_inf();

/// One row (voxels row … row + 7, the x parts xi and the y parts yj): the k smallest keys into
/// best[m·512 + row …].
template <int K, bool Chebyshev>
void keysOfRow(const WorleyLeafPoints& pts, const double* __restrict xi,
               const double* __restrict yj, double* __restrict best)
{
    constexpr int kMaxSurvivors = 1024;
    alignas(64) int32_t idx[kMaxSurvivors + 16];
    alignas(64) double xyList[kMaxSurvivors + 16];
    D8 b[K];
    for (int m = 0; m < K; ++m) b[m] = splat8(kNoKey);
    // The nearest points against every voxel of the row...
    insertPoints<K, Chebyshev>(
        b, 0, pts.first, [&](int q) { return combine(Chebyshev, xi[q], yj[q]); },
        [&](int q) { return pts.z + 8 * q; });
    int p = pts.first;
    // ...then only the points whose (x, y) part is below the row's largest k-th key: every key
    // of a point in this row is at least its (x, y) part, so the others cannot change the row.
    // Survivors are gathered first, so the loop below has no branches that depend on the data.
    const double bound = hmax8(b[K - 1]);
    while (p < pts.count) {
        int n = 0;
        for (; p < pts.count && n < kMaxSurvivors; p += 8) {
            const D8 xy = combine8<Chebyshev>(load8(xi + p), load8(yj + p));
            n = compress8(below8(xy, bound), p, xy, idx, xyList, n);
        }
        insertPoints<K, Chebyshev>(
            b, 0, n, [&](int s) { return xyList[s]; }, [&](int s) { return pts.z + 8 * idx[s]; });
    }
    for (int m = 0; m < K; ++m) store8(best + m * 512, b[m]);
}

/// Two neighbouring rows (y parts y0 and y0 + stride, best and best + 8) side by side, each
/// exactly as keysOfRow does it (the same keys, inserted in the same order): two independent
/// chains of minima that share the x parts and the z rows, where one row alone waits on its
/// latency (few voxels per cube: 1.1× faster, bench/ kernels section).
template <int K, bool Chebyshev>
void keysOfRowPair(const WorleyLeafPoints& pts, const double* __restrict xi,
                   const double* __restrict y0, double* __restrict best)
{
    constexpr int kMaxSurvivors = 512;
    alignas(64) int32_t idx0[kMaxSurvivors + 16], idx1[kMaxSurvivors + 16];
    alignas(64) double xy0[kMaxSurvivors + 16], xy1[kMaxSurvivors + 16];
    const double* __restrict y1 = y0 + pts.stride;
    D8 b0[K], b1[K];
    for (int m = 0; m < K; ++m) b0[m] = b1[m] = splat8(kNoKey);
    const double* __restrict z = pts.z;
    for (int q = 0; q < pts.first; ++q) {
        insertPoint<K, Chebyshev>(b0, combine(Chebyshev, xi[q], y0[q]), z + 8 * q);
        insertPoint<K, Chebyshev>(b1, combine(Chebyshev, xi[q], y1[q]), z + 8 * q);
    }
    const double bound0 = hmax8(b0[K - 1]), bound1 = hmax8(b1[K - 1]);
    int p = pts.first;
    while (p < pts.count) {
        int n0 = 0, n1 = 0;
        for (; p < pts.count && n0 < kMaxSurvivors && n1 < kMaxSurvivors; p += 8) {
            const D8 x = load8(xi + p);
            const D8 a0 = combine8<Chebyshev>(x, load8(y0 + p));
            const D8 a1 = combine8<Chebyshev>(x, load8(y1 + p));
            n0 = compress8(below8(a0, bound0), p, a0, idx0, xy0, n0);
            n1 = compress8(below8(a1, bound1), p, a1, idx1, xy1, n1);
        }
        const int both = n0 < n1 ? n0 : n1;
        for (int s = 0; s < both; ++s) {
            insertPoint<K, Chebyshev>(b0, xy0[s], z + 8 * idx0[s]);
            insertPoint<K, Chebyshev>(b1, xy1[s], z + 8 * idx1[s]);
        }
        for (int s = both; s < n0; ++s) insertPoint<K, Chebyshev>(b0, xy0[s], z + 8 * idx0[s]);
        for (int s = both; s < n1; ++s) insertPoint<K, Chebyshev>(b1, xy1[s], z + 8 * idx1[s]);
    }
    for (int m = 0; m < K; ++m) store8(best + m * 512, b0[m]), store8(best + m * 512 + 8, b1[m]);
}

/// Rows go in pairs where the two rows' k lists fit in registers: AVX-512 (32 registers of 8
/// doubles), AVX2 for k ≤ 2 (16 registers of 4). Elsewhere the pair spills and one row at a time
/// is faster (scalar 2.6×, bench/ kernels section).
template <int K>
#if defined(__AVX512F__)
constexpr bool kPairRows = true;
#elif defined(__AVX2__)
constexpr bool kPairRows = K <= 2;
#else
constexpr bool kPairRows = false;
#endif

/// Masked: rows outside pts.rows are skipped (a separate instance, so that the full search keeps
/// its loop free of the test). Rows go in pairs where both are wanted.
template <int K, bool Chebyshev, bool Masked>
void worleyKeysK(const WorleyLeafPoints& pts, double* __restrict best)
{
    for (int i = 0; i < kLeafDim; ++i) {
        const double* __restrict xi = pts.x + std::size_t(pts.stride) * i;
        for (int j = 0; j < kLeafDim; j += 2) {
            const double* __restrict yj = pts.y + std::size_t(pts.stride) * j;
            const int row = 64 * i + 8 * j;
            const bool want0 = !Masked || ((pts.rows >> (8 * i + j)) & 1u);
            const bool want1 = !Masked || ((pts.rows >> (8 * i + j + 1)) & 1u);
            if (kPairRows<K> && want0 && want1) {
                keysOfRowPair<K, Chebyshev>(pts, xi, yj, best + row);
                continue;
            }
            for (int r = 0; r < 2; ++r) {
                if (r == 0 ? want0 : want1) {
                    keysOfRow<K, Chebyshev>(pts, xi, yj + r * pts.stride, best + row + 8 * r);
                } else {
                    for (int m = 0; m < K; ++m)
                        store8(best + m * 512 + row + 8 * r, splat8(kNoKey));
                }
            }
        }
    }
}

template <bool Chebyshev, bool Masked>
void worleyKeysMetric(const WorleyLeafPoints& pts, int k, double* best)
{
    switch (k) {
        case 1: worleyKeysK<1, Chebyshev, Masked>(pts, best); return;
        case 2: worleyKeysK<2, Chebyshev, Masked>(pts, best); return;
        case 3: worleyKeysK<3, Chebyshev, Masked>(pts, best); return;
        default: worleyKeysK<4, Chebyshev, Masked>(pts, best); return;
    }
}

void worleyKeys(const WorleyLeafPoints& pts, int k, bool chebyshev, double* best)
{
    const bool masked = pts.rows != ~uint64_t(0);
    if (chebyshev) {
        masked ? worleyKeysMetric<true, true>(pts, k, best)
               : worleyKeysMetric<true, false>(pts, k, best);
    } else {
        masked ? worleyKeysMetric<false, true>(pts, k, best)
               : worleyKeysMetric<false, false>(pts, k, best);
    }
}

/// SplitMix64's finaliser, detail::mix64 (Hash.h) restated here so that no inline function with
/// external linkage is compiled with this file's instruction set. Integer arithmetic: the same
/// bits on every path.
inline uint64_t splitMix(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// detail::uniform53: the top 53 bits times 2⁻⁵³ (exact).
inline double unit53(uint64_t r)
{
    return double(int64_t(r >> 11)) * 0x1.0p-53;
}

void worleyCubeHashes(const uint64_t* __restrict key, int n, uint64_t* __restrict hash,
                      double* __restrict u)
{
    for (int c = 0; c < n; ++c) {
        const uint64_t h = splitMix(key[c]);
        hash[c] = h;
        u[c] = unit53(splitMix(h));
    }
}

void worleyOffsets(const uint64_t* __restrict state, int n, double* __restrict x,
                   double* __restrict y, double* __restrict z)
{
    constexpr uint64_t kGolden = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < n; ++i) {
        x[i] = unit53(splitMix(state[i]));
        y[i] = unit53(splitMix(state[i] + kGolden));
        z[i] = unit53(splitMix(state[i] + 2 * kGolden));
    }
}

template <bool Square>
inline double axisKeyOf(double v)
{
    if constexpr (Square) {
        return v * v;
    } else {
        return __builtin_fabs(v);
    }
}

#if defined(__AVX512F__)
/// Entries of a table held in two AVX-512 registers (tableLookup8). A leaf's gathered box spans at
/// most kMaxSpan + 3 = 15 cube coordinates (WorleyLeaf.cc), so the wider case below is a guard.
constexpr int kTableEntries = 16;

/// prunePoints' bounds lo and hi of the points of the whole blocks of 8 (the same expressions,
/// lane by lane; the end voxels' base values from registers, as registerAxisTables); returns the
/// points done (0 where an axis has more than 16 cube coordinates).
template <bool Square>
int keyBoundsOfBlocks(const WorleyTableInput& in, double* __restrict lo, double* __restrict hi)
{
    const int blocks = in.count & ~7;
    alignas(64) double ends[3][2][kTableEntries];
    for (int a = 0; a < 3; ++a) {
        if (in.width[a] > kTableEntries) return 0;
        // Only the rows of the box (the caller writes those alone).
        for (int u = 0; u < kTableEntries; ++u) {
            ends[a][0][u] = u < in.width[a] ? in.base[a][8 * u] : 0.0;
            ends[a][1][u] = u < in.width[a] ? in.base[a][8 * u + 7] : 0.0;
        }
    }
    const auto key = [](__m512d v) { return Square ? _mm512_mul_pd(v, v) : _mm512_abs_pd(v); };
    const __m512d zero = _mm512_setzero_pd();
    for (int p = 0; p < blocks; p += 8) {
        __m512d l = zero, h = zero;
        for (int a = 0; a < 3; ++a) {
            const __m512d o = _mm512_loadu_pd(in.offset[a] + p);
            const __m512d v0 = _mm512_add_pd(tableLookup8(ends[a][0], in.cube[a] + p).v, o);
            const __m512d v7 = _mm512_add_pd(tableLookup8(ends[a][1], in.cube[a] + p).v, o);
            const __m512d k0 = key(v0), k7 = key(v7);
            const __mmask8 fall = _mm512_cmp_pd_mask(v7, v0, _CMP_LT_OQ);  // v7 < v0
            const __m512d vLo = _mm512_mask_blend_pd(fall, v0, v7);
            const __m512d vHi = _mm512_mask_blend_pd(fall, v7, v0);
            const __m512d kLo = _mm512_mask_blend_pd(fall, k0, k7);
            const __m512d kHi = _mm512_mask_blend_pd(fall, k7, k0);
            // least = vLo >= 0 ? kLo : vHi <= 0 ? kHi : 0
            const __mmask8 up = _mm512_cmp_pd_mask(vLo, zero, _CMP_GE_OQ);
            const __mmask8 down = _mm512_cmp_pd_mask(vHi, zero, _CMP_LE_OQ);
            const __m512d least =
                _mm512_mask_blend_pd(up, _mm512_mask_blend_pd(down, zero, kHi), kLo);
            // most = k0 < k7 ? k7 : k0
            const __m512d most =
                _mm512_mask_blend_pd(_mm512_cmp_pd_mask(k0, k7, _CMP_LT_OQ), k0, k7);
            if (a == 0) {
                l = least, h = most;
            } else if (in.chebyshev) {
                // combine: a < b ? b : a
                l = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(l, least, _CMP_LT_OQ), l, least);
                h = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(h, most, _CMP_LT_OQ), h, most);
            } else {
                l = _mm512_add_pd(l, least), h = _mm512_add_pd(h, most);
            }
        }
        _mm512_storeu_pd(lo + p, l);
        _mm512_storeu_pd(hi + p, h);
    }
    return blocks;
}
#else
template <bool Square>
int keyBoundsOfBlocks(const WorleyTableInput&, double*, double*)
{
    return 0;  // every point by prunePoints' loop
}
#endif

/// Leaf-level pruning (WorleyTableInput::prune, which the caller sets only for coordinates
/// monotone along every axis). Along an axis the displacements fl(base + o) of a point to the
/// voxels t = 0..7 are then monotone too (rounding is), so its key parts over the leaf lie
/// between those of voxels 0 and 7, whichever way they run (and 0 where the sign changes between
/// them); combined in the key's own order they bound every key of the
/// point over the leaf by lo and hi. A point whose lo is above D, the k-th smallest hi, is beaten
/// at every voxel by the k points that give D, so it is among no voxel's k smallest keys: the
/// keys kept are the same multiset minus values above k others, in any order. Writes the kept
/// points' indices (in order) and returns their number, or −1 when too few are dropped to pay.
/// Where many voxels share a cube, a leaf keeps a handful of its 27 to 64 points.
template <bool Square>
int prunePoints(const WorleyTableInput& in, int32_t* __restrict index)
{
    constexpr int kMaxPoints = 256;
    const int count = in.count, k = in.order;
    if (count <= 8 || count > kMaxPoints || k < 1 || k > 4) return -1;
    alignas(64) double lo[kMaxPoints], hi[kMaxPoints];
    for (int p = keyBoundsOfBlocks<Square>(in, lo, hi); p < count; ++p) {
        double l = 0, h = 0;
        for (int a = 0; a < 3; ++a) {
            const double* b = in.base[a] + 8 * in.cube[a][p];
            const double v0 = b[0] + in.offset[a][p], v7 = b[7] + in.offset[a][p];
            const double k0 = axisKeyOf<Square>(v0), k7 = axisKeyOf<Square>(v7);
            const double vLo = v7 < v0 ? v7 : v0, vHi = v7 < v0 ? v0 : v7;
            const double kLo = v7 < v0 ? k7 : k0, kHi = v7 < v0 ? k0 : k7;
            const double least = vLo >= 0.0 ? kLo : vHi <= 0.0 ? kHi : 0.0;
            const double most = k0 < k7 ? k7 : k0;
            l = a == 0 ? least : combine(in.chebyshev, l, least);
            h = a == 0 ? most : combine(in.chebyshev, h, most);
        }
        lo[p] = l, hi[p] = h;
    }
    double d[4];
    std::fill(d, d + 4, std::numeric_limits<double>::infinity());
    for (int p = 0; p < count; ++p) {
        double v = hi[p];
        for (int m = 0; m < k; ++m) {
            const double low = v < d[m] ? v : d[m];
            v = v < d[m] ? d[m] : v;
            d[m] = low;
        }
    }
    const double bound = d[k - 1];
    int kept = 0;
    for (int p = 0; p < count; ++p) {
        index[kept] = p;
        kept += int(lo[p] <= bound);
    }
    return kept > count - count / 4 ? -1 : kept;
}

#if defined(__AVX512F__)
/// The x and y tables of all points (worleyTablesOf's unpruned loop, the same values) where both
/// axes have at most 16 cube coordinates: per voxel t the axis's base values sit in two
/// registers and each block of 8 points takes one permute instead of 8 loads. False (nothing
/// written) for wider boxes.
template <bool Square>
bool registerAxisTables(const WorleyTableInput& in, double* __restrict x, double* __restrict y)
{
    const int count = in.count;
    if (in.width[0] > kTableEntries || in.width[1] > kTableEntries) return false;
    const std::size_t stride = std::size_t(in.stride);
    for (int a = 0; a < 2; ++a) {
        const int32_t* __restrict c = in.cube[a];
        const double* __restrict o = in.offset[a];
        for (int t = 0; t < 8; ++t) {
            // Only the rows of the box (the caller writes those alone).
            alignas(64) double table[kTableEntries];
            for (int u = 0; u < kTableEntries; ++u)
                table[u] = u < in.width[a] ? in.base[a][8 * u + t] : 0.0;
            double* __restrict out = (a == 0 ? x : y) + stride * std::size_t(t);
            int p = 0;
            for (; p + 8 <= count; p += 8) {
                const D8 v = add8(tableLookup8(table, c + p), load8(o + p));
                store8(out + p, Square ? mul8(v, v) : abs8(v));
            }
            for (; p < count; ++p) out[p] = axisKeyOf<Square>(table[c[p]] + o[p]);
        }
    }
    return true;
}
#else
template <bool Square>
bool registerAxisTables(const WorleyTableInput&, double*, double*)
{
    return false;  // indexed loads (worleyTablesOf's loop)
}
#endif

template <bool Square>
int worleyTablesOf(const WorleyTableInput& in, double* __restrict x, double* __restrict y,
                   double* __restrict z)
{
    alignas(64) int32_t index[256];
    const int pruned = in.prune ? prunePoints<Square>(in, index) : -1;
    const int count = pruned < 0 ? in.count : pruned;
    const auto point = [&](int p) { return pruned < 0 ? p : index[p]; };
    const std::size_t stride = std::size_t(in.stride);
    const bool registers = pruned < 0 && registerAxisTables<Square>(in, x, y);
    for (int t = 0; t < 8 && !registers; ++t) {
        const double* __restrict bx = in.base[0] + t;
        const double* __restrict by = in.base[1] + t;
        const int32_t* __restrict cx = in.cube[0];
        const int32_t* __restrict cy = in.cube[1];
        const double* __restrict ox = in.offset[0];
        const double* __restrict oy = in.offset[1];
        double* __restrict xt = x + stride * std::size_t(t);
        double* __restrict yt = y + stride * std::size_t(t);
        if (pruned < 0) {
            for (int p = 0; p < count; ++p) {
                xt[p] = axisKeyOf<Square>(bx[8 * cx[p]] + ox[p]);
                yt[p] = axisKeyOf<Square>(by[8 * cy[p]] + oy[p]);
            }
        } else {
            for (int i = 0; i < count; ++i) {
                const int p = index[i];
                xt[i] = axisKeyOf<Square>(bx[8 * cx[p]] + ox[p]);
                yt[i] = axisKeyOf<Square>(by[8 * cy[p]] + oy[p]);
            }
        }
    }
    for (int i = 0; i < count; ++i) {
        const int p = point(i);
        const double* __restrict bz = in.base[2] + 8 * in.cube[2][p];
        const double oz = in.offset[2][p];
        for (int t = 0; t < 8; ++t) z[8 * i + t] = axisKeyOf<Square>(bz[t] + oz);
    }
    return count;
}

int worleyTables(const WorleyTableInput& in, double* x, double* y, double* z)
{
    return in.square ? worleyTablesOf<true>(in, x, y, z) : worleyTablesOf<false>(in, x, y, z);
}

void worleyFbmOctave(const double* __restrict f1, double weight, double blend, double rest,
                     double* __restrict sum)
{
    if (!f1) {
        for (int n = 0; n < 512; ++n) sum[n] += weight * (blend * 0.0 + rest);
        return;
    }
    for (int n = 0; n < 512; ++n) {
        const double x = 1.0 - f1[n];
        const double v = x < 0.0 ? 0.0 : 1.0 < x ? 1.0 : x;  // std::clamp(x, 0, 1)
        sum[n] += weight * (blend * v + rest);
    }
}

void worleyOpen(const double* __restrict gap, const double* __restrict kth, bool square,
                uint64_t* __restrict open)
{
    const D8 gz = load8(gap + 16);
    for (int i = 0; i < 8; ++i) {
        uint64_t bits = 0;
        for (int j = 0; j < 8; ++j) {
            const double gij = gap[8 + j] < gap[i] ? gap[8 + j] : gap[i];  // std::min
            const D8 g = min8(splat8(gij), gz);
            const D8 key = square ? mul8(g, g) : g;
            bits |= uint64_t(less8(key, load8(kth + 64 * i + 8 * j))) << (8 * j);
        }
        open[i] = bits;
    }
}

void sqrtArray(const double* in, int n, double* out)  // in == out allowed (element-wise)
{
    for (int i = 0; i < n; ++i) out[i] = __builtin_sqrt(in[i]);
}
