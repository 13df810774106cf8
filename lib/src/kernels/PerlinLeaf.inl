// The float grid Perlin kernel over one leaf (part of LeafKernels.inl, included inside its
// per-ISA anonymous namespace): per-axis tables, then the z, y and x contractions of
// detail/LeafKernels.h, combined into the running fractal sum.

constexpr const float* kGradX = kGridGradX;
constexpr const float* kGradY = kGridGradY;
constexpr const float* kGradZ = kGridGradZ;

constexpr int kMaxColumns = kMaxLeafLattice;  // per lattice x coordinate: all y coordinates

/// Hash codes of the lattice points of a leaf, [x][y][z] by lattice index.
using LatticeCodes = uint8_t[kMaxLeafLattice][kMaxLeafLattice][kMaxLeafLattice];

/// Stage 1 for one lattice column (x, y): the z contraction for each of the 8 z voxels,
/// q[0..7] = Qx, q[8..15] = Qy, q[16..23] = Qz.
inline void zContract(const PerlinAxisTable& Z, const uint8_t* codes, float* __restrict q)
{
    const I8 h0 = pickCodes(codes, Z.corner0), h1 = pickCodes(codes, Z.corner1);
    const F8 w0 = load8(Z.w0), w1 = load8(Z.w1);
    const F8 a0 = load8(Z.a0), a1 = load8(Z.a1);
    store8(q, w0 * lookup16(kGradX, h0) + w1 * lookup16(kGradX, h1));
    store8(q + 8, w0 * lookup16(kGradY, h0) + w1 * lookup16(kGradY, h1));
    store8(q + 16, a0 * lookup16(kGradZ, h0) + a1 * lookup16(kGradZ, h1));
}

/// Stage 1 for two lattice columns a and b at once (the same expression as zContract, lane by
/// lane): full 16-lane vectors when few voxels share a cell and the columns are many.
inline void zContractPair(const PerlinAxisTable& Z, const uint8_t* codesA, const uint8_t* codesB,
                          float* __restrict qa, float* __restrict qb)
{
    const I16 h0 = pickCodes2(codesA, codesB, Z.corner0),
              h1 = pickCodes2(codesA, codesB, Z.corner1);
    const F16 w0 = pair16(Z.w0, Z.w0), w1 = pair16(Z.w1, Z.w1);
    const F16 a0 = pair16(Z.a0, Z.a0), a1 = pair16(Z.a1, Z.a1);
    storeSplit16(qa, qb, w0 * lookup16x(kGradX, h0) + w1 * lookup16x(kGradX, h1));
    storeSplit16(qa + 8, qb + 8, w0 * lookup16x(kGradY, h0) + w1 * lookup16x(kGradY, h1));
    storeSplit16(qa + 16, qb + 16, a0 * lookup16x(kGradZ, h0) + a1 * lookup16x(kGradZ, h1));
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

/// The hash codes of every lattice point first (bytes, so that the vector loads of stage 1 come
/// long after the scalar stores and never wait on store forwarding).
inline void hashCodes(const PerlinAxisTable& X, const PerlinAxisTable& Y, const PerlinAxisTable& Z,
                      LatticeCodes& codes)
{
    const uint8_t* P = kPerlinPerm;
    const bool oneZCell = Z.count == 2;
    const int z0 = Z.lattice[0];
    bool zRun = true;
    for (int zi = 1; zi < Z.count; ++zi) zRun = zRun && Z.lattice[zi] == ((z0 + zi) & 255);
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
            // Consecutive lattice coordinates (a cell spans at most about one voxel spacing):
            // the codes are 16 consecutive entries of the doubled permutation, one vector load.
            if (zRun && pxy + z0 + 16 <= kPerlinPermSize) {
                codes16(P + pxy + z0, c);
                continue;
            }
            // zContract reads 8 or 16 codes; those past the count are padding (0).
            const int padded = Z.count <= 8 ? 8 : 16;
            for (int zi = 0; zi < padded; ++zi)
                c[zi] = zi < Z.count ? P[pxy + Z.lattice[zi]] & 15 : 0;
        }
    }
}

/// Stage 2 for one lattice x coordinate: the y contraction of its columns q for each y voxel j,
/// two z rows at a time, into R (rx) and S (sx) over the 64 (y, z) voxels.
inline void yContract(const PerlinAxisTable& Y, const float (*q)[24], float* __restrict rx,
                      float* __restrict sx)
{
    if (Y.count == 2) {
        // One y cell: every row reads the same two columns.
        const F16 qx0 = pair16(q[0], q[0]), qy0 = pair16(q[0] + 8, q[0] + 8),
                  qz0 = pair16(q[0] + 16, q[0] + 16);
        const F16 qx1 = pair16(q[1], q[1]), qy1 = pair16(q[1] + 8, q[1] + 8),
                  qz1 = pair16(q[1] + 16, q[1] + 16);
        for (int j = 0; j < kLeafDim; j += 2) {
            const F16 wy0 = pairSplat16(Y.w0[j], Y.w0[j + 1]),
                      wy1 = pairSplat16(Y.w1[j], Y.w1[j + 1]);
            const F16 ay0 = pairSplat16(Y.a0[j], Y.a0[j + 1]),
                      ay1 = pairSplat16(Y.a1[j], Y.a1[j + 1]);
            store16(rx + 8 * j, wy0 * qx0 + wy1 * qx1);
            store16(sx + 8 * j, (ay0 * qy0 + ay1 * qy1) + (wy0 * qz0 + wy1 * qz1));
        }
        return;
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

/// Where a single noise goes straight into a leaf's buffer and value mask (noisePacked).
struct PackedOut {
    float* buffer;
    uint64_t* mask;
    float cutoff;
    int count;
};

/// Stage 3: the x contraction for each x voxel i, combined into the sum. Consecutive voxels of
/// one x cell share R and S, which stay in registers across them.
/// With wide (Op Store only), the values go to wide as doubles instead of to sum; with packed
/// (Op Store only), to its buffer and mask as packLeaf would put them.
template <OctaveOp Op>
inline void xContract(const PerlinAxisTable& X, const float (*r)[64], const float (*s)[64], float w,
                      float t, float c, float* __restrict sum, double* __restrict wide = nullptr,
                      PackedOut* packed = nullptr)
{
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
            uint64_t bits = 0;  // row i's 64 voxels are mask word i
            for (int c4 = 0; c4 < 4; ++c4) {
                F16 v = (ax0 * r0[c4] + wx0 * s0[c4]) + (ax1 * r1[c4] + wx1 * s1[c4]);
                if constexpr (Op == OctaveOp::Store) {
                    if (packed) {
                        bits |= uint64_t(keepAbove16(v, packed->cutoff)) << (16 * c4);
                        store16(packed->buffer + 64 * i + 16 * c4, v);
                        continue;
                    }
                    if (wide) {
                        storeWide16(wide + 64 * i + 16 * c4, v);
                        continue;
                    }
                }
                float* out = sum + 64 * i + 16 * c4;
                store16(out,
                        combineOctave<Op>(Op == OctaveOp::Store ? v : load16(out), v, wv, tv, cv));
            }
            if (Op == OctaveOp::Store && packed) {
                packed->mask[i] = bits;
                packed->count += __builtin_popcountll(bits);
            }
        }
        i0 = i1;
    }
}

template <OctaveOp Op>
void perlinOctaveOp(const PerlinAxisTable* axes, float w, float t, float c, float* __restrict sum,
                    double* __restrict wide = nullptr, PackedOut* packed = nullptr)
{
    const PerlinAxisTable& X = axes[0];
    const PerlinAxisTable& Y = axes[1];
    const PerlinAxisTable& Z = axes[2];
    alignas(16) LatticeCodes codes;
    hashCodes(X, Y, Z, codes);

    // Stages 1 and 2 per lattice x coordinate: R and S over the 64 (y, z) voxels.
    alignas(64) float r[kMaxLeafLattice][64];
    alignas(64) float s[kMaxLeafLattice][64];
    alignas(64) float q[kMaxColumns][24];
    const bool oneZCell = Z.count == 2;
    for (int xi = 0; xi < X.count; ++xi) {
        // Stage 1: the z contraction of each column.
        if (oneZCell) {
            for (int yi = 0; yi < Y.count; ++yi)
                zContractOneCell(Z, codes[xi][yi][0], codes[xi][yi][1], q[yi]);
        } else {
            int yi = 0;
            for (; yi + 1 < Y.count; yi += 2)
                zContractPair(Z, codes[xi][yi], codes[xi][yi + 1], q[yi], q[yi + 1]);
            if (yi < Y.count) zContract(Z, codes[xi][yi], q[yi]);
        }
        yContract(Y, q, r[xi], s[xi]);
    }
    xContract<Op>(X, r, s, w, t, c, sum, wide, packed);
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

/// The cells and fractions of the coordinates lambda·q[t]: exactly gridAxisValue
/// (LeafKernels.cc) per voxel, with the cell residue computed as fl − 256·floor(fl/256), which
/// equals int64(fl) & 255 (and fmod's residue beyond int64) for every finite fl, without
/// conversions. False for a non-finite coordinate.
inline bool splitAxis(const double* __restrict q, double lambda, int32_t offset,
                      int32_t* __restrict cell, F8& frac)
{
    const D8 s = mul8(splat8(lambda), load8(q));
    if (!allFinite8(s)) return false;
    const D8 fl = floor8(s);
    const D8 residue = sub8(fl, mul8(splat8(256.0), floor8(mul8(fl, splat8(1.0 / 256.0)))));
    alignas(32) int32_t r[kLeafDim];
    storeTrunc8(r, residue);
    for (int t = 0; t < kLeafDim; ++t) cell[t] = (r[t] + offset) & 255;
    frac = narrow8(sub8(s, fl));
    return true;
}

/// fade(f) = 6t⁵ − 15t⁴ + 10t³ in pbrt's order, then the weights w0, w1, a0, a1.
inline void fadeTables(F8 f, PerlinAxisTable& T)
{
    const F8 t3 = f * f * f;
    const F8 t4 = t3 * f;
    const F8 w1 = splat8f(6.0f) * t4 * f - splat8f(15.0f) * t4 + splat8f(10.0f) * t3;
    const F8 w0 = splat8f(1.0f) - w1;
    store8(T.w0, w0);
    store8(T.w1, w1);
    store8(T.a0, w0 * f);
    store8(T.a1, w1 * (f - splat8f(1.0f)));
}

/// The distinct lattice coordinates of the cells in order and each voxel's corners among them;
/// false for more than kMaxLeafLattice lattice coordinates.
inline bool latticeList(const int32_t* cell, PerlinAxisTable& T)
{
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
    // Consecutive cells (steps of 0 or 1, at least one voxel per cell): the lattice is the run
    // cell[0], cell[0] + 1, ... and a voxel's corners are its offsets in it, without branches.
    bool run = true;
    for (int t = 1; t < kLeafDim; ++t) run = run && ((cell[t] - cell[t - 1]) & 255) <= 1;
    if (run) {
        for (int t = 0; t < kLeafDim; ++t) {
            T.corner0[t] = (cell[t] - cell[0]) & 255;
            T.corner1[t] = T.corner0[t] + 1;
        }
        for (int i = 0; i < kMaxLeafLattice; ++i) T.lattice[i] = (cell[0] + i) & 255;
        T.count = T.corner1[kLeafDim - 1] + 1;
        for (int i = T.count; i < kMaxLeafLattice; ++i) T.lattice[i] = 0;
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

/// One axis table for the coordinates lambda·q[t]; false for a non-finite coordinate or more
/// than kMaxLeafLattice lattice coordinates.
inline bool axisTable(const double* __restrict q, double lambda, int32_t offset, PerlinAxisTable& T)
{
    alignas(32) int32_t cell[kLeafDim];
    F8 frac;
    if (!splitAxis(q, lambda, offset, cell, frac)) return false;
    fadeTables(frac, T);
    return latticeList(cell, T);
}

/// The three axis tables of a term; false as axisTable.
inline bool axisTables(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                       PerlinAxisTable (&axes)[3])
{
    return axisTable(qx, term.lambda, term.lattice[0], axes[0]) &&
           axisTable(qy, term.lambda, term.lattice[1], axes[1]) &&
           axisTable(qz, term.lambda, term.lattice[2], axes[2]);
}

bool octaveLeaf(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                float* sum)
{
    PerlinAxisTable axes[3];
    if (!axisTables(term, qx, qy, qz, axes)) return false;
    perlinOctave(axes, term.op, term.weight, term.t, term.c, sum);
    return true;
}

bool noiseLeaf(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
               double* out)
{
    PerlinAxisTable axes[3];
    if (!axisTables(term, qx, qy, qz, axes)) return false;
    perlinOctaveOp<OctaveOp::Store>(axes, term.weight, term.t, term.c, nullptr, out);
    return true;
}

int noisePacked(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                float cutoff, float* buffer, uint64_t* mask)
{
    PerlinAxisTable axes[3];
    if (!axisTables(term, qx, qy, qz, axes)) return -1;
    PackedOut packed{buffer, mask, cutoff, 0};
    perlinOctaveOp<OctaveOp::Store>(axes, term.weight, term.t, term.c, nullptr, nullptr, &packed);
    return packed.count;
}

template <OctaveOp Op>
void combineValuesOp(const float* __restrict values, float w, float t, float c,
                     float* __restrict sum)
{
    const F16 wv = splat16(w), tv = splat16(t), cv = splat16(c);
    for (int n = 0; n < 512; n += 16) {
        const F16 v = load16(values + n);
        store16(sum + n,
                combineOctave<Op>(Op == OctaveOp::Store ? v : load16(sum + n), v, wv, tv, cv));
    }
}

void combineValues(const OctaveTerm& term, const float* values, float* sum)
{
    switch (term.op) {
        case OctaveOp::Store:
            combineValuesOp<OctaveOp::Store>(values, term.weight, term.t, term.c, sum);
            return;
        case OctaveOp::Add:
            combineValuesOp<OctaveOp::Add>(values, term.weight, term.t, term.c, sum);
            return;
        case OctaveOp::AddAbs:
            combineValuesOp<OctaveOp::AddAbs>(values, term.weight, term.t, term.c, sum);
            return;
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
    F16 m = load16(values);
    for (int n = 16; n < 512; n += 16) m = max16(m, load16(values + n));
    return hmax16(m);
}
