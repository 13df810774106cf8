// SIMD wrapper types of the leaf kernels (part of LeafKernels.inl, included inside its
// per-ISA anonymous namespace): every per-ISA #if of the kernels is here, the kernel bodies are
// written once against F16, F8, I8 and D8. Each operation is the same IEEE operation on every
// form, lane by lane, so every form gives the same bits.
// F16 is in LeafSimd16.inl.

/// Eight floats (one z row of a leaf) and eight int32 lanes: one ymm or a plain array.
/// Elementwise IEEE +, −, × only.
#if defined(__AVX2__)
struct F8 {
    __m256 v;
};
struct I8 {
    __m256i v;
};
inline F8 load8(const float* p)
{
    return {_mm256_loadu_ps(p)};
}
inline void store8(float* p, F8 a)
{
    _mm256_storeu_ps(p, a.v);
}
inline F8 splat8f(float x)
{
    return {_mm256_set1_ps(x)};
}
inline F8 operator+(F8 a, F8 b)
{
    return {_mm256_add_ps(a.v, b.v)};
}
inline F8 operator-(F8 a, F8 b)
{
    return {_mm256_sub_ps(a.v, b.v)};
}
inline F8 operator*(F8 a, F8 b)
{
    return {_mm256_mul_ps(a.v, b.v)};
}
#if defined(__AVX512F__) && defined(__AVX512VL__)
/// codes[idx[k]] for 16 byte codes and 8 indices below 16.
inline I8 pickCodes(const uint8_t* codes, const int32_t* idx)
{
    const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
    const __m256i lo =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes)));
    const __m256i hi =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes + 8)));
    return {_mm256_permutex2var_epi32(lo, i, hi)};
}
/// table[h[k]] for a 16-entry table aligned to 32 bytes.
inline F8 lookup16(const float* table, I8 h)
{
    return {_mm256_permutex2var_ps(_mm256_load_ps(table), h.v, _mm256_load_ps(table + 8))};
}
#else
/// A 16-entry lookup from two 8-entry permutes (vpermd uses the index's low 3 bits).
inline __m256i pick16(__m256i lo, __m256i hi, __m256i idx)
{
    const __m256i high = _mm256_cmpgt_epi32(idx, _mm256_set1_epi32(7));
    return _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(lo, idx),
                              _mm256_permutevar8x32_epi32(hi, idx), high);
}
inline I8 pickCodes(const uint8_t* codes, const int32_t* idx)
{
    const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
    const __m256i lo =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes)));
    const __m256i hi =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes + 8)));
    return {pick16(lo, hi, i)};
}
inline F8 lookup16(const float* table, I8 h)
{
    const __m256i lo = _mm256_castps_si256(_mm256_load_ps(table));
    const __m256i hi = _mm256_castps_si256(_mm256_load_ps(table + 8));
    return {_mm256_castsi256_ps(pick16(lo, hi, h.v))};
}
#endif
#else
struct F8 {
    float v[8];
};
struct I8 {
    int32_t v[8];
};
inline F8 load8(const float* p)
{
    F8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = p[q];
    return r;
}
inline void store8(float* p, F8 a)
{
    for (int q = 0; q < 8; ++q) p[q] = a.v[q];
}
inline F8 splat8f(float x)
{
    F8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = x;
    return r;
}
inline F8 operator+(F8 a, F8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] + b.v[q];
    return a;
}
inline F8 operator-(F8 a, F8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] - b.v[q];
    return a;
}
inline F8 operator*(F8 a, F8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] * b.v[q];
    return a;
}
inline I8 pickCodes(const uint8_t* codes, const int32_t* idx)
{
    I8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = codes[idx[q]];
    return r;
}
inline F8 lookup16(const float* table, I8 h)
{
    F8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = table[h.v[q]];
    return r;
}
#endif

/// Sixteen hash codes from consecutive permutation entries: out[k] = perm[k] & 15 (a byte
/// loop every vectorising build turns into one load, and, store).
inline void codes16(const uint8_t* __restrict perm, uint8_t* __restrict out)
{
    for (int k = 0; k < 16; ++k) out[k] = uint8_t(perm[k] & 15);
}

/// Two lattice columns at once (sixteen int32 lanes, column a in lanes 0–7, b in 8–15):
/// pickCodes2 is pickCodes of each column, lookup16x is lookup16 lane by lane, storeSplit16
/// stores lanes 0–7 to lo and 8–15 to hi.
#if defined(__AVX512F__) && defined(__AVX512VL__)
struct I16 {
    __m512i v;
};
inline I16 pickCodes2(const uint8_t* a, const uint8_t* b, const int32_t* idx)
{
    const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
    const __m512i both = _mm512_inserti64x4(_mm512_castsi256_si512(i),
                                            _mm256_add_epi32(i, _mm256_set1_epi32(16)), 1);
    const __m512i ca = _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a)));
    const __m512i cb = _mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(b)));
    return {_mm512_permutex2var_epi32(ca, both, cb)};
}
inline F16 lookup16x(const float* table, I16 h)
{
    return {_mm512_permutexvar_ps(h.v, _mm512_load_ps(table))};
}
inline void storeSplit16(float* lo, float* hi, F16 a)
{
    _mm256_storeu_ps(lo, _mm512_castps512_ps256(a.v));
    _mm256_storeu_ps(hi, _mm512_extractf32x8_ps(a.v, 1));
}
#else
struct I16 {
    I8 lo, hi;
};
inline I16 pickCodes2(const uint8_t* a, const uint8_t* b, const int32_t* idx)
{
    return {pickCodes(a, idx), pickCodes(b, idx)};
}
#if defined(__AVX2__)
inline F16 join16(F8 lo, F8 hi)
{
    return {lo.v, hi.v};
}
inline void storeSplit16(float* lo, float* hi, F16 a)
{
    _mm256_storeu_ps(lo, a.lo);
    _mm256_storeu_ps(hi, a.hi);
}
#else
inline F16 join16(F8 lo, F8 hi)
{
    F16 r;
    for (int q = 0; q < 8; ++q) r.v[q] = lo.v[q], r.v[8 + q] = hi.v[q];
    return r;
}
inline void storeSplit16(float* lo, float* hi, F16 a)
{
    for (int q = 0; q < 8; ++q) lo[q] = a.v[q], hi[q] = a.v[8 + q];
}
#endif
inline F16 lookup16x(const float* table, I16 h)
{
    return join16(lookup16(table, h.lo), lookup16(table, h.hi));
}
#endif

/// compress8 lane by lane (every form but AVX-512VL).
template <typename D>
inline int compress8Scalar(unsigned bits, int p, D xy, int32_t* __restrict idx,
                           double* __restrict xyOut, int n)
{
    alignas(64) double xs[8];
    store8(xs, xy);
    for (int q = 0; q < 8; ++q) {
        idx[n] = p + q;
        xyOut[n] = xs[q];
        n += int((bits >> q) & 1u);
    }
    return n;
}

/// Eight doubles: one zmm, two ymm or a plain array. Elementwise IEEE +, −, ×, floor, min, max;
/// min and max only on the Worley keys (never NaN, never −0), where every form gives the same
/// values.
#if defined(__AVX512F__)
struct D8 {
    __m512d v;
};
inline D8 load8(const double* p)
{
    return {_mm512_loadu_pd(p)};
}
inline void store8(double* p, D8 a)
{
    _mm512_storeu_pd(p, a.v);
}
inline D8 splat8(double x)
{
    return {_mm512_set1_pd(x)};
}
inline D8 add8(D8 a, D8 b)
{
    return {_mm512_add_pd(a.v, b.v)};
}
inline D8 min8(D8 a, D8 b)
{
    return {_mm512_min_pd(a.v, b.v)};
}
inline D8 max8(D8 a, D8 b)
{
    return {_mm512_max_pd(a.v, b.v)};
}
inline double hmax8(D8 a)
{
    return _mm512_reduce_max_pd(a.v);
}
inline unsigned below8(D8 a, double bound)
{
    return unsigned(_mm512_cmp_pd_mask(a.v, _mm512_set1_pd(bound), _CMP_LT_OQ));
}
/// Bit q set when a[q] < b[q].
inline unsigned less8(D8 a, D8 b)
{
    return unsigned(_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ));
}
inline D8 sub8(D8 a, D8 b)
{
    return {_mm512_sub_pd(a.v, b.v)};
}
inline D8 mul8(D8 a, D8 b)
{
    return {_mm512_mul_pd(a.v, b.v)};
}
inline D8 floor8(D8 a)
{
    return {_mm512_roundscale_pd(a.v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)};
}
/// Whether every lane is finite (x − x == 0).
inline bool allFinite8(D8 a)
{
    return _mm512_cmp_pd_mask(_mm512_sub_pd(a.v, a.v), _mm512_setzero_pd(), _CMP_EQ_OQ) == 0xFF;
}
/// Rounded to float.
inline F8 narrow8(D8 a)
{
    return {_mm512_cvtpd_ps(a.v)};
}
/// Truncated to int32 (values in int32 range).
inline void storeTrunc8(int32_t* p, D8 a)
{
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm512_cvttpd_epi32(a.v));
}
/// |a| (exact).
inline D8 abs8(D8 a)
{
    return {_mm512_abs_pd(a.v)};
}
/// table[idx[q]] for q = 0..7, every idx[q] in [0, 16): a permute of the table's two registers.
inline D8 tableLookup8(const double* table, const int32_t* idx)
{
    const __m512i i =
        _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx)));
    return {_mm512_permutex2var_pd(_mm512_loadu_pd(table), i, _mm512_loadu_pd(table + 8))};
}
/// Appends the entries q of a block of 8 (points p..p+7) whose bit is set: index and (x, y) part.
inline int compress8(unsigned bits, int p, D8 xy, int32_t* __restrict idx, double* __restrict xyOut,
                     int n)
{
#if defined(__AVX512VL__)
    const __mmask8 m = __mmask8(bits);
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(idx + n),
        _mm256_maskz_compress_epi32(
            m, _mm256_add_epi32(_mm256_set1_epi32(p), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7))));
    _mm512_storeu_pd(xyOut + n, _mm512_maskz_compress_pd(m, xy.v));
    return n + __builtin_popcount(bits);
#else
    return compress8Scalar(bits, p, xy, idx, xyOut, n);
#endif
}
#elif defined(__AVX2__)
struct D8 {
    __m256d lo, hi;
};
inline D8 load8(const double* p)
{
    return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)};
}
inline void store8(double* p, D8 a)
{
    _mm256_storeu_pd(p, a.lo);
    _mm256_storeu_pd(p + 4, a.hi);
}
inline D8 splat8(double x)
{
    return {_mm256_set1_pd(x), _mm256_set1_pd(x)};
}
inline D8 add8(D8 a, D8 b)
{
    return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)};
}
inline D8 min8(D8 a, D8 b)
{
    return {_mm256_min_pd(a.lo, b.lo), _mm256_min_pd(a.hi, b.hi)};
}
inline D8 max8(D8 a, D8 b)
{
    return {_mm256_max_pd(a.lo, b.lo), _mm256_max_pd(a.hi, b.hi)};
}
inline double hmax8(D8 a)
{
    const __m256d m = _mm256_max_pd(a.lo, a.hi);
    const __m128d h = _mm_max_pd(_mm256_castpd256_pd128(m), _mm256_extractf128_pd(m, 1));
    return _mm_cvtsd_f64(_mm_max_sd(h, _mm_unpackhi_pd(h, h)));
}
inline unsigned below8(D8 a, double bound)
{
    const __m256d b = _mm256_set1_pd(bound);
    return unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a.lo, b, _CMP_LT_OQ))) |
           (unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a.hi, b, _CMP_LT_OQ))) << 4);
}
inline unsigned less8(D8 a, D8 b)
{
    return unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a.lo, b.lo, _CMP_LT_OQ))) |
           (unsigned(_mm256_movemask_pd(_mm256_cmp_pd(a.hi, b.hi, _CMP_LT_OQ))) << 4);
}
inline D8 sub8(D8 a, D8 b)
{
    return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)};
}
inline D8 mul8(D8 a, D8 b)
{
    return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)};
}
inline D8 floor8(D8 a)
{
    return {_mm256_floor_pd(a.lo), _mm256_floor_pd(a.hi)};
}
inline bool allFinite8(D8 a)
{
    const __m256d z = _mm256_setzero_pd();
    return (_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(a.lo, a.lo), z, _CMP_EQ_OQ)) &
            _mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(a.hi, a.hi), z, _CMP_EQ_OQ))) == 0xF;
}
inline F8 narrow8(D8 a)
{
    return {_mm256_setr_m128(_mm256_cvtpd_ps(a.lo), _mm256_cvtpd_ps(a.hi))};
}
inline void storeTrunc8(int32_t* p, D8 a)
{
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p),
                        _mm256_setr_m128i(_mm256_cvttpd_epi32(a.lo), _mm256_cvttpd_epi32(a.hi)));
}
inline int compress8(unsigned bits, int p, D8 xy, int32_t* __restrict idx, double* __restrict xyOut,
                     int n)
{
    return compress8Scalar(bits, p, xy, idx, xyOut, n);
}
#else
struct D8 {
    double v[8];
};
inline D8 load8(const double* p)
{
    D8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = p[q];
    return r;
}
inline void store8(double* p, D8 a)
{
    for (int q = 0; q < 8; ++q) p[q] = a.v[q];
}
inline D8 splat8(double x)
{
    D8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = x;
    return r;
}
inline D8 add8(D8 a, D8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] + b.v[q];
    return a;
}
inline D8 min8(D8 a, D8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] < b.v[q] ? a.v[q] : b.v[q];
    return a;
}
inline D8 max8(D8 a, D8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] > b.v[q] ? a.v[q] : b.v[q];
    return a;
}
inline double hmax8(D8 a)
{
    double m = a.v[0];
    for (int q = 1; q < 8; ++q) m = a.v[q] > m ? a.v[q] : m;
    return m;
}
inline unsigned below8(D8 a, double bound)
{
    unsigned bits = 0;
    for (int q = 0; q < 8; ++q) bits |= unsigned(a.v[q] < bound) << q;
    return bits;
}
inline unsigned less8(D8 a, D8 b)
{
    unsigned bits = 0;
    for (int q = 0; q < 8; ++q) bits |= unsigned(a.v[q] < b.v[q]) << q;
    return bits;
}
inline D8 sub8(D8 a, D8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] - b.v[q];
    return a;
}
inline D8 mul8(D8 a, D8 b)
{
    for (int q = 0; q < 8; ++q) a.v[q] = a.v[q] * b.v[q];
    return a;
}
inline D8 floor8(D8 a)
{
    for (int q = 0; q < 8; ++q) a.v[q] = __builtin_floor(a.v[q]);
    return a;
}
inline bool allFinite8(D8 a)
{
    bool finite = true;
    for (int q = 0; q < 8; ++q) finite = finite && a.v[q] - a.v[q] == 0.0;
    return finite;
}
inline F8 narrow8(D8 a)
{
    F8 r;
    for (int q = 0; q < 8; ++q) r.v[q] = float(a.v[q]);
    return r;
}
inline void storeTrunc8(int32_t* p, D8 a)
{
    for (int q = 0; q < 8; ++q) p[q] = int32_t(a.v[q]);
}
inline int compress8(unsigned bits, int p, D8 xy, int32_t* __restrict idx, double* __restrict xyOut,
                     int n)
{
    return compress8Scalar(bits, p, xy, idx, xyOut, n);
}
#endif
