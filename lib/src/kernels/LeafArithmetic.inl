// Arithmetic nodes over a leaf and packing a leaf into its buffer (part of LeafKernels.inl,
// included inside its per-ISA anonymous namespace).

// RemapField, ClampField in field/Field.cc: the same expressions.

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
