// vdb_digest FILE.vdb: one line per grid, "NAME TYPE VOXELSIZE ACTIVE DIGEST", where DIGEST is a
// 64-bit FNV-1a hash of the grid's topology and bits: every leaf's origin, value mask and whole
// buffer, then every active tile's bounding box and value, in the tree's own order. Two grids
// with the same digest have the same topology and the same bits (up to hash collisions); the
// grid-identity test compares them against digests recorded from an earlier build.

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

namespace {

struct Fnv1a {
    uint64_t h = 1469598103934665603ull;
    void add(const void* data, size_t n)
    {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    }
    template <typename T>
    void add(const T& v)
    {
        add(&v, sizeof(T));
    }
};

template <typename GridT>
uint64_t digest(const GridT& grid)
{
    using ValueT = typename GridT::ValueType;
    Fnv1a f;
    const ValueT background = grid.background();
    f.add(&background, sizeof(ValueT));
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        f.add(o.x()), f.add(o.y()), f.add(o.z());
        const auto& mask = leaf->getValueMask();
        for (openvdb::Index w = 0; w < mask.WORD_COUNT; ++w)
            f.add(mask.template getWord<openvdb::Index64>(w));
        for (openvdb::Index n = 0; n < leaf->SIZE; ++n) {
            const ValueT v = leaf->getValue(n);
            f.add(&v, sizeof(ValueT));
        }
    }
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        if (!it.isTileValue()) continue;
        const openvdb::CoordBBox b = it.getBoundingBox();
        f.add(b.min().x()), f.add(b.min().y()), f.add(b.min().z());
        f.add(b.max().x()), f.add(b.max().y()), f.add(b.max().z());
        const ValueT v = *it;
        f.add(&v, sizeof(ValueT));
    }
    return f.h;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: vdb_digest FILE.vdb\n");
        return 2;
    }
    try {
        openvdb::initialize();
        openvdb::io::File file(argv[1]);
        file.open(false);
        openvdb::GridPtrVecPtr grids = file.getGrids();
        file.close();
        std::vector<openvdb::GridBase::Ptr> sorted(grids->begin(), grids->end());
        std::sort(sorted.begin(), sorted.end(),
                  [](const auto& a, const auto& b) { return a->getName() < b->getName(); });
        for (const auto& g : sorted) {
            uint64_t h = 0;
            if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) {
                h = digest(*fg);
            } else if (auto vg = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
                h = digest(*vg);
            } else {
                std::fprintf(stderr, "vdb_digest: grid '%s' has unsupported type %s\n",
                             g->getName().c_str(), g->type().c_str());
                return 1;
            }
            std::printf("%s %s %.17g %" PRIu64 " %016" PRIx64 "\n", g->getName().c_str(),
                        g->type().c_str(), g->voxelSize()[0], g->activeVoxelCount(), h);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdb_digest: %s\n", e.what());
        return 1;
    }
    return 0;
}
