#pragma once

/// @file vdb/ParallelBuffers.h
/// @brief Grids whose leaf buffers are serialised in parallel when an io::Archive writes them
///        (internal). OpenVDB writes a grid's buffers leaf after leaf on one thread, compressing
///        each (blosc, zip) as it goes; a 1024³ cloud spends 0.6 s there. The grids made here
///        serialise batches of leaves on every thread of the caller's arena, each into memory with
///        the stream's settings, and hand the batches to the stream in tree order: the same bytes
///        as Grid::writeBuffers, for any thread count.

#include <openvdb/Grid.h>
#include <openvdb/Metadata.h>

#include <ostream>

namespace vdbnoise::detail {

/// A grid that shares grid's tree and transform, carries metadata (grid's own when null), and
/// writes its buffers in parallel. Grid types other than float and Vec3s (and trees with
/// out-of-core leaves, at write time) keep OpenVDB's own writer; null gives null.
openvdb::GridBase::ConstPtr withParallelBuffers(const openvdb::GridBase::ConstPtr& grid,
                                                const openvdb::MetaMap* metadata = nullptr);

/// The buffers of tree (a FloatTree or Vec3STree) as Tree::writeBuffers(os, toHalf) writes them,
/// serialised in parallel (for tests: the bytes are compared with OpenVDB's writer).
void writeTreeBuffersInParallel(std::ostream& os, const openvdb::TreeBase& tree, bool toHalf);

}  // namespace vdbnoise::detail
