#include "vdb/ParallelBuffers.h"

#include <openvdb/openvdb.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

namespace vdbnoise::detail {

namespace {

/// An output stream buffer that appends to a string (the bytes of one batch of leaves).
class StringSink final : public std::streambuf {
public:
    explicit StringSink(std::string& out) : mOut(out) {}

protected:
    int_type overflow(int_type c) override
    {
        if (!traits_type::eq_int_type(c, traits_type::eof()))
            mOut.push_back(traits_type::to_char_type(c));
        return traits_type::not_eof(c);
    }

    std::streamsize xsputn(const char* s, std::streamsize n) override
    {
        mOut.append(s, size_t(n));
        return n;
    }

private:
    std::string& mOut;
};

/// Leaves per batch: enough to make a batch's task worth its overhead, few enough that the
/// batches in flight stay small (about 0.5 MiB each, uncompressed floats).
constexpr size_t kLeavesPerBatch = 256;

/// Tree::writeBuffers(os, toHalf), which writes every leaf's buffers in depth-first order (the
/// internal nodes and the root write none): the leaves, in that order (Tree::getNodes), split
/// into batches; each batch serialised into memory through a stream with os's settings
/// (compression, background, stream metadata: copyfmt), on any thread, then written to os in
/// order.
template <typename TreeT>
void writeBuffersOf(std::ostream& os, const TreeT& tree, bool toHalf)
{
    using LeafT = typename TreeT::LeafNodeType;
    std::vector<const LeafT*> leaves;
    leaves.reserve(size_t(tree.leafCount()));
    tree.getNodes(leaves);
    // Buffers still in a file load on first use; OpenVDB's own writer handles them.
    for (const LeafT* leaf : leaves) {
        if (leaf->buffer().isOutOfCore()) {
            tree.writeBuffers(os, toHalf);
            return;
        }
    }
    const size_t batches = (leaves.size() + kLeavesPerBatch - 1) / kLeavesPerBatch;
    size_t next = 0;
    const auto input = tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                                      [&](tbb::flow_control& control) -> size_t {
                                                          if (next == batches) {
                                                              control.stop();
                                                              return 0;
                                                          }
                                                          return next++;
                                                      });
    // The batches' bytes live in slots this function owns, one per token, and only indices
    // pass between the stages: a pipeline that stops on an exception drops the items in flight
    // without destroying them. The last stage is serial in order, so the batches alive at once
    // are consecutive and never share a slot.
    const size_t tokens = 2 * size_t(std::max(1, tbb::this_task_arena::max_concurrency())) + 1;
    std::vector<std::string> slots(tokens);
    const auto serialise =
        tbb::make_filter<size_t, size_t>(tbb::filter_mode::parallel, [&](size_t batch) {
            std::string& bytes = slots[batch % tokens];
            bytes.clear();
            bytes.reserve(kLeavesPerBatch *
                          (sizeof(LeafT) + LeafT::SIZE * sizeof(typename LeafT::ValueType)));
            StringSink sink(bytes);
            std::ostream memory(&sink);
            memory.copyfmt(os);
            const size_t end = std::min(leaves.size(), (batch + 1) * kLeavesPerBatch);
            for (size_t i = batch * kLeavesPerBatch; i < end; ++i)
                leaves[i]->writeBuffers(memory, toHalf);
            return batch;
        });
    size_t written = 0;
    const auto output =
        tbb::make_filter<size_t, void>(tbb::filter_mode::serial_in_order, [&](size_t batch) {
            const std::string& bytes = slots[batch % tokens];
            os.write(bytes.data(), std::streamsize(bytes.size()));
            ++written;
        });
    // The stream's fill character is set on its first use: set it here, so that the batches'
    // copyfmt only read the stream.
    (void)os.fill();
    // A context of its own: a cancelled task group of the caller's would otherwise stop the
    // pipeline early, without an exception, and leave the file without some of its leaves.
    tbb::task_group_context context(tbb::task_group_context::isolated);
    tbb::parallel_pipeline(tokens, input & serialise & output, context);
    if (written != batches) throw std::runtime_error("writing the leaf buffers stopped early");
}

/// A grid sharing another grid's tree and transform, with its own copy of metadata, that writes
/// its buffers through writeBuffersOf. Everything else (its type name, its topology, its
/// metadata and transform as written) is the grid type's own.
template <typename GridT>
class ParallelBuffersGrid final : public GridT {
public:
    ParallelBuffersGrid(const GridT& grid, const openvdb::MetaMap& metadata)
        : GridT(std::const_pointer_cast<typename GridT::TreeType>(grid.constTreePtr()))
    {
        static_cast<openvdb::MetaMap&>(*this) = metadata;
        this->setTransform(
            std::const_pointer_cast<openvdb::math::Transform>(grid.constTransformPtr()));
    }

    void writeBuffers(std::ostream& os) const override
    {
        writeBuffersOf(os, this->tree(), this->saveFloatAsHalf());
    }
};

template <typename GridT>
openvdb::GridBase::ConstPtr wrap(const openvdb::GridBase::ConstPtr& grid,
                                 const openvdb::MetaMap& metadata)
{
    const auto typed = openvdb::gridConstPtrCast<GridT>(grid);
    return typed ? std::make_shared<const ParallelBuffersGrid<GridT>>(*typed, metadata) : nullptr;
}

}  // namespace

openvdb::GridBase::ConstPtr withParallelBuffers(const openvdb::GridBase::ConstPtr& grid,
                                                const openvdb::MetaMap* metadata)
{
    if (!grid) return grid;
    const openvdb::MetaMap& meta = metadata ? *metadata : *grid;
    if (auto g = wrap<openvdb::FloatGrid>(grid, meta)) return g;
    if (auto g = wrap<openvdb::Vec3SGrid>(grid, meta)) return g;
    return metadata ? grid->copyGridReplacingMetadata(*metadata) : grid;
}

void writeTreeBuffersInParallel(std::ostream& os, const openvdb::TreeBase& tree, bool toHalf)
{
    if (const auto* f = dynamic_cast<const openvdb::FloatTree*>(&tree)) {
        writeBuffersOf(os, *f, toHalf);
    } else if (const auto* v = dynamic_cast<const openvdb::Vec3STree*>(&tree)) {
        writeBuffersOf(os, *v, toHalf);
    } else {
        tree.writeBuffers(os, toHalf);
    }
}

}  // namespace vdbnoise::detail
