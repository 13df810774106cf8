// Curl-noise velocity as a VectorField for the sampler (Bridson, Hourihan, Nordenstam,
// "Curl-Noise for Procedural Fluid Flow", SIGGRAPH 2007, section 2), over Curl.h's pointwise
// curlNoise, with the octave count set by the voxel footprint like every other fractal field.

#include "vdbnoise/Errors.h"
#include "vdbnoise/field/Field.h"
#include "vdbnoise/noise/Curl.h"

#include <cmath>
#include <sstream>

namespace vdbnoise {

namespace {

class CurlVelocityField final : public VectorField {
public:
    CurlVelocityField(const FractalParams& fractal, double frequency, double amplitude,
                      Precision precision)
        : mFractal(fractal),
          mFrequency(frequency),
          mScale(amplitude * frequency),
          mPrecision(precision)
    {
        NoiseSpec spec;
        spec.type = NoiseType::FBm;
        spec.fractal = fractal;
        validate(spec);
        if (!(std::isfinite(frequency) && frequency > 0)) {
            std::ostringstream m;
            m << "curl frequency must be finite and > 0, got " << frequency;
            throw ValueError(m.str());
        }
        if (!(std::isfinite(amplitude) && std::isfinite(mScale))) {
            std::ostringstream m;
            m << "curl amplitude must be finite, got " << amplitude;
            throw ValueError(m.str());
        }
    }

    glm::dvec3 evaluate(const glm::dvec3& p, double voxelSize) const override
    {
        return velocity(p, octaves(voxelSize));
    }

    void evaluateLeaf(const LeafPoints& leaf, glm::dvec3* out) const override
    {
        // One octave count per grid, the same n evaluate() derives per point.
        const double n = octaves(leaf.voxelSize);
        for (int i = 0; i < kLeafVoxels; ++i) out[i] = velocity(leaf.point(i), n);
    }

private:
    /// Octaves for the voxel footprint voxelSize·frequency, by the same rule as noiseField.
    double octaves(double voxelSize) const
    {
        return octaveCount(glm::dvec3(voxelSize * mFrequency, 0.0, 0.0), glm::dvec3(0.0), mFractal);
    }

    /// Chain rule from noise space q = frequency·p to world space: ∇ₚ = frequency·∇_q.
    glm::dvec3 velocity(const glm::dvec3& p, double n) const
    {
        const glm::dvec3 q = p * mFrequency;
        const glm::dvec3 c = mPrecision == Precision::Double
                                 ? curlNoise<double>(q, n, mFractal)
                                 : glm::dvec3(curlNoise<float>(q, n, mFractal));
        return mScale * c;
    }

    FractalParams mFractal;
    double mFrequency;
    double mScale;
    Precision mPrecision;
};

}  // namespace

VectorFieldPtr curlVelocityField(const FractalParams& fractal, double frequency, double amplitude,
                                 Precision precision)
{
    return std::make_shared<CurlVelocityField>(fractal, frequency, amplitude, precision);
}

}  // namespace vdbnoise
