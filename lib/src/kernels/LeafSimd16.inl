// The sixteen-float wrapper F16 of the leaf kernels (part of LeafKernels.inl, included inside
// its per-ISA anonymous namespace, before LeafSimd.inl): its per-ISA #ifs, as in LeafSimd.inl.

/// Sixteen floats: one zmm, two ymm or a plain array (two z rows of a leaf, or 16 voxels of a
/// yz plane). Elementwise IEEE +, ×, |x|, max and conversion from double.
#if defined(__AVX512F__)
struct F16 {
    __m512 v;
};
inline F16 load16(const float* p)
{
    return {_mm512_loadu_ps(p)};
}
inline void store16(float* p, F16 a)
{
    _mm512_storeu_ps(p, a.v);
}
/// Each lane widened to double (exact), into p[0..15].
inline void storeWide16(double* p, F16 a)
{
    _mm512_storeu_pd(p, _mm512_cvtps_pd(_mm512_castps512_ps256(a.v)));
    _mm512_storeu_pd(p + 8, _mm512_cvtps_pd(_mm512_extractf32x8_ps(a.v, 1)));
}
inline F16 splat16(float x)
{
    return {_mm512_set1_ps(x)};
}
inline F16 pair16(const float* lo, const float* hi)
{
    return {
        _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(lo)), _mm256_loadu_ps(hi), 1)};
}
inline F16 pairSplat16(float lo, float hi)
{
    return {_mm512_insertf32x8(_mm512_set1_ps(lo), _mm256_set1_ps(hi), 1)};
}
inline F16 operator+(F16 a, F16 b)
{
    return {_mm512_add_ps(a.v, b.v)};
}
inline F16 operator*(F16 a, F16 b)
{
    return {_mm512_mul_ps(a.v, b.v)};
}
inline F16 abs16(F16 a)
{
    return {_mm512_abs_ps(a.v)};
}
/// Per lane: b > a ? b : a.
inline F16 max16(F16 a, F16 b)
{
    return {_mm512_max_ps(b.v, a.v)};
}
inline float hmax16(F16 a)
{
    return _mm512_reduce_max_ps(a.v);
}
/// Sixteen doubles rounded to float.
inline F16 narrow16(const double* p)
{
    const __m256 lo = _mm512_cvtpd_ps(_mm512_loadu_pd(p));
    const __m256 hi = _mm512_cvtpd_ps(_mm512_loadu_pd(p + 8));
    return {_mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1)};
}
/// Keeps the lanes with cutoff < v < +inf, zeroes the others; returns the kept lanes' bits.
inline unsigned keepAbove16(F16& a, float cutoff)
{
    const __mmask16 on = _mm512_cmp_ps_mask(a.v, _mm512_set1_ps(cutoff), _CMP_GT_OQ) &
                         _mm512_cmp_ps_mask(a.v, _mm512_set1_ps(__builtin_inff()), _CMP_LT_OQ);
    a.v = _mm512_maskz_mov_ps(on, a.v);
    return unsigned(on);
}
#elif defined(__AVX2__)
struct F16 {
    __m256 lo, hi;
};
inline F16 load16(const float* p)
{
    return {_mm256_loadu_ps(p), _mm256_loadu_ps(p + 8)};
}
inline void store16(float* p, F16 a)
{
    _mm256_storeu_ps(p, a.lo);
    _mm256_storeu_ps(p + 8, a.hi);
}
inline void storeWide16(double* p, F16 a)
{
    _mm256_storeu_pd(p, _mm256_cvtps_pd(_mm256_castps256_ps128(a.lo)));
    _mm256_storeu_pd(p + 4, _mm256_cvtps_pd(_mm256_extractf128_ps(a.lo, 1)));
    _mm256_storeu_pd(p + 8, _mm256_cvtps_pd(_mm256_castps256_ps128(a.hi)));
    _mm256_storeu_pd(p + 12, _mm256_cvtps_pd(_mm256_extractf128_ps(a.hi, 1)));
}
inline F16 splat16(float x)
{
    return {_mm256_set1_ps(x), _mm256_set1_ps(x)};
}
inline F16 pair16(const float* lo, const float* hi)
{
    return {_mm256_loadu_ps(lo), _mm256_loadu_ps(hi)};
}
inline F16 pairSplat16(float lo, float hi)
{
    return {_mm256_set1_ps(lo), _mm256_set1_ps(hi)};
}
inline F16 operator+(F16 a, F16 b)
{
    return {_mm256_add_ps(a.lo, b.lo), _mm256_add_ps(a.hi, b.hi)};
}
inline F16 operator*(F16 a, F16 b)
{
    return {_mm256_mul_ps(a.lo, b.lo), _mm256_mul_ps(a.hi, b.hi)};
}
inline F16 abs16(F16 a)
{
    const __m256 m = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    return {_mm256_and_ps(a.lo, m), _mm256_and_ps(a.hi, m)};
}
inline F16 max16(F16 a, F16 b)
{
    return {_mm256_max_ps(b.lo, a.lo), _mm256_max_ps(b.hi, a.hi)};
}
inline float hmax16(F16 a)
{
    alignas(32) float m[16];
    store16(m, a);
    float r = m[0];
    for (int q = 1; q < 16; ++q) r = m[q] > r ? m[q] : r;
    return r;
}
inline __m256 narrowHalf(const double* p)
{
    const __m128 lo = _mm256_cvtpd_ps(_mm256_loadu_pd(p));
    const __m128 hi = _mm256_cvtpd_ps(_mm256_loadu_pd(p + 4));
    return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
}
inline F16 narrow16(const double* p)
{
    return {narrowHalf(p), narrowHalf(p + 8)};
}
inline unsigned keepAbove16(F16& a, float cutoff)
{
    const __m256 cut = _mm256_set1_ps(cutoff), inf = _mm256_set1_ps(__builtin_inff());
    const auto keep = [&](__m256& v) {
        const __m256 on =
            _mm256_and_ps(_mm256_cmp_ps(v, cut, _CMP_GT_OQ), _mm256_cmp_ps(v, inf, _CMP_LT_OQ));
        v = _mm256_and_ps(on, v);
        return unsigned(_mm256_movemask_ps(on));
    };
    const unsigned lo = keep(a.lo);
    return lo | (keep(a.hi) << 8);
}
#else
struct F16 {
    float v[16];
};
inline F16 load16(const float* p)
{
    F16 r;
    for (int q = 0; q < 16; ++q) r.v[q] = p[q];
    return r;
}
inline void store16(float* p, F16 a)
{
    for (int q = 0; q < 16; ++q) p[q] = a.v[q];
}
inline void storeWide16(double* p, F16 a)
{
    for (int q = 0; q < 16; ++q) p[q] = double(a.v[q]);
}
inline F16 splat16(float x)
{
    F16 r;
    for (int q = 0; q < 16; ++q) r.v[q] = x;
    return r;
}
inline F16 pair16(const float* lo, const float* hi)
{
    F16 r;
    for (int q = 0; q < 8; ++q) r.v[q] = lo[q], r.v[8 + q] = hi[q];
    return r;
}
inline F16 pairSplat16(float lo, float hi)
{
    F16 r;
    for (int q = 0; q < 8; ++q) r.v[q] = lo, r.v[8 + q] = hi;
    return r;
}
inline F16 operator+(F16 a, F16 b)
{
    for (int q = 0; q < 16; ++q) a.v[q] = a.v[q] + b.v[q];
    return a;
}
inline F16 operator*(F16 a, F16 b)
{
    for (int q = 0; q < 16; ++q) a.v[q] = a.v[q] * b.v[q];
    return a;
}
inline F16 abs16(F16 a)
{
    for (int q = 0; q < 16; ++q) a.v[q] = __builtin_fabsf(a.v[q]);
    return a;
}
inline F16 max16(F16 a, F16 b)
{
    for (int q = 0; q < 16; ++q) a.v[q] = b.v[q] > a.v[q] ? b.v[q] : a.v[q];
    return a;
}
inline float hmax16(F16 a)
{
    float r = a.v[0];
    for (int q = 1; q < 16; ++q) r = a.v[q] > r ? a.v[q] : r;
    return r;
}
inline F16 narrow16(const double* p)
{
    F16 r;
    for (int q = 0; q < 16; ++q) r.v[q] = float(p[q]);
    return r;
}
inline unsigned keepAbove16(F16& a, float cutoff)
{
    unsigned bits = 0;
    for (int q = 0; q < 16; ++q) {
        const bool on = a.v[q] > cutoff && a.v[q] < __builtin_inff();
        a.v[q] = on ? a.v[q] : 0.0f;
        bits |= unsigned(on) << q;
    }
    return bits;
}
#endif
