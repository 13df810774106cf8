// Consumer of the installed vdbnoise package: Perlin noise into a tiny fog volume, written with
// writeVdb and read back with readVdb. Prints one line that the package test checks.

#include <vdbnoise/noise/Perlin.h>
#include <vdbnoise/vdb/Io.h>
#include <vdbnoise/vdb/VdbFile.h>
#include <vdbnoise/version.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: consumer OUT.vdb\n");
        return 2;
    }
    try {
        openvdb::initialize();
        const double h = 1.0 / 8.0;
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
        grid->setName("density");
        grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
        xform->postTranslate(openvdb::Vec3d(0.5 * h));
        grid->setTransform(xform);
        auto acc = grid->getAccessor();
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k) {
                    const double n =
                        vdbnoise::perlin((i + 0.5) * h * 4, (j + 0.5) * h * 4, (k + 0.5) * h * 4);
                    const float v = float(std::clamp(0.5 + n, 0.0, 1.0));
                    if (v > 0.0f) acc.setValue(openvdb::Coord(i, j, k), v);
                }
        vdbnoise::writeVdb(argv[1], {grid});
        const openvdb::GridPtrVecPtr back = vdbnoise::readVdb(argv[1]);
        const auto read = openvdb::gridPtrCast<openvdb::FloatGrid>(back->front());
        std::printf(
            "consumer: vdbnoise %s (library %s), perlin(0.5, 0.25, 0.125) = %.6f, "
            "wrote %llu active voxels, read back %zu grid '%s' with %llu active voxels\n",
            vdbnoise::kVersionString, vdbnoise::libraryVersion(),
            vdbnoise::perlin(0.5, 0.25, 0.125),
            static_cast<unsigned long long>(grid->activeVoxelCount()), back->size(),
            read->getName().c_str(), static_cast<unsigned long long>(read->activeVoxelCount()));
        return read->activeVoxelCount() == grid->activeVoxelCount() ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "consumer: error: %s\n", e.what());
        return 1;
    }
}
