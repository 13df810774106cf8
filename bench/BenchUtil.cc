// vdbnoise_bench's shared helpers (Bench.h): VDB leaves to evaluate into, naive baselines and the
// instruction sets.

#include "Bench.h"

#include "vdbnoise/noise/Fractal.h"

#include <openvdb/openvdb.h>

namespace vdbnoise::bench {

namespace {

using LeafT = openvdb::FloatTree::LeafNodeType;

}  // namespace

struct LeafSet::Leaves {
    std::vector<std::unique_ptr<LeafT>> leaves;
    std::vector<glm::dvec3> origins;  // world centre of voxel (0, 0, 0) of each leaf
    double h = 1.0;
};

LeafSet::LeafSet(int res, double h, const glm::dvec3& offset) : mLeaves(std::make_unique<Leaves>())
{
    mLeaves->h = h;
    for (int x = 0; x < res; x += 8)
        for (int y = 0; y < res; y += 8)
            for (int z = 0; z < res; z += 8) {
                mLeaves->leaves.push_back(
                    std::make_unique<LeafT>(openvdb::Coord(x, y, z), 0.0f, false));
                mLeaves->origins.push_back(offset + (glm::dvec3(x, y, z) + 0.5) * h);
            }
}

LeafSet::~LeafSet() = default;

double LeafSet::fill(const Field& field)
{
    const double t0 = threadCpu();
    Leaves& set = *mLeaves;
    for (size_t i = 0; i < set.leaves.size(); ++i) {
        // As the sampler stores a leaf inside its domain (every finite value kept).
        uint64_t words[8];
        LeafT& leaf = *set.leaves[i];
        field.evaluateLeafPacked(LeafPoints{set.origins[i], set.h}, -3.0e38f, leaf.buffer().data(),
                                 words);
        for (openvdb::Index w = 0; w < 8; ++w)
            leaf.getValueMask().getWord<openvdb::Index64>(w) = words[w];
    }
    return threadCpu() - t0;
}

size_t LeafSet::voxels() const
{
    return mLeaves->leaves.size() * kLeafVoxels;
}

Naive naiveFbm6()
{
    FractalParams fp;
    fp.maxOctaves = 6;
    fp.octaveBias = 10.0;  // saturates the count at six octaves whatever the footprint
    return Naive{[fp](const glm::dvec3& p) { return fbmOctaves<float>(p, 6.0, fp); }};
}

double naiveNsPerVoxel(const Naive& naive, int res, double h, double frequency, double minSeconds)
{
    std::vector<float> out(size_t(res) * res * res);
    const double t = bestCpuTime(
        [&] {
            size_t n = 0;
            for (int i = 0; i < res; ++i)
                for (int j = 0; j < res; ++j)
                    for (int k = 0; k < res; ++k) {
                        const glm::dvec3 p = (glm::dvec3(i, j, k) + 0.5) * h * frequency;
                        out[n++] = naive.value(p);
                    }
        },
        minSeconds);
    volatile float sink = out[out.size() / 2];
    (void)sink;
    return nsPerVoxel(t, out.size());
}

std::vector<KernelIsa> isas()
{
    std::vector<KernelIsa> v;
    for (KernelIsa isa : {KernelIsa::Avx512, KernelIsa::Avx2, KernelIsa::Sse2, KernelIsa::Scalar}) {
        if (detail::kernelIsaSupported(isa)) v.push_back(isa);
    }
    return v;
}

void initializeOpenVdb()
{
    openvdb::initialize();
}

}  // namespace vdbnoise::bench
