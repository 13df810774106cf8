// Arithmetic nodes over a leaf and packing a leaf into its buffer (part of LeafKernels.inl,
// included inside its per-ISA anonymous namespace).

// RemapField, ClampField in field/Field.cc: the same expressions.

/// Whether |x| is a power of two (normal or subnormal): one bit set in its significand.
inline bool isPowerOfTwo(double x)
{
    uint64_t bits;
    __builtin_memcpy(&bits, &x, sizeof bits);
    const uint64_t exponent = (bits >> 52) & 0x7ff, mantissa = bits & ((uint64_t(1) << 52) - 1);
    if (exponent == 0x7ff) return false;                       // Inf, NaN
    if (exponent != 0) return mantissa == 0;                   // normal: 1.0 × 2^e
    return mantissa != 0 && (mantissa & (mantissa - 1)) == 0;  // subnormal: one bit
}

void remapConstant(double* __restrict v, double a, double b, double c, double d)
{
    const double range = b - a;
    if (range == 0.0) {
        for (int n = 0; n < 512; ++n) v[n] = c;
        return;
    }
    const double scale = d - c;
    // A range of a power of two (affine maps: 1) has an exact reciprocal, and t/range and
    // t·(1/range) are then the same real number rounded once: the same bits, without a division.
    const double inverse = 1.0 / range;
    if (inverse * range == 1.0 && __builtin_isfinite(inverse) && isPowerOfTwo(range)) {
        for (int n = 0; n < 512; ++n) v[n] = c + (v[n] - a) * scale * inverse;
        return;
    }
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

void partialMask(const double* __restrict v, uint64_t* __restrict words)
{
    const D8 zero = splat8(0.0), one = splat8(1.0);
    for (int w = 0; w < 8; ++w) {
        uint64_t bits = 0;
        for (int b = 0; b < 64; b += 8) {
            const D8 x = load8(v + 64 * w + b);
            bits |= uint64_t(less8(zero, x) & less8(x, one)) << b;
        }
        words[w] = bits;
    }
}

// Packing a leaf's values into its buffer and value mask.

int packLeaf(const double* __restrict values, float cutoff, float* __restrict buffer,
             uint64_t* __restrict mask)
{
    int count = 0;
    for (int w = 0; w < 8; ++w) {
        uint64_t bits = 0;
        for (int b = 0; b < 64; b += 16) {
            const int n = 64 * w + b;
            F16 v = narrow16(values + n);
            bits |= uint64_t(keepAbove16(v, cutoff)) << b;
            store16(buffer + n, v);
        }
        mask[w] = bits;
        count += __builtin_popcountll(bits);
    }
    return count;
}

// Care bands (Field::evaluateLeafWithin): an operand's band from its node's. Each end moves
// outward by 2^-40 of the magnitudes it came from, plus 1e-300: far beyond the few roundings of
// the map back and of the node's own arithmetic (≤ 8 units of 2^-53), so an operand at or past
// the moved end gives, rounded, a node value at or past the node's end (each node's rounding is
// monotone). Overflow gives ends at ±inf, or NaN, which never settles a value.

constexpr double kBandSlack = 0x1p-40, kBandFloor = 1e-300;

void bandOfSum(const double* __restrict lo, const double* __restrict hi, const double* __restrict x,
               double* __restrict outLo, double* __restrict outHi)
{
    for (int n = 0; n < 512; ++n) {
        const double ax = __builtin_fabs(x[n]);
        outLo[n] = (lo[n] - x[n]) - (kBandSlack * (__builtin_fabs(lo[n]) + ax) + kBandFloor);
        outHi[n] = (hi[n] - x[n]) + (kBandSlack * (__builtin_fabs(hi[n]) + ax) + kBandFloor);
    }
}

void bandOfProduct(const double* __restrict lo, const double* __restrict hi,
                   const double* __restrict x, double* __restrict outLo, double* __restrict outHi)
{
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    for (int n = 0; n < 512; ++n) {
        // Only a positive finite x keeps the order (0·y is 0 or NaN whatever y's band).
        const bool keeps = x[n] > 0.0 && x[n] < kInfinity;
        const double q = lo[n] / x[n], r = hi[n] / x[n];
        const double qs = q - (kBandSlack * __builtin_fabs(q) + kBandFloor);
        const double rs = r + (kBandSlack * __builtin_fabs(r) + kBandFloor);
        outLo[n] = keeps ? qs : -kInfinity;
        outHi[n] = keeps ? rs : kInfinity;
    }
}

void bandOfRemap(const double* __restrict lo, const double* __restrict hi, double a, double b,
                 double c, double d, double* __restrict outLo, double* __restrict outHi)
{
    // v = a + (y − c)·(b − a)/(d − c), the ends swapped where remap decreases (the direction
    // from the signs: the quotient may underflow). RemapField maps bands only through affine
    // maps (a = 0, b = 1) of a scale within 2^±500, whose rounding the slack covers.
    const double k = (b - a) / (d - c), ak = __builtin_fabs(k);
    const double aa = __builtin_fabs(a), ac = __builtin_fabs(c);
    const bool up = (b - a > 0.0) == (d - c > 0.0);
    for (int n = 0; n < 512; ++n) {
        const double u = a + (lo[n] - c) * k, w = a + (hi[n] - c) * k;
        const double su =
            kBandSlack * (aa + __builtin_fabs(u) + (__builtin_fabs(lo[n]) + ac) * ak) + kBandFloor;
        const double sw =
            kBandSlack * (aa + __builtin_fabs(w) + (__builtin_fabs(hi[n]) + ac) * ak) + kBandFloor;
        outLo[n] = up ? u - su : w - sw;
        outHi[n] = up ? w + sw : u + su;
    }
}

void bandSettle(const double* __restrict sum, double restLo, double restHi, double total,
                const double* __restrict lo, const double* __restrict hi,
                uint64_t* __restrict pending)
{
    // The value (sum + rest)/total with rest in [restLo, restHi], every term non-negative: its
    // bounds move by 2^-40 of themselves, beyond the roundings of the sums still to come (and of
    // the reciprocal); strictly past an end, so a NaN never settles.
    const double inverse = 1.0 / total;
    const D8 up = splat8(inverse * (1.0 + kBandSlack)), down = splat8(inverse * (1.0 - kBandSlack));
    const D8 most = splat8(restHi), least = splat8(restLo);
    for (int w = 0; w < 8; ++w) {
        uint64_t settled = 0;
        for (int b = 0; b < 64; b += 8) {
            const int n = 64 * w + b;
            const D8 s = load8(sum + n);
            const unsigned low = less8(mul8(add8(s, most), up), load8(lo + n));
            const unsigned high = less8(load8(hi + n), mul8(add8(s, least), down));
            settled |= uint64_t(low | high) << b;
        }
        pending[w] &= ~settled;
    }
}

void bandEnds(const double* __restrict lo, const double* __restrict hi, double* __restrict ends,
              bool* __restrict finite)
{
    // x − x is 0 for a finite x and NaN otherwise; a sum of them stays NaN once one is.
    D8 least = load8(lo), most = load8(hi);
    D8 badLo = sub8(least, least), badHi = sub8(most, most);
    for (int n = 8; n < 512; n += 8) {
        const D8 l = load8(lo + n), h = load8(hi + n);
        least = min8(least, l);
        most = max8(most, h);
        badLo = add8(badLo, sub8(l, l));
        badHi = add8(badHi, sub8(h, h));
    }
    alignas(64) double lanes[8];
    store8(lanes, least);
    double m = lanes[0];
    for (int q = 1; q < 8; ++q) m = lanes[q] < m ? lanes[q] : m;
    ends[0] = m;
    ends[1] = hmax8(most);
    finite[0] = allFinite8(badLo);
    finite[1] = allFinite8(badHi);
}
