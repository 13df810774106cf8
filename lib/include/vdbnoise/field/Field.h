#pragma once

/// @file Field.h
/// @brief Composable scalar fields for the sampler: noise, shape masks and arithmetic nodes.
///
/// Every node gives (a) a batch evaluation over the 8×8×8 voxel centres of one leaf and (b) a
/// conservative interval bound over a box, so the sampler can leave empty space unallocated and
/// turn constant regions into tiles (docs/NOISE.md, Sampling into sparse grids). The voxel size
/// is passed along because it sets the octave count of fractal nodes (docs/NOISE.md, Octave
/// clamping in grids). No OpenVDB here.
///
/// @code
/// using namespace vdbnoise;
/// NoiseSpec spec;                                          // FBm, ω 0.5, at most 8 octaves
/// spec.fractal.octaveBias = kGridOctaveBias;
/// FieldPtr noise = noiseField(spec, 4.0);                  // noise space = 4 × world
/// FieldPtr ball = sphereField(glm::dvec3(0.5), 0.4, 0.1);  // 1 inside, 0.1 soft edge
/// FieldPtr density = clampField(mulField(affineField(noise, 0.5, 0.5), ball), 0.0, 1.0);
/// double v = density->evaluate(glm::dvec3(0.5), 1.0 / 128);  // octaves of a 128³ grid
/// Interval b = density->bound(Box{glm::dvec3(0.9), glm::dvec3(1.0)}, 1.0 / 128);  // [0, 0]
/// @endcode

#include "vdbnoise/detail/LeafSize.h"
#include "vdbnoise/noise/Noise.h"
#include "vdbnoise/noise/Worley.h"

#include <glm/vec3.hpp>

#include <cstdint>

#include <memory>
#include <string>
#include <vector>

namespace vdbnoise {

// kLeafDim and kLeafVoxels, the voxels per leaf axis and per leaf, are in detail/LeafSize.h.

struct VoxelLattice;

/// The voxel centres of one leaf: origin + (i, j, k)·voxelSize for i, j, k in [0, 8), stored
/// with k (z) fastest, as OpenVDB's leaf buffers are.
struct LeafPoints {
    glm::dvec3 origin{0.0};  ///< world position of the centre of voxel (0, 0, 0)
    double voxelSize = 1.0;  ///< world distance between neighbouring centres
    /// The sampler's lattice, whose leaf these voxels are (a hint, as Box::lattice: the bound of
    /// the leaf's box carries it, and a reader checks the box against it).
    const VoxelLattice* lattice = nullptr;

    /// World position of voxel n of the buffer (n = 64i + 8j + k).
    glm::dvec3 point(int n) const
    {
        return origin + voxelSize * glm::dvec3(n >> 6, (n >> 3) & 7, n & 7);
    }
};

/// A set of a leaf's voxels: bit n % 64 of words[n / 64] is voxel n of the buffer (OpenVDB's
/// NodeMask layout), so row r (voxels 8r … 8r + 7, z fastest) is byte r % 8 of words[r / 8].
struct LeafMask {
    uint64_t words[kLeafVoxels / 64] = {};

    /// Every voxel of the leaf.
    static LeafMask all()
    {
        LeafMask m;
        for (uint64_t& w : m.words) w = ~uint64_t(0);
        return m;
    }
    bool test(int n) const { return (words[n >> 6] >> (n & 63)) & 1u; }
    void set(int n) { words[n >> 6] |= uint64_t(1) << (n & 63); }
    bool none() const
    {
        uint64_t any = 0;
        for (const uint64_t w : words) any |= w;
        return any == 0;
    }
    /// Whether every voxel of other is in this set.
    bool contains(const LeafMask& other) const
    {
        for (int w = 0; w < kLeafVoxels / 64; ++w)
            if (other.words[w] & ~words[w]) return false;
        return true;
    }
};

/// What a caller of Field::evaluateLeafWithin tells apart at each voxel n of a leaf: a value
/// strictly between lo[n] and hi[n] it reads exactly; of the others only whether they are at or
/// below lo[n] or at or above hi[n]. lo[n] < hi[n] where both are numbers; an end that is not a
/// number (NaN) never settles a value, so that side stays exact.
struct LeafBand {
    double lo[kLeafVoxels], hi[kLeafVoxels];

    /// The same band [lo, hi] at every voxel.
    static LeafBand uniform(double lo, double hi)
    {
        LeafBand b;
        for (int n = 0; n < kLeafVoxels; ++n) {
            b.lo[n] = lo;
            b.hi[n] = hi;
        }
        return b;
    }
};

/// The voxel centres of a grid: voxel ijk at origin + (ijk + 0.5)·voxelSize, per axis in that
/// order of operations (the sampler's arithmetic).
struct VoxelLattice {
    glm::dvec3 origin{0.0};
    double voxelSize = 1.0;

    double centre(int64_t i, int axis) const
    {
        return origin[axis] + (double(i) + 0.5) * voxelSize;
    }
};

/// An axis-aligned box in world space (inclusive). The sampler names the lattice its corners lie
/// on, when they are voxel centres of it: a bound may then share work among neighbouring boxes
/// (Worley FBm searches the centres of a block of leaves at once). A hint only: a node that makes
/// another box keeps or drops it, and whoever reads it checks the corners against it.
struct Box {
    glm::dvec3 min{0.0}, max{0.0};
    const VoxelLattice* lattice = nullptr;
};

/// A closed interval [lo, hi]; lo == hi means the value is known exactly.
struct Interval {
    double lo = 0.0, hi = 0.0;
};

/// A scalar field in world space.
class Field {
public:
    virtual ~Field() = default;

    /// Value at world position p for a grid of the given voxel size.
    virtual double evaluate(const glm::dvec3& p, double voxelSize) const = 0;

    /// Values at the 512 voxel centres of a leaf; equal, bit for bit, to evaluate() at each.
    virtual void evaluateLeaf(const LeafPoints& leaf, double* out) const;

    /// evaluateLeaf for a caller that reads only the voxels of mask: equal to it, bit for bit, at
    /// those; the other voxels hold any value (perhaps infinite or NaN), which the caller must not
    /// use. Lets a Worley search skip the rows and voxels nobody reads (a cloud's erosion reads
    /// its amount only where the density is partial). Default: evaluateLeaf.
    virtual void evaluateLeafMasked(const LeafPoints& leaf, const LeafMask& mask,
                                    double* out) const;

    /// evaluateLeaf for a caller that keeps only values above threshold (the sampler's cutoff):
    /// equal to it wherever its value exceeds threshold, elsewhere some value not above it. Lets
    /// a fractal stop adding octaves once the remaining amplitude cannot lift the leaf over the
    /// threshold (default: evaluateLeaf).
    virtual void evaluateLeafAbove(const LeafPoints& leaf, double threshold, double* out) const;

    /// A leaf as the sampler stores it: buffer[n] = float(value) with bit n of mask (8 words,
    /// bit n of word n / 64 for voxel n) set where cutoff < float(value) < +inf, else 0 and
    /// clear; returns the count of bits set. The values are evaluateLeafAbove(leaf, cutoff)'s.
    /// Default: that, then the packing (a single noise writes its floats straight to the buffer).
    virtual int evaluateLeafPacked(const LeafPoints& leaf, float cutoff, float* buffer,
                                   uint64_t* mask) const;

    /// The mirror of evaluateLeafAbove for a caller that keeps only values below threshold:
    /// equal to evaluateLeaf wherever its value is below threshold, elsewhere some value not
    /// below it. The default leaves the leaf unevaluated when the bound over it allows no value
    /// below threshold, and evaluates it otherwise.
    virtual void evaluateLeafBelow(const LeafPoints& leaf, double threshold, double* out) const;

    /// evaluateLeafAbove and evaluateLeafBelow with an end on each side and per voxel (band):
    /// out[n] equals evaluateLeaf's value v wherever band.lo[n] < v < band.hi[n] (and where v
    /// is NaN); where v ≤ band.lo[n] it is some value ≤ band.lo[n], where v ≥ band.hi[n] some
    /// value ≥ band.hi[n]. Lets a fractal stop adding octaves voxel by voxel once the rest
    /// cannot carry a value into the band (the billows of a cloud, away from its thin boundary).
    /// The default evaluates a cheap field (cost() ≤ 8) exactly, and passes the loosest single
    /// threshold on to any other: evaluateLeafAbove(the least lo) when every lo is a finite
    /// number, else evaluateLeafBelow(the greatest hi) likewise, else evaluateLeaf (the
    /// one-sided calls may return a NaN value as some value not kept; no call returns NaN for
    /// a value that is not NaN).
    virtual void evaluateLeafWithin(const LeafPoints& leaf, const LeafBand& band,
                                    double* out) const;

    /// Whether evaluateLeafWithin makes more of a band than the default does (one threshold, the
    /// least lo or the greatest hi): a caller about to build a band of one value at every voxel
    /// may call evaluateLeafAbove or evaluateLeafBelow instead when it is false. Default false.
    virtual bool usesBands() const { return false; }

    /// A rough cost of evaluateLeaf, in units of a plain arithmetic node (default 1): a sum of
    /// two fields evaluates the cheaper one first, so that it can spare the dearer one. Never
    /// changes a value.
    virtual double cost() const { return 1.0; }

    /// A conservative bound of the values over box (every value inside lies in it).
    virtual Interval bound(const Box& box, double voxelSize) const = 0;

    /// bound() for a caller that tells apart only the values inside care (the sampler's cutoff,
    /// a clamp's range): every value over box lies in it, as in bound(), but it may be wider when
    /// what the node learns cheaply already puts every value at or below care.lo, or at or above
    /// care.hi, so that the dearer part of the work is skipped (a sum leaves its billows
    /// unbounded where the shape alone lies beyond their reach). Default: bound().
    virtual Interval boundIn(const Box& box, double voxelSize, const Interval& care) const;

    /// Largest octave count any fractal in this field uses at the voxel size (−1: none).
    virtual double octavesUsed(double /*voxelSize*/) const { return -1.0; }
};

/// Shared pointer to an immutable field.
using FieldPtr = std::shared_ptr<const Field>;

/// A vector field (colour, velocity) sampled on a topology the scalar sampler found.
class VectorField {
public:
    virtual ~VectorField() = default;

    /// Value at world position p for a grid of the given voxel size.
    virtual glm::dvec3 evaluate(const glm::dvec3& p, double voxelSize) const = 0;

    /// Values at the 512 voxel centres of a leaf (default: evaluate() at each).
    virtual void evaluateLeaf(const LeafPoints& leaf, glm::dvec3* out) const;
};

/// Shared pointer to an immutable vector field.
using VectorFieldPtr = std::shared_ptr<const VectorField>;

/// A constant value everywhere.
FieldPtr constantField(double value);

/// The world coordinate along axis (0 x, 1 y, 2 z).
FieldPtr coordinateField(int axis);

/// A noise from Noise.h at noise-space position p·frequency + offset. Fractal octave counts
/// follow the voxel footprint voxelSize·frequency (octaveCount with the spec's bias; the
/// automatic bias kAutoOctaveBias, NoiseSpec's default, is gridOctaveBias(spec.type) here).
/// Marble gives its spline parameter t in [0, 1]; dots give 0/1. Worley is worleyField(
/// spec.worley, frequency, offset): the leaf-coherent search, equal to worley() at each voxel.
/// Throws ValueError for an invalid spec or a frequency not finite and > 0.
FieldPtr noiseField(const NoiseSpec& spec, double frequency, const glm::dvec3& offset = {},
                    Precision precision = Precision::Float);

/// Worley noise (F-values per params) at p·frequency + offset.
FieldPtr worleyField(const WorleyParams& params, double frequency, const glm::dvec3& offset = {});

/// Inverted Worley F1 FBm in [0, 1]: Σ ωⁱ clamp(1 − F1(2ⁱ q), 0, 1) / Σ ωⁱ with q = p·frequency +
/// offset and octaves clamped by the footprint like FBm (Schneider & Vos 2015, "Worley FBm").
/// Throws ValueError for invalid params or an ω outside [0, 1].
FieldPtr worleyFbmField(const WorleyParams& params, const FractalParams& fractal, double frequency,
                        const glm::dvec3& offset = {});

/// 1 inside a sphere of the given radius, falling smoothly to 0 over `edge` inside its surface.
FieldPtr sphereField(const glm::dvec3& center, double radius, double edge);

/// 1 inside an ellipsoid (normalised distance |(p − c)/r| ≤ 1 − edge), 0 outside it.
FieldPtr ellipsoidField(const glm::dvec3& center, const glm::dvec3& radii, double edge);

/// 1 inside an axis-aligned box, falling smoothly to 0 over `edge` inside its faces.
FieldPtr boxField(const glm::dvec3& min, const glm::dvec3& max, double edge);

/// Height profile over z: 0 below z0, rising to 1 by z0 + rise·(z1 − z0), 1 until
/// z0 + fall·(z1 − z0), back to 0 at z1 (smoothstep ramps). A flat, dense base and thin top.
FieldPtr heightGradientField(double z0, double z1, double rise, double fall);

/// Signed distance to a sphere: |p − center| − radius (negative inside), with an exact bound over
/// any box. Union of such fields is minField, intersection maxField (the cloud's puffs).
FieldPtr sphereDistanceField(const glm::dvec3& center, double radius);

/// Binary arithmetic nodes.
FieldPtr addField(FieldPtr a, FieldPtr b);
FieldPtr subField(FieldPtr a, FieldPtr b);
FieldPtr mulField(FieldPtr a, FieldPtr b);
FieldPtr minField(FieldPtr a, FieldPtr b);
FieldPtr maxField(FieldPtr a, FieldPtr b);

/// Maximum of any number of fields (a union of shape masks).
FieldPtr unionField(const std::vector<FieldPtr>& fields);

/// remap(v, a, b, c, d) = c + (v − a)(d − c)/(b − a), each argument a field.
FieldPtr remapField(FieldPtr v, FieldPtr a, FieldPtr b, FieldPtr c, FieldPtr d);

/// Erosion (Schneider & Vos 2015): max(0, (v − a)/(1 − a)) for a density v in [0, 1] and an
/// erosion amount a in [0, 1] (a ≥ 1 gives 0): thin density vanishes, a saturated interior
/// (v = 1) stays 1. a is only evaluated over leaves where some v lies strictly between 0 and 1, and
/// the bound is exact in v (monotone in both arguments), so eroding a dense cloud keeps its
/// interior as tiles.
FieldPtr erodeField(FieldPtr v, FieldPtr a);

/// clamp(v, lo, hi).
FieldPtr clampField(FieldPtr v, double lo, double hi);

/// a·v + b.
FieldPtr affineField(FieldPtr v, double scale, double shift);

/// The same field, evaluated once per leaf (per thread) however many nodes read it: for a field
/// that feeds several inputs of an expression (the cloud's erosion detail).
FieldPtr cachedField(FieldPtr field);

/// Marble's RGB colour (pbrt) at p·frequency: a vector field for the `color` grid.
VectorFieldPtr marbleColorField(const MarbleParams& params, double frequency,
                                Precision precision = Precision::Float);

/// Curl-noise velocity (Bridson et al. 2007) in world units per unit time for a `velocity` grid:
/// v(p) = amplitude·frequency·curlNoise(frequency·p, n, fractal), the exact world-space curl of
/// the potential amplitude·curlPotential(frequency·p) (so divergence-free; amplitude is in world
/// units² per unit time, and amplitude = 1/frequency gives curlNoise's own magnitude), with
/// n = octaveCount of the footprint voxelSize·frequency as in noiseField.
VectorFieldPtr curlVelocityField(const FractalParams& fractal, double frequency,
                                 double amplitude = 1.0, Precision precision = Precision::Float);

}  // namespace vdbnoise
