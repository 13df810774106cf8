// Advects particles through curl noise (Bridson et al. 2007) twice: with the exact velocity at
// points (vdbnoise::curlBatch) and through a sampled VDB velocity grid (vdbnoise's sampler, then
// OpenVDB's own Runge-Kutta integrator), and shows that the flow preserves volume: the Jacobian
// determinant of the flow map stays 1, where a gradient flow of the same speed compresses.
//
//   advect_curl            prints a few lines ending in "advect_curl: OK"

#include <vdbnoise/field/Field.h>
#include <vdbnoise/noise/Batch.h>
#include <vdbnoise/vdb/Sampler.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/VelocityFields.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <vector>

namespace {

using Points = std::vector<glm::dvec3>;
using Velocity = std::function<Points(const Points&)>;

// The flow: curl noise of an FBm potential with 2 octaves, 2 cells per world unit.
const vdbnoise::FractalParams kFractal{0.5, 2, 0.0, 1, vdbnoise::Compat::Default};
constexpr double kFrequency = 2.0;
constexpr double kAmplitude = 0.04;  // potential scale: v = amplitude·frequency·curlNoise
constexpr double kOctaves = 2.0;     // all of them (the grid below resolves them too)
constexpr double kDuration = 1.0;
constexpr int kSteps = 50;
constexpr double kEpsilon = 1e-5;  // offset of the neighbours that measure the flow map's Jacobian

/// The exact world-space velocity at points: curlBatch in noise space, chain rule back.
Points curlVelocity(const Points& world)
{
    Points q(world.size());
    for (size_t i = 0; i < world.size(); ++i) q[i] = world[i] * kFrequency;
    Points v = vdbnoise::curlBatch(q, kOctaves, kFractal, vdbnoise::Precision::Double);
    for (auto& x : v) x *= kAmplitude * kFrequency;
    return v;
}

/// A compressible flow for comparison: the gradient of the same FBm, scaled by `scale`.
Points gradientVelocity(const Points& world, double scale)
{
    Points q(world.size());
    for (size_t i = 0; i < world.size(); ++i) q[i] = world[i] * kFrequency;
    const auto g = vdbnoise::fbmGradientBatch(q, kOctaves, kFractal, vdbnoise::Precision::Double);
    Points v(world.size());
    for (size_t i = 0; i < world.size(); ++i) v[i] = scale * kFrequency * g[i].gradient;
    return v;
}

/// Classical RK4 over [0, kDuration] for all points at once.
Points advect(Points x, const Velocity& velocity)
{
    const double dt = kDuration / kSteps;
    for (int step = 0; step < kSteps; ++step) {
        const Points k1 = velocity(x);
        Points y(x.size());
        for (size_t i = 0; i < x.size(); ++i) y[i] = x[i] + 0.5 * dt * k1[i];
        const Points k2 = velocity(y);
        for (size_t i = 0; i < x.size(); ++i) y[i] = x[i] + 0.5 * dt * k2[i];
        const Points k3 = velocity(y);
        for (size_t i = 0; i < x.size(); ++i) y[i] = x[i] + dt * k3[i];
        const Points k4 = velocity(y);
        for (size_t i = 0; i < x.size(); ++i) {
            x[i] += dt / 6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    return x;
}

/// Each particle followed by six neighbours at ±ε along x, y, z: 7 points per particle.
Points withNeighbours(const Points& particles)
{
    Points all;
    for (const auto& p : particles) {
        all.push_back(p);
        for (int a = 0; a < 3; ++a) {
            for (const double s : {kEpsilon, -kEpsilon}) {
                glm::dvec3 q = p;
                q[a] += s;
                all.push_back(q);
            }
        }
    }
    return all;
}

/// The flow map's Jacobian ∂X(T)/∂X(0) at particle i, by central differences of its neighbours.
glm::dmat3 flowJacobian(const Points& advected, size_t i)
{
    const glm::dvec3* x = &advected[7 * i];
    return glm::dmat3((x[1] - x[2]) / (2 * kEpsilon), (x[3] - x[4]) / (2 * kEpsilon),
                      (x[5] - x[6]) / (2 * kEpsilon));
}

struct VolumeStats {
    double mean = 0, meanDeviation = 0, maxDeviation = 0, stretch = 0;
};

VolumeStats volumeStats(const Points& advected, size_t particles)
{
    VolumeStats s;
    for (size_t i = 0; i < particles; ++i) {
        const glm::dmat3 j = flowJacobian(advected, i);
        const double r = glm::determinant(j);  // the local volume ratio
        // RMS singular value: how much the neighbourhood is stretched (det alone is the volume).
        const double frobenius2 =
            glm::dot(j[0], j[0]) + glm::dot(j[1], j[1]) + glm::dot(j[2], j[2]);
        s.stretch = std::max(s.stretch, std::sqrt(frobenius2 / 3));
        s.mean += r / double(particles);
        s.meanDeviation += std::fabs(r - 1) / double(particles);
        s.maxDeviation = std::max(s.maxDeviation, std::fabs(r - 1));
    }
    return s;
}

double meanSpeed(const Points& v)
{
    double sum = 0;
    for (const auto& x : v) sum += glm::length(x);
    return sum / double(v.size());
}

}  // namespace

int main()
{
    try {
        openvdb::initialize();

        // 8³ particles in the box [0.4, 0.6]³.
        Points particles;
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k) {
                    particles.push_back(glm::dvec3(0.4) + 0.2 / 7 * glm::dvec3(i, j, k));
                }
        const size_t n = particles.size();

        // 1. Exact velocity at points.
        const Points exact = advect(withNeighbours(particles), curlVelocity);
        const double speed = meanSpeed(curlVelocity(particles));
        double displacement = 0;
        for (size_t i = 0; i < n; ++i)
            displacement += glm::length(exact[7 * i] - particles[i]) / double(n);
        const VolumeStats curlVolume = volumeStats(exact, n);
        std::printf(
            "advect_curl: %zu particles in [0.4, 0.6]^3, curl noise (%g octaves, frequency %g), "
            "T = %g (%d RK4 steps)\n",
            n, kOctaves, kFrequency, kDuration, kSteps);
        std::printf(
            "advect_curl: mean speed %.4f, mean displacement %.4f (exact velocity, curlBatch)\n",
            speed, displacement);

        // 2. The same flow sampled into a VDB velocity grid over the unit cube (what
        //    `vdbnoise field --noise curl` writes), advected with OpenVDB's trilinear RK4.
        vdbnoise::SamplerSettings settings;
        settings.voxelSize = 1.0 / 48;
        settings.domain = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(47));
        const openvdb::FloatGrid::Ptr block =
            vdbnoise::sampleField(*vdbnoise::constantField(1.0), settings);
        const auto field = vdbnoise::curlVelocityField(kFractal, kFrequency, kAmplitude,
                                                       vdbnoise::Precision::Double);
        const openvdb::Vec3SGrid::Ptr grid = vdbnoise::sampleVectorField(*field, *block, settings);
        const openvdb::tools::VelocityIntegrator<openvdb::Vec3SGrid> integrator(*grid);
        double gridError = 0;
        for (size_t i = 0; i < n; ++i) {
            openvdb::Vec3d x(particles[i].x, particles[i].y, particles[i].z);
            for (int step = 0; step < kSteps; ++step)
                integrator.rungeKutta<4>(float(kDuration / kSteps), x);
            gridError += glm::length(glm::dvec3(x.x(), x.y(), x.z()) - exact[7 * i]) / double(n);
        }
        std::printf(
            "advect_curl: velocity grid (h = 1/48, %llu voxels, OpenVDB VelocityIntegrator RK4): "
            "mean distance to the exact paths %.2e (%.2f%% of the displacement)\n",
            (unsigned long long)grid->activeVoxelCount(), gridError,
            100 * gridError / displacement);

        // 3. Volume: det of the flow map's Jacobian, against a gradient flow of equal mean speed.
        std::printf(
            "advect_curl: volume ratio det(dX/dX0): mean %.6f, max |det - 1| %.1e "
            "(divergence-free), while neighbourhoods stretch up to %.1fx\n",
            curlVolume.mean, curlVolume.maxDeviation, curlVolume.stretch);
        const double scale = speed / meanSpeed(gradientVelocity(particles, 1.0));
        const Points compressed = advect(withNeighbours(particles), [scale](const Points& x) {
            return gradientVelocity(x, scale);
        });
        const VolumeStats gradVolume = volumeStats(compressed, n);
        std::printf(
            "advect_curl: gradient flow of the same mean speed: mean |det - 1| %.3f, "
            "max %.3f (compressible, for comparison)\n",
            gradVolume.meanDeviation, gradVolume.maxDeviation);

        const bool ok = displacement > 0.05 && curlVolume.maxDeviation < 1e-3 &&
                        gradVolume.meanDeviation > 0.05 && gridError < 0.05 * displacement;
        std::printf("advect_curl: %s\n", ok ? "OK" : "FAIL");
        return ok ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "advect_curl: error: %s\n", e.what());
        return 1;
    }
}
