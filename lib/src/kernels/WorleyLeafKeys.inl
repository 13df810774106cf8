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

template <int K, bool Chebyshev>
void worleyKeysK(const WorleyLeafPoints& pts, double* __restrict best)
{
    constexpr int kMaxSurvivors = 1024;
    alignas(64) int32_t idx[kMaxSurvivors + 16];
    alignas(64) double xyList[kMaxSurvivors + 16];
    for (int i = 0; i < kLeafDim; ++i) {
        const double* __restrict xi = pts.x + std::size_t(pts.stride) * i;
        for (int j = 0; j < kLeafDim; ++j) {
            const double* __restrict yj = pts.y + std::size_t(pts.stride) * j;
            const int row = 64 * i + 8 * j;
            D8 b[K];
            for (int m = 0; m < K; ++m) b[m] = load8(best + m * 512 + row);
            // The nearest points against every voxel of the row...
            int p = 0;
            for (; p < pts.first; ++p) {
                insertPoint<K, Chebyshev>(b, combine(Chebyshev, xi[p], yj[p]), pts.z + 8 * p);
            }
            // ...then only the points whose (x, y) part is below the row's largest k-th key:
            // every key of a point in this row is at least its (x, y) part, so the others cannot
            // change the row. Survivors are gathered first, so the loop below has no branches
            // that depend on the data.
            const double bound = hmax8(b[K - 1]);
            while (p < pts.count) {
                int n = 0;
                for (; p < pts.count && n < kMaxSurvivors; p += 8) {
                    const D8 xy = combine8<Chebyshev>(load8(xi + p), load8(yj + p));
                    n = compress8(below8(xy, bound), p, xy, idx, xyList, n);
                }
                for (int s = 0; s < n; ++s)
                    insertPoint<K, Chebyshev>(b, xyList[s], pts.z + 8 * idx[s]);
            }
            for (int m = 0; m < K; ++m) store8(best + m * 512 + row, b[m]);
        }
    }
}

template <bool Chebyshev>
void worleyKeysMetric(const WorleyLeafPoints& pts, int k, double* best)
{
    switch (k) {
        case 1: worleyKeysK<1, Chebyshev>(pts, best); return;
        case 2: worleyKeysK<2, Chebyshev>(pts, best); return;
        case 3: worleyKeysK<3, Chebyshev>(pts, best); return;
        default: worleyKeysK<4, Chebyshev>(pts, best); return;
    }
}

void worleyKeys(const WorleyLeafPoints& pts, int k, bool chebyshev, double* best)
{
    if (chebyshev) {
        worleyKeysMetric<true>(pts, k, best);
    } else {
        worleyKeysMetric<false>(pts, k, best);
    }
}

void sqrtArray(const double* in, int n, double* out)  // in == out allowed (element-wise)
{
    for (int i = 0; i < n; ++i) out[i] = __builtin_sqrt(in[i]);
}
