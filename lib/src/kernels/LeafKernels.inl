// Leaf kernels, compiled once per instruction set: LeafKernels{Scalar,Sse2,Avx2,Avx512}.cc define
// VDBNOISE_KERNEL_NS and include this file with their own compiler flags.
//
// Rules (see detail/LeafKernels.h): IEEE +, −, ×, min, max, comparisons only, in the same order
// per voxel on every path; no reductions across voxels; nothing here is inline with external
// linkage (everything sits in an anonymous namespace inside the per-ISA namespace), so no
// AVX-512 code can leak into the baseline paths through the linker.

#include "vdbnoise/detail/KernelAbi.h"
#include "vdbnoise/detail/PerlinPerm.h"

#include <cstddef>
#include <cstdint>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

// GCC 12's AVX-512 intrinsics (_mm512_undefined_pd inside min/max/extract/convert) trip
// -Wuninitialized falsely (GCC bug 105593, fixed in GCC 13).
#if defined(__AVX512F__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#ifndef VDBNOISE_KERNEL_NS
#error "define VDBNOISE_KERNEL_NS before including LeafKernels.inl"
#endif

namespace vdbnoise::detail {


namespace VDBNOISE_KERNEL_NS {

namespace {

constexpr const float* kGradX = kGridGradX;
constexpr const float* kGradY = kGridGradY;
constexpr const float* kGradZ = kGridGradZ;

constexpr int kMaxColumns = kMaxLeafLattice;  // per lattice x coordinate: all y coordinates

/// Sixteen floats: one zmm, two ymm or a plain array (two z rows of a leaf, or 16 voxels of a
/// yz plane). Elementwise IEEE + and × only.
#if defined(__AVX512F__)
struct F16 {
    __m512 v;
};
inline F16 load16(const float* p) { return {_mm512_loadu_ps(p)}; }
inline void store16(float* p, F16 a) { _mm512_storeu_ps(p, a.v); }
inline F16 splat16(float x) { return {_mm512_set1_ps(x)}; }
inline F16 pair16(const float* lo, const float* hi)
{
    return {_mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(lo)), _mm256_loadu_ps(hi), 1)};
}
inline F16 pairSplat16(float lo, float hi)
{
    return {_mm512_insertf32x8(_mm512_set1_ps(lo), _mm256_set1_ps(hi), 1)};
}
inline F16 operator+(F16 a, F16 b) { return {_mm512_add_ps(a.v, b.v)}; }
inline F16 operator*(F16 a, F16 b) { return {_mm512_mul_ps(a.v, b.v)}; }
inline F16 abs16(F16 a) { return {_mm512_abs_ps(a.v)}; }
#elif defined(__AVX2__)
struct F16 {
    __m256 lo, hi;
};
inline F16 load16(const float* p) { return {_mm256_loadu_ps(p), _mm256_loadu_ps(p + 8)}; }
inline void store16(float* p, F16 a)
{
    _mm256_storeu_ps(p, a.lo);
    _mm256_storeu_ps(p + 8, a.hi);
}
inline F16 splat16(float x) { return {_mm256_set1_ps(x), _mm256_set1_ps(x)}; }
inline F16 pair16(const float* lo, const float* hi) { return {_mm256_loadu_ps(lo), _mm256_loadu_ps(hi)}; }
inline F16 pairSplat16(float lo, float hi) { return {_mm256_set1_ps(lo), _mm256_set1_ps(hi)}; }
inline F16 operator+(F16 a, F16 b) { return {_mm256_add_ps(a.lo, b.lo), _mm256_add_ps(a.hi, b.hi)}; }
inline F16 operator*(F16 a, F16 b) { return {_mm256_mul_ps(a.lo, b.lo), _mm256_mul_ps(a.hi, b.hi)}; }
inline F16 abs16(F16 a)
{
    const __m256 m = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    return {_mm256_and_ps(a.lo, m), _mm256_and_ps(a.hi, m)};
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
#endif

/// Stage 1 for one lattice column (x, y): the z contraction for each of the 8 z voxels,
/// q[0..7] = Qx, q[8..15] = Qy, q[16..23] = Qz.
inline void zContract(const PerlinAxisTable& Z, const uint8_t* codes, float* __restrict q)
{
#if defined(__AVX512F__) && defined(__AVX512VL__)
    const __m256i i0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(Z.corner0));
    const __m256i i1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(Z.corner1));
    const __m256i clo = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes)));
    const __m256i chi = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes + 8)));
    const __m256i h0 = _mm256_permutex2var_epi32(clo, i0, chi);
    const __m256i h1 = _mm256_permutex2var_epi32(clo, i1, chi);
    const auto grad = [](const float* g, __m256i h) {
        return _mm256_permutex2var_ps(_mm256_load_ps(g), h, _mm256_load_ps(g + 8));
    };
    const __m256 w0 = _mm256_loadu_ps(Z.w0), w1 = _mm256_loadu_ps(Z.w1);
    const __m256 a0 = _mm256_loadu_ps(Z.a0), a1 = _mm256_loadu_ps(Z.a1);
    _mm256_storeu_ps(q, _mm256_add_ps(_mm256_mul_ps(w0, grad(kGradX, h0)),
                                      _mm256_mul_ps(w1, grad(kGradX, h1))));
    _mm256_storeu_ps(q + 8, _mm256_add_ps(_mm256_mul_ps(w0, grad(kGradY, h0)),
                                          _mm256_mul_ps(w1, grad(kGradY, h1))));
    _mm256_storeu_ps(q + 16, _mm256_add_ps(_mm256_mul_ps(a0, grad(kGradZ, h0)),
                                           _mm256_mul_ps(a1, grad(kGradZ, h1))));
#elif defined(__AVX2__)
    const __m256i i0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(Z.corner0));
    const __m256i i1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(Z.corner1));
    const __m256i clo = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes)));
    const __m256i chi = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(codes + 8)));
    const __m256i seven = _mm256_set1_epi32(7);
    // 16-entry lookups from two 8-entry permutes (vpermd uses the index's low 3 bits).
    const auto pick = [&](__m256i lo, __m256i hi, __m256i idx) {
        const __m256i high = _mm256_cmpgt_epi32(idx, seven);
        return _mm256_blendv_epi8(_mm256_permutevar8x32_epi32(lo, idx),
                                  _mm256_permutevar8x32_epi32(hi, idx), high);
    };
    const __m256i h0 = pick(clo, chi, i0), h1 = pick(clo, chi, i1);
    const auto grad = [&](const float* g, __m256i h) {
        const __m256i lo = _mm256_castps_si256(_mm256_load_ps(g));
        const __m256i hi = _mm256_castps_si256(_mm256_load_ps(g + 8));
        return _mm256_castsi256_ps(pick(lo, hi, h));
    };
    const __m256 w0 = _mm256_loadu_ps(Z.w0), w1 = _mm256_loadu_ps(Z.w1);
    const __m256 a0 = _mm256_loadu_ps(Z.a0), a1 = _mm256_loadu_ps(Z.a1);
    _mm256_storeu_ps(q, _mm256_add_ps(_mm256_mul_ps(w0, grad(kGradX, h0)),
                                      _mm256_mul_ps(w1, grad(kGradX, h1))));
    _mm256_storeu_ps(q + 8, _mm256_add_ps(_mm256_mul_ps(w0, grad(kGradY, h0)),
                                          _mm256_mul_ps(w1, grad(kGradY, h1))));
    _mm256_storeu_ps(q + 16, _mm256_add_ps(_mm256_mul_ps(a0, grad(kGradZ, h0)),
                                           _mm256_mul_ps(a1, grad(kGradZ, h1))));
#else
    for (int k = 0; k < kLeafDim; ++k) {
        const int h0 = codes[Z.corner0[k]], h1 = codes[Z.corner1[k]];
        q[k] = Z.w0[k] * kGradX[h0] + Z.w1[k] * kGradX[h1];
        q[8 + k] = Z.w0[k] * kGradY[h0] + Z.w1[k] * kGradY[h1];
        q[16 + k] = Z.a0[k] * kGradZ[h0] + Z.a1[k] * kGradZ[h1];
    }
#endif
}

/// Stage 1 when all 8 z voxels share one lattice cell: gradients are the same for every lane.
inline void zContractOneCell(const PerlinAxisTable& Z, int h0, int h1, float* __restrict q)
{
    const float g0x = kGradX[h0], g0y = kGradY[h0], g0z = kGradZ[h0];
    const float g1x = kGradX[h1], g1y = kGradY[h1], g1z = kGradZ[h1];
    for (int k = 0; k < kLeafDim; ++k) {
        q[k] = Z.w0[k] * g0x + Z.w1[k] * g1x;
        q[8 + k] = Z.w0[k] * g0y + Z.w1[k] * g1y;
        q[16 + k] = Z.a0[k] * g0z + Z.a1[k] * g1z;
    }
}

/// The combination of an octave's values v into the running sum.
template <OctaveOp Op>
inline F16 combineOctave(F16 sum, F16 v, F16 w, F16 t, F16 c)
{
    if constexpr (Op == OctaveOp::Store) {
        return v;
    } else if constexpr (Op == OctaveOp::Add) {
        return sum + w * v;
    } else if constexpr (Op == OctaveOp::AddAbs) {
        return sum + w * abs16(v);
    } else {
        return sum + w * (c + t * abs16(v));
    }
}

template <OctaveOp Op>
void perlinOctaveOp(const PerlinAxisTable* axes, float w, float t, float c, float* __restrict sum)
{
    const PerlinAxisTable& X = axes[0];
    const PerlinAxisTable& Y = axes[1];
    const PerlinAxisTable& Z = axes[2];
    const uint8_t* P = kPerlinPerm;
    const bool oneZCell = Z.count == 2;

    // Stages 1 and 2 per lattice x coordinate: R and S over the 64 (y, z) voxels.
    alignas(64) float r[kMaxLeafLattice][64];
    alignas(64) float s[kMaxLeafLattice][64];
    alignas(64) float q[kMaxColumns][24];
    // Hash codes of every lattice point first (bytes, so that the vector loads of stage 1 come
    // long after the scalar stores and never wait on store forwarding).
    alignas(16) uint8_t codes[kMaxLeafLattice][kMaxLeafLattice][kMaxLeafLattice];
    for (int xi = 0; xi < X.count; ++xi) {
        const int px = P[X.lattice[xi]];
        for (int yi = 0; yi < Y.count; ++yi) {
            const int pxy = P[px + Y.lattice[yi]];
            uint8_t* c = codes[xi][yi];
            if (oneZCell) {
                c[0] = P[pxy + Z.lattice[0]] & 15;
                c[1] = P[pxy + Z.lattice[1]] & 15;
                continue;
            }
            // zContract reads 8 or 16 codes; those past the count are padding (0).
            const int padded = Z.count <= 8 ? 8 : 16;
            for (int zi = 0; zi < padded; ++zi) c[zi] = zi < Z.count ? P[pxy + Z.lattice[zi]] & 15 : 0;
        }
    }
    for (int xi = 0; xi < X.count; ++xi) {
        // Stage 1: the z contraction of each column.
        for (int yi = 0; yi < Y.count; ++yi) {
            if (oneZCell) {
                zContractOneCell(Z, codes[xi][yi][0], codes[xi][yi][1], q[yi]);
            } else {
                zContract(Z, codes[xi][yi], q[yi]);
            }
        }
        // Stage 2: the y contraction for each y voxel j, two z rows at a time.
        float* __restrict rx = r[xi];
        float* __restrict sx = s[xi];
        if (Y.count == 2) {
            // One y cell: every row reads the same two columns.
            const F16 qx0 = pair16(q[0], q[0]), qy0 = pair16(q[0] + 8, q[0] + 8), qz0 = pair16(q[0] + 16, q[0] + 16);
            const F16 qx1 = pair16(q[1], q[1]), qy1 = pair16(q[1] + 8, q[1] + 8), qz1 = pair16(q[1] + 16, q[1] + 16);
            for (int j = 0; j < kLeafDim; j += 2) {
                const F16 wy0 = pairSplat16(Y.w0[j], Y.w0[j + 1]), wy1 = pairSplat16(Y.w1[j], Y.w1[j + 1]);
                const F16 ay0 = pairSplat16(Y.a0[j], Y.a0[j + 1]), ay1 = pairSplat16(Y.a1[j], Y.a1[j + 1]);
                store16(rx + 8 * j, wy0 * qx0 + wy1 * qx1);
                store16(sx + 8 * j, (ay0 * qy0 + ay1 * qy1) + (wy0 * qz0 + wy1 * qz1));
            }
            continue;
        }
        for (int j = 0; j < kLeafDim; j += 2) {
            const float* a0 = q[Y.corner0[j]];
            const float* a1 = q[Y.corner1[j]];
            const float* b0 = q[Y.corner0[j + 1]];
            const float* b1 = q[Y.corner1[j + 1]];
            const F16 wy0 = pairSplat16(Y.w0[j], Y.w0[j + 1]), wy1 = pairSplat16(Y.w1[j], Y.w1[j + 1]);
            const F16 ay0 = pairSplat16(Y.a0[j], Y.a0[j + 1]), ay1 = pairSplat16(Y.a1[j], Y.a1[j + 1]);
            store16(rx + 8 * j, wy0 * pair16(a0, b0) + wy1 * pair16(a1, b1));
            store16(sx + 8 * j, (ay0 * pair16(a0 + 8, b0 + 8) + ay1 * pair16(a1 + 8, b1 + 8)) +
                                    (wy0 * pair16(a0 + 16, b0 + 16) + wy1 * pair16(a1 + 16, b1 + 16)));
        }
    }
    // Stage 3: the x contraction for each x voxel i, combined into the sum. Consecutive voxels of
    // one x cell share R and S, which stay in registers across them.
    const F16 wv = splat16(w), tv = splat16(t), cv = splat16(c);
    for (int i0 = 0; i0 < kLeafDim;) {
        const int x0 = X.corner0[i0], x1 = X.corner1[i0];
        int i1 = i0 + 1;
        while (i1 < kLeafDim && X.corner0[i1] == x0) ++i1;
        F16 r0[4], s0[4], r1[4], s1[4];
        for (int c4 = 0; c4 < 4; ++c4) {
            r0[c4] = load16(r[x0] + 16 * c4), s0[c4] = load16(s[x0] + 16 * c4);
            r1[c4] = load16(r[x1] + 16 * c4), s1[c4] = load16(s[x1] + 16 * c4);
        }
        for (int i = i0; i < i1; ++i) {
            const F16 ax0 = splat16(X.a0[i]), wx0 = splat16(X.w0[i]);
            const F16 ax1 = splat16(X.a1[i]), wx1 = splat16(X.w1[i]);
            for (int c4 = 0; c4 < 4; ++c4) {
                const F16 v = (ax0 * r0[c4] + wx0 * s0[c4]) + (ax1 * r1[c4] + wx1 * s1[c4]);
                float* out = sum + 64 * i + 16 * c4;
                store16(out, combineOctave<Op>(Op == OctaveOp::Store ? v : load16(out), v, wv, tv, cv));
            }
        }
        i0 = i1;
    }
}

void perlinOctave(const PerlinAxisTable* axes, OctaveOp op, float w, float t, float c, float* sum)
{
    switch (op) {
    case OctaveOp::Store: perlinOctaveOp<OctaveOp::Store>(axes, w, t, c, sum); return;
    case OctaveOp::Add: perlinOctaveOp<OctaveOp::Add>(axes, w, t, c, sum); return;
    case OctaveOp::AddAbs: perlinOctaveOp<OctaveOp::AddAbs>(axes, w, t, c, sum); return;
    case OctaveOp::AddLerpAbs: perlinOctaveOp<OctaveOp::AddLerpAbs>(axes, w, t, c, sum); return;
    }
}

/// One axis table for the coordinates lambda·q[t]: exactly gridAxisValue (LeafKernels.cc) per
/// voxel, with the cell residue computed as fl − 256·floor(fl/256), which equals
/// int64(fl) & 255 (and fmod's residue beyond int64) for every finite fl, without conversions;
/// then the distinct lattice coordinates of the cells in order. False for a non-finite
/// coordinate or more than kMaxLeafLattice lattice coordinates.
inline bool axisTable(const double* __restrict q, double lambda, int32_t offset, PerlinAxisTable& T)
{
    alignas(32) int32_t cell[kLeafDim];
#if defined(__AVX512F__)
    const __m512d sv = _mm512_mul_pd(_mm512_set1_pd(lambda), _mm512_loadu_pd(q));
    if (_mm512_cmp_pd_mask(_mm512_sub_pd(sv, sv), _mm512_setzero_pd(), _CMP_EQ_OQ) != 0xFF) return false;
    const __m512d fl = _mm512_roundscale_pd(sv, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512d div = _mm512_roundscale_pd(_mm512_mul_pd(fl, _mm512_set1_pd(1.0 / 256.0)),
                                             _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512d residue = _mm512_sub_pd(fl, _mm512_mul_pd(_mm512_set1_pd(256.0), div));
    const __m256i cv = _mm256_and_si256(_mm256_add_epi32(_mm512_cvttpd_epi32(residue), _mm256_set1_epi32(offset)),
                                        _mm256_set1_epi32(255));
    _mm256_store_si256(reinterpret_cast<__m256i*>(cell), cv);
    const __m256 f = _mm512_cvtpd_ps(_mm512_sub_pd(sv, fl));
#elif defined(__AVX2__)
    const __m256d l = _mm256_set1_pd(lambda);
    const __m256d s0 = _mm256_mul_pd(l, _mm256_loadu_pd(q)), s1 = _mm256_mul_pd(l, _mm256_loadu_pd(q + 4));
    const __m256d z = _mm256_setzero_pd();
    const int finite = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(s0, s0), z, _CMP_EQ_OQ)) &
                       _mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(s1, s1), z, _CMP_EQ_OQ));
    if (finite != 0xF) return false;
    const __m256d fl0 = _mm256_floor_pd(s0), fl1 = _mm256_floor_pd(s1);
    const __m256d inv = _mm256_set1_pd(1.0 / 256.0), k256 = _mm256_set1_pd(256.0);
    const __m256d r0 = _mm256_sub_pd(fl0, _mm256_mul_pd(k256, _mm256_floor_pd(_mm256_mul_pd(fl0, inv))));
    const __m256d r1 = _mm256_sub_pd(fl1, _mm256_mul_pd(k256, _mm256_floor_pd(_mm256_mul_pd(fl1, inv))));
    const __m256i ci = _mm256_setr_m128i(_mm256_cvttpd_epi32(r0), _mm256_cvttpd_epi32(r1));
    _mm256_store_si256(reinterpret_cast<__m256i*>(cell),
                       _mm256_and_si256(_mm256_add_epi32(ci, _mm256_set1_epi32(offset)), _mm256_set1_epi32(255)));
    const __m256 f = _mm256_setr_m128(_mm256_cvtpd_ps(_mm256_sub_pd(s0, fl0)), _mm256_cvtpd_ps(_mm256_sub_pd(s1, fl1)));
#else
    alignas(32) float fs[kLeafDim];
    for (int t = 0; t < kLeafDim; ++t) {
        const double s = lambda * q[t];
        if (!(s - s == 0.0)) return false;
        const double fl = __builtin_floor(s);
        const double residue = fl - 256.0 * __builtin_floor(fl * (1.0 / 256.0));
        cell[t] = (int32_t(residue) + offset) & 255;
        fs[t] = float(s - fl);
    }
#endif
#if defined(__AVX2__)
    // fade(f) = 6t⁵ − 15t⁴ + 10t³ in pbrt's order, then the weights.
    const __m256 t3 = _mm256_mul_ps(_mm256_mul_ps(f, f), f);
    const __m256 t4 = _mm256_mul_ps(t3, f);
    const __m256 w1 = _mm256_add_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(6.0f), t4), f),
                                                  _mm256_mul_ps(_mm256_set1_ps(15.0f), t4)),
                                    _mm256_mul_ps(_mm256_set1_ps(10.0f), t3));
    const __m256 w0 = _mm256_sub_ps(_mm256_set1_ps(1.0f), w1);
    _mm256_storeu_ps(T.w0, w0);
    _mm256_storeu_ps(T.w1, w1);
    _mm256_storeu_ps(T.a0, _mm256_mul_ps(w0, f));
    _mm256_storeu_ps(T.a1, _mm256_mul_ps(w1, _mm256_sub_ps(f, _mm256_set1_ps(1.0f))));
#else
    for (int t = 0; t < kLeafDim; ++t) {
        const float ft = fs[t];
        const float t3 = ft * ft * ft;
        const float t4 = t3 * ft;
        const float w1 = 6 * t4 * ft - 15 * t4 + 10 * t3;
        const float w0 = 1.0f - w1;
        T.w0[t] = w0;
        T.w1[t] = w1;
        T.a0[t] = w0 * ft;
        T.a1[t] = w1 * (ft - 1.0f);
    }
#endif
    // All eight voxels in one cell (the common case at low frequencies).
    bool oneCell = true;
    for (int t = 1; t < kLeafDim; ++t) oneCell = oneCell && cell[t] == cell[0];
    if (oneCell) {
        for (int t = 0; t < kLeafDim; ++t) T.corner0[t] = 0, T.corner1[t] = 1;
        T.lattice[0] = cell[0];
        T.lattice[1] = (cell[0] + 1) & 255;
        for (int i = 2; i < kMaxLeafLattice; ++i) T.lattice[i] = 0;
        T.count = 2;
        return true;
    }
    int count = 0;
    for (int t = 0; t < kLeafDim; ++t) {
        if (t > 0 && cell[t] == cell[t - 1]) {
            T.corner0[t] = T.corner0[t - 1];
            T.corner1[t] = T.corner1[t - 1];
            continue;
        }
        // A new cell: its lower corner is the previous cell's upper corner when they touch.
        if (count > 0 && T.lattice[count - 1] == cell[t]) {
            T.corner0[t] = count - 1;
        } else {
            if (count == kMaxLeafLattice) return false;
            T.corner0[t] = count;
            T.lattice[count++] = cell[t];
        }
        if (count == kMaxLeafLattice) return false;
        T.corner1[t] = count;
        T.lattice[count++] = (cell[t] + 1) & 255;
    }
    for (int i = count; i < kMaxLeafLattice; ++i) T.lattice[i] = 0;
    T.count = count;
    return true;
}

bool octaveLeaf(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                float* sum)
{
    PerlinAxisTable axes[3];
    if (!axisTable(qx, term.lambda, term.lattice[0], axes[0]) ||
        !axisTable(qy, term.lambda, term.lattice[1], axes[1]) ||
        !axisTable(qz, term.lambda, term.lattice[2], axes[2])) {
        return false;
    }
    perlinOctave(axes, term.op, term.weight, term.t, term.c, sum);
    return true;
}

template <OctaveOp Op>
void combineValuesOp(const float* __restrict values, float w, float t, float c, float* __restrict sum)
{
    const F16 wv = splat16(w), tv = splat16(t), cv = splat16(c);
    for (int n = 0; n < 512; n += 16) {
        const F16 v = load16(values + n);
        store16(sum + n, combineOctave<Op>(Op == OctaveOp::Store ? v : load16(sum + n), v, wv, tv, cv));
    }
}

void combineValues(const OctaveTerm& term, const float* values, float* sum)
{
    switch (term.op) {
    case OctaveOp::Store: combineValuesOp<OctaveOp::Store>(values, term.weight, term.t, term.c, sum); return;
    case OctaveOp::Add: combineValuesOp<OctaveOp::Add>(values, term.weight, term.t, term.c, sum); return;
    case OctaveOp::AddAbs: combineValuesOp<OctaveOp::AddAbs>(values, term.weight, term.t, term.c, sum); return;
    case OctaveOp::AddLerpAbs:
        combineValuesOp<OctaveOp::AddLerpAbs>(values, term.weight, term.t, term.c, sum);
        return;
    }
}

void finishSum(float* __restrict sum, const float* constants, int count, double* __restrict out)
{
    for (int i = 0; i < count; ++i) {
        const F16 c = splat16(constants[i]);
        for (int n = 0; n < 512; n += 16) store16(sum + n, load16(sum + n) + c);
    }
    for (int n = 0; n < 512; ++n) out[n] = double(sum[n]);
}

float maxValue(const float* __restrict values)
{
#if defined(__AVX512F__)
    __m512 m = _mm512_loadu_ps(values);
    for (int n = 16; n < 512; n += 16) m = _mm512_max_ps(m, _mm512_loadu_ps(values + n));
    return _mm512_reduce_max_ps(m);
#else
    float m[16];
    for (int q = 0; q < 16; ++q) m[q] = values[q];
    for (int n = 16; n < 512; n += 16)
        for (int q = 0; q < 16; ++q) m[q] = values[n + q] > m[q] ? values[n + q] : m[q];
    float r = m[0];
    for (int q = 1; q < 16; ++q) r = m[q] > r ? m[q] : r;
    return r;
#endif
}

// ---------------------------------------------------------------------------------------------
// Worley: k smallest keys per voxel over a gathered point list.

inline double combine(bool chebyshev, double a, double b)
{
    return chebyshev ? (a < b ? b : a) : a + b;
}

/// Eight doubles: one zmm, two ymm or a plain array. min, max and + only; on the keys (never NaN,
/// never −0) every form gives the same values.
#if defined(__AVX512F__)
struct D8 {
    __m512d v;
};
inline D8 load8(const double* p) { return {_mm512_loadu_pd(p)}; }
inline void store8(double* p, D8 a) { _mm512_storeu_pd(p, a.v); }
inline D8 splat8(double x) { return {_mm512_set1_pd(x)}; }
inline D8 add8(D8 a, D8 b) { return {_mm512_add_pd(a.v, b.v)}; }
inline D8 min8(D8 a, D8 b) { return {_mm512_min_pd(a.v, b.v)}; }
inline D8 max8(D8 a, D8 b) { return {_mm512_max_pd(a.v, b.v)}; }
inline double hmax8(D8 a) { return _mm512_reduce_max_pd(a.v); }
inline unsigned below8(D8 a, double bound)
{
    return unsigned(_mm512_cmp_pd_mask(a.v, _mm512_set1_pd(bound), _CMP_LT_OQ));
}
#elif defined(__AVX2__)
struct D8 {
    __m256d lo, hi;
};
inline D8 load8(const double* p) { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
inline void store8(double* p, D8 a)
{
    _mm256_storeu_pd(p, a.lo);
    _mm256_storeu_pd(p + 4, a.hi);
}
inline D8 splat8(double x) { return {_mm256_set1_pd(x), _mm256_set1_pd(x)}; }
inline D8 add8(D8 a, D8 b) { return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)}; }
inline D8 min8(D8 a, D8 b) { return {_mm256_min_pd(a.lo, b.lo), _mm256_min_pd(a.hi, b.hi)}; }
inline D8 max8(D8 a, D8 b) { return {_mm256_max_pd(a.lo, b.lo), _mm256_max_pd(a.hi, b.hi)}; }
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
#endif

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

/// Appends the entries q of a block of 8 (points p..p+7) whose bit is set: index and (x, y) part.
inline int compress8(unsigned bits, int p, D8 xy, int32_t* __restrict idx, double* __restrict xyOut, int n)
{
#if defined(__AVX512F__) && defined(__AVX512VL__)
    const __mmask8 m = __mmask8(bits);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(idx + n),
                        _mm256_maskz_compress_epi32(m, _mm256_add_epi32(_mm256_set1_epi32(p),
                                                                        _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7))));
    _mm512_storeu_pd(xyOut + n, _mm512_maskz_compress_pd(m, xy.v));
    return n + __builtin_popcount(bits);
#else
    alignas(64) double xs[8];
    store8(xs, xy);
    for (int q = 0; q < 8; ++q) {
        idx[n] = p + q;
        xyOut[n] = xs[q];
        n += int((bits >> q) & 1u);
    }
    return n;
#endif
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
                for (int s = 0; s < n; ++s) insertPoint<K, Chebyshev>(b, xyList[s], pts.z + 8 * idx[s]);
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

// ---------------------------------------------------------------------------------------------
// Arithmetic nodes over a leaf (RemapField, ClampField in Field.cc, the same expressions).

void remapConstant(double* __restrict v, double a, double b, double c, double d)
{
    const double range = b - a;
    if (range == 0.0) {
        for (int n = 0; n < 512; ++n) v[n] = c;
        return;
    }
    const double scale = d - c;
    for (int n = 0; n < 512; ++n) v[n] = c + (v[n] - a) * scale / range;
}

void remapArrays(double* __restrict v, const double* __restrict a, const double* __restrict b,
                 const double* __restrict c, const double* __restrict d)
{
    for (int n = 0; n < 512; ++n) {
        const double range = b[n] - a[n];
        const double r = c[n] + (v[n] - a[n]) * (d[n] - c[n]) / range;
        v[n] = range == 0.0 ? c[n] : r;
    }
}

void clampValues(double* __restrict v, double lo, double hi)
{
    for (int n = 0; n < 512; ++n) {
        const double x = v[n];
        v[n] = x < lo ? lo : x > hi ? hi : x != x ? lo : x;
    }
}

// ---------------------------------------------------------------------------------------------
// Packing a leaf's values into its buffer and value mask.

int packLeaf(const double* __restrict values, float cutoff, float* __restrict buffer,
             uint64_t* __restrict mask)
{
    int count = 0;
#if defined(__AVX512F__)
    const __m512 cut = _mm512_set1_ps(cutoff);
    const __m512 inf = _mm512_set1_ps(__builtin_inff());
    for (int w = 0; w < 8; ++w) {
        uint64_t bits = 0;
        for (int b = 0; b < 64; b += 16) {
            const int n = 64 * w + b;
            const __m256 lo = _mm512_cvtpd_ps(_mm512_loadu_pd(values + n));
            const __m256 hi = _mm512_cvtpd_ps(_mm512_loadu_pd(values + n + 8));
            const __m512 v = _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1);
            const __mmask16 on = _mm512_cmp_ps_mask(v, cut, _CMP_GT_OQ) &
                                 _mm512_cmp_ps_mask(v, inf, _CMP_LT_OQ);
            _mm512_storeu_ps(buffer + n, _mm512_maskz_mov_ps(on, v));
            bits |= uint64_t(on) << b;
        }
        mask[w] = bits;
        count += __builtin_popcountll(bits);
    }
#elif defined(__AVX2__)
    const __m256 cut = _mm256_set1_ps(cutoff);
    const __m256 inf = _mm256_set1_ps(__builtin_inff());
    for (int w = 0; w < 8; ++w) {
        uint64_t bits = 0;
        for (int b = 0; b < 64; b += 8) {
            const int n = 64 * w + b;
            const __m128 lo = _mm256_cvtpd_ps(_mm256_loadu_pd(values + n));
            const __m128 hi = _mm256_cvtpd_ps(_mm256_loadu_pd(values + n + 4));
            const __m256 v = _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
            const __m256 on = _mm256_and_ps(_mm256_cmp_ps(v, cut, _CMP_GT_OQ),
                                            _mm256_cmp_ps(v, inf, _CMP_LT_OQ));
            _mm256_storeu_ps(buffer + n, _mm256_and_ps(on, v));
            bits |= uint64_t(uint32_t(_mm256_movemask_ps(on))) << b;
        }
        mask[w] = bits;
        count += __builtin_popcountll(bits);
    }
#else
    for (int w = 0; w < 8; ++w) {
        uint64_t bits = 0;
        for (int b = 0; b < 64; ++b) {
            const float v = float(values[64 * w + b]);
            const bool on = v > cutoff && v < __builtin_inff();
            buffer[64 * w + b] = on ? v : 0.0f;
            bits |= uint64_t(on) << b;
        }
        mask[w] = bits;
        count += __builtin_popcountll(bits);
    }
#endif
    return count;
}

}  // namespace

/// This instruction set's kernels.
extern const LeafKernelTable kTable;
const LeafKernelTable kTable = {octaveLeaf, combineValues, finishSum,   maxValue,   worleyKeys,
                                 sqrtArray,  remapConstant, remapArrays, clampValues, packLeaf};

}  // namespace VDBNOISE_KERNEL_NS
}  // namespace vdbnoise::detail
