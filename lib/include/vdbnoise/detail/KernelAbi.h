#pragma once

/// @file detail/KernelAbi.h
/// @brief Plain data shared by the per-instruction-set leaf kernels and their callers (not API).
///        No GLM, no inline functions with external linkage: lib/src/kernels/LeafKernels.inl is
///        compiled once per instruction set, and anything inline it shared with the rest of the
///        library could be linked in its AVX-512 copy and run on a CPU without AVX-512.

#include "vdbnoise/detail/LeafSize.h"

#include <cstdint>

namespace vdbnoise::detail {

/// Most distinct lattice coordinates a leaf axis may touch for the leaf kernel (beyond, when the
/// voxels are more than about two lattice cells apart, the per-voxel path runs the same math).
inline constexpr int kMaxLeafLattice = 16;

/// Gradient components of pbrt's 16 hash codes (u = x if h < 8 or h ∈ {12, 13}, else y; v = y if
/// h < 4 or h ∈ {12, 13}, else z; bit 0 negates u, bit 1 negates v).
alignas(64) inline constexpr float kGridGradX[16] = {1, -1, 1, -1, 1, -1, 1, -1,
                                                     0, 0,  0, 0,  1, -1, 0, 0};
alignas(64) inline constexpr float kGridGradY[16] = {1, 1,  -1, -1, 0, 0, 0, 0,
                                                     1, -1, 1,  -1, 1, 1, 1, -1};
alignas(64) inline constexpr float kGridGradZ[16] = {0, 0, 0,  0,  1, 1, -1, -1,
                                                     1, 1, -1, -1, 0, 0, -1, -1};

/// One axis of a leaf for one octave.
struct PerlinAxisTable {
    float w0[kLeafDim], w1[kLeafDim], a0[kLeafDim], a1[kLeafDim];
    int32_t corner0[kLeafDim];         ///< index into lattice of voxel t's lower corner
    int32_t corner1[kLeafDim];         ///< index into lattice of voxel t's upper corner
    int32_t lattice[kMaxLeafLattice];  ///< distinct lattice coordinates (mod 256), in order
    int count;                         ///< entries of lattice (no initialiser: a trivial type,
                ///< so no inline constructor is shared between the ISA builds)
};

/// How a leaf octave is combined into the running sum s (per voxel, N the octave's noise).
enum class OctaveOp : int {
    Store,       ///< s = N
    Add,         ///< s += w·N
    AddAbs,      ///< s += w·|N|
    AddLerpAbs,  ///< s += w·(c + t·|N|), c = (1 − t)·a precomputed in float (pbrt's Lerp)
};

/// One term of a fractal sum.
struct OctaveTerm {
    OctaveOp op = OctaveOp::Add;
    int octave = 0;           ///< seed-offset index
    double lambda = 1.0;      ///< frequency multiplier 1.99ⁱ (pbrt: 1.99f)
    int32_t lattice[3] = {};  ///< lattice offset of the octave's seed
    float weight = 1.0f;      ///< w
    float t = 0.0f;           ///< lerp parameter (AddLerpAbs)
    float c = 0.0f;           ///< (1 − t)·a (AddLerpAbs)
    /// Time offset of the octave (Animation.h), added to q before lambda; all 0 when still.
    double shift[3] = {};
};

/// A fractal sum over the float grid kernel, equal to fbmOctaves<float> / turbulenceOctaves<float>
/// with perlin<float> replaced by gridPerlin (same octaves, weights, constants and order): the
/// sum starts at +0, adds the terms in order, then the constants in order.
struct FractalPlan {
    static constexpr int kMaxTerms = 66;
    OctaveTerm terms[kMaxTerms];
    int termCount = 0;
    /// Constants added after the noise terms, in order (turbulence's clamped octaves).
    float constants[kMaxTerms];
    int constantCount = 0;
    /// Whether the result is a single noise (Perlin): s = N, no sum.
    bool single = false;
    /// Σ |w|·(1 or t) over the terms: |s − Σ constants| ≤ 1.04·amplitude.
    double amplitude = 0.0;
};

/// The gathered feature points of a leaf, per axis already in metric form (the Euclidean square
/// or the absolute value of the displacement component from voxel t to point p):
/// x[count·i + p], y[count·j + p] (voxel-major, so a row tests points 8 at a time) and
/// z[8p + k] (point-major, so a point updates the 8 voxels of a row at once).
struct WorleyLeafPoints {
    const double* x;
    const double* y;
    const double* z;
    int count;   ///< points
    int stride;  ///< row length of x and y (count rounded up to 8; padding is +inf)
    int first;   ///< points tested against every voxel before pruning starts
    uint64_t rows = ~uint64_t(0);  ///< bit r: row r (voxels 8r … 8r + 7) is wanted; others +inf
};

/// The per-axis inputs of WorleyLeafPoints' tables: for point p and axis a, the table entry of
/// voxel t is the metric form of base[a][8·cube[a][p] + t] + offset[a][p], where base[a][8u + t]
/// = fl(double(C_u − c_t) − f_t) is the displacement from voxel t to the low face of the u-th cube
/// coordinate of the gathered box, exactly as the point search rounds it.
struct WorleyTableInput {
    const double* base[3];
    const int32_t* cube[3];
    const double* offset[3];
    int width[3];  ///< cube coordinates per axis: cube[a][p] < width[a], base[a] holds width[a]
                   ///< rows
    int count;     ///< points
    int stride;    ///< row length of the x and y tables (padding is written by the caller)
    bool square;   ///< Euclidean: the square; otherwise the absolute value
    /// Keys combine by max (Chebyshev), else by sum; the search's order k.
    bool chebyshev = false;
    int order = 1;
    /// Leave out, for the whole leaf, the points no voxel can have among its k nearest.
    bool prune = false;
};

/// Function table of one instruction set.
struct LeafKernelTable {
    /// One term of a fractal plan over a leaf whose voxels have noise-space coordinates (qx[i],
    /// qy[j], qz[k]), combined into sum[64i + 8j + k] per term.op; false (sum untouched) when a
    /// coordinate is not finite or an axis touches more than kMaxLeafLattice lattice coordinates.
    bool (*octaveLeaf)(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                       float* sum);
    /// One noise alone (a plan of one term and no constants) straight to doubles: out[64i + 8j +
    /// k] = double(the float noise value), as octaveLeaf with Store (whatever term.op) followed by
    /// finishSum; false (out untouched) where octaveLeaf returns false.
    bool (*noiseLeaf)(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                      double* out);
    /// One noise alone into a leaf's buffer and value mask, as noiseLeaf followed by packLeaf:
    /// buffer[n] = the float value and mask bit n set where cutoff < value < +inf, else 0 and
    /// clear; returns the count of bits set, or −1 (nothing written) where octaveLeaf returns
    /// false.
    int (*noisePacked)(const OctaveTerm& term, const double* qx, const double* qy, const double* qz,
                       float cutoff, float* buffer, uint64_t* mask);
    /// Combines per-voxel noise values (one term computed voxel by voxel) into sum per term.op.
    void (*combineValues)(const OctaveTerm& term, const float* values, float* sum);
    /// Adds the constants in order to every voxel of sum, then out[n] = double(sum[n]).
    void (*finishSum)(float* sum, const float* constants, int count, double* out);
    /// The largest of a leaf's 512 values (no NaN).
    float (*maxValue)(const float* values);
    /// Writes the k smallest keys of points best[m·512 + n] (ascending in m; +inf past the
    /// points, and in the rows points.rows does not want); chebyshev combines components by max,
    /// otherwise by +.
    void (*worleyKeys)(const WorleyLeafPoints& points, int k, bool chebyshev, double* best);
    /// Cube hashes of a gathered box: hash[c] = mix64(key[c]) (key: the column's hash xor the z
    /// index, i.e. worleyHashStep) and u[c] = uniform53(mix64(hash[c])), the uniform that draws
    /// the cube's point count.
    void (*worleyCubeHashes)(const uint64_t* key, int n, uint64_t* hash, double* u);
    /// Feature-point offsets from SplitMix64 states: x[i], y[i], z[i] = uniform53(mix64(state[i]
    /// + j·φ)) for j = 0, 1, 2 (the point's three outputs of the cube's generator).
    void (*worleyOffsets)(const uint64_t* state, int n, double* x, double* y, double* z);
    /// The x, y and z tables of WorleyLeafPoints (x[stride·t + p], y[stride·t + p], z[8p + t])
    /// of the points kept (all, in order, or those in.prune keeps, in order); returns their
    /// number.
    int (*worleyTables)(const WorleyTableInput& in, double* x, double* y, double* z);
    /// out[i] = √in[i] for n values (IEEE, correctly rounded).
    void (*sqrtArray)(const double* in, int n, double* out);
    /// v[n] = remap(v[n], a, b, c, d) for 512 values, as RemapField (a range of 0 gives c).
    void (*remapConstant)(double* v, double a, double b, double c, double d);
    /// v[n] = remap(v[n], a[n], b[n], c[n], d[n]) for 512 values.
    void (*remapArrays)(double* v, const double* a, const double* b, const double* c,
                        const double* d);
    /// v[n] = clamp(v[n], lo, hi) for 512 values, as ClampField (NaN gives lo).
    void (*clampValues)(double* v, double lo, double hi);
    /// Converts values to float, keeps those > cutoff and finite: buffer[n] = v or 0 and bit n
    /// of mask (8 words); returns the number kept.
    int (*packLeaf)(const double* values, float cutoff, float* buffer, uint64_t* mask);
    /// One octave of Worley FBm into its sum, for 512 voxels: sum[n] += weight·(blend·v +
    /// rest), v = clamp(1 − f1[n], 0, 1) (0 when f1 is null), rest = (1 − blend)·mean.
    void (*worleyFbmOctave)(const double* f1, double weight, double blend, double rest,
                            double* sum);
    /// The voxels a box's boundary gaps do not prove: with g = min(gap[i], gap[8 + j],
    /// gap[16 + t]) and key = g² (square) or g, bit 8j + t of open[i] is key < kth[64i + 8j + t].
    void (*worleyOpen)(const double* gap, const double* kth, bool square, uint64_t* open);
    /// Bit n of words (8 words) set where 0 < v[n] < 1 (NaN: not set), for 512 values.
    void (*partialMask)(const double* v, uint64_t* words);
    /// Care bands (Field::evaluateLeafWithin): the band (outLo, outHi) of y in x + y from the
    /// sum's band (lo, hi), and of y in x·y (the whole line where x is not positive and
    /// finite); each end moved outward by 2^-40 of its terms and 1e-300, so a y at or past it
    /// gives, rounded, a value at or past the node's end.
    void (*bandOfSum)(const double* lo, const double* hi, const double* x, double* outLo,
                      double* outHi);
    void (*bandOfProduct)(const double* lo, const double* hi, const double* x, double* outLo,
                          double* outHi);
    /// The band of v in remap(v, a, b, c, d) (constant, monotone: (b − a)(d − c) ≠ 0; the slack
    /// covers affine maps, a = 0 and b = 1, of a scale within 2^±500), ends swapped where it
    /// decreases, moved outward as bandOfSum's.
    void (*bandOfRemap)(const double* lo, const double* hi, double a, double b, double c, double d,
                        double* outLo, double* outHi);
    /// A fractal's voxels settled by its rest: clears the bits of pending (8 words) whose value
    /// (sum[n] + rest)/total, for every rest in [restLo, restHi] (all non-negative; restLo may
    /// be −inf for no lower end), lies below lo[n] (or above hi[n]) with room for the roundings
    /// to come.
    void (*bandSettle)(const double* sum, double restLo, double restHi, double total,
                       const double* lo, const double* hi, uint64_t* pending);
    /// The ends of a band as Field::evaluateLeafWithin reads them: ends[0] the least lo[n] and
    /// ends[1] the greatest hi[n], each meaningful only where finite[0] (every lo[n] finite),
    /// finite[1] (every hi[n] finite) says so (a zero end may come out as either zero).
    void (*bandEnds)(const double* lo, const double* hi, double* ends, bool* finite);
};

}  // namespace vdbnoise::detail
