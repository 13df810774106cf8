// The job of the Slurm test (run_slurm_test.sh): each array task samples its brick of the
// sparse test field; the final step merges the bricks and compares with one process.
//   slurm_brick_job sample DIR        brick $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT
//                                     (brickFromEnvironment) into DIR/part-K.vdb
//   slurm_brick_job check DIR N       merges DIR/part-0..N-1.vdb into DIR/merged.vdb and
//                                     compares it with the single-process grid
// Exit status 0 on success, 1 with a one-line message on any error or difference.

#include "slurm/BrickCases.h"

#include "vdbnoise/vdb/Merge.h"
#include "vdbnoise/vdb/VdbFile.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

using namespace vdbnoise;

namespace {

int sample(const std::string& dir)
{
    const Brick brick = brickFromEnvironment();
    const test::BrickCase c = test::sparseCase();
    const BrickPartition part = partitionBricks(*c.field, c.settings, brick.count);
    const SamplerSettings s = brickSettings(c.settings, part, brick.index);
    checkMemoryEstimate(part.memoryEstimate(brick.index), s);
    const openvdb::FloatGrid::Ptr grid = sampleField(*c.field, s);
    const std::string path = dir + "/part-" + std::to_string(brick.index) + ".vdb";
    test::writeBrick(path, grid, c.name, brick);
    std::printf("brick %s: %zu blocks, estimated work %" PRIu64 ", %" PRIu64
                " active voxels -> %s\n",
                brickName(brick).c_str(), part.blocks(brick.index).size(), part.work(brick.index),
                uint64_t(grid->activeVoxelCount()), path.c_str());
    return 0;
}

int check(const std::string& dir, int n)
{
    std::vector<std::string> parts;
    for (int k = 0; k < n; ++k) parts.push_back(dir + "/part-" + std::to_string(k) + ".vdb");
    mergeBricks(parts, dir + "/merged.vdb");
    const auto merged =
        openvdb::gridPtrCast<openvdb::FloatGrid>(readVdbGrid(dir + "/merged.vdb", "density"));
    const test::BrickCase c = test::sparseCase();
    const openvdb::FloatGrid::Ptr whole = sampleField(*c.field, c.settings);
    const uint64_t a = test::gridDigest(*merged), b = test::gridDigest(*whole);
    std::printf("merged %d bricks: digest %016" PRIx64 ", %" PRIu64
                " active voxels; one process: digest %016" PRIx64 ", %" PRIu64 "\n",
                n, a, uint64_t(merged->activeVoxelCount()), b, uint64_t(whole->activeVoxelCount()));
    if (a != b || merged->activeVoxelCount() != whole->activeVoxelCount()) {
        std::fprintf(stderr, "slurm_brick_job: the merged grid differs from the single-process grid\n");
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    try {
        openvdb::initialize();
        const std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "sample" && argc == 3) return sample(argv[2]);
        if (mode == "check" && argc == 4) return check(argv[2], std::atoi(argv[3]));
        std::fprintf(stderr, "usage: slurm_brick_job sample DIR | check DIR N\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "slurm_brick_job: %s\n", e.what());
        return 1;
    }
}
