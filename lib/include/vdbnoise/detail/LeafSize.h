#pragma once

/// @file detail/LeafSize.h
/// @brief The size of a grid leaf, the one definition shared by the fields (field/Field.h, where
///        users meet it) and the per-instruction-set leaf kernels (detail/KernelAbi.h). Plain
///        constants only: no OpenVDB, nothing inline that the kernel builds could share.

namespace vdbnoise {

/// Voxels per leaf axis and per leaf (OpenVDB's LeafNode<T, 3>).
inline constexpr int kLeafDim = 8;
inline constexpr int kLeafVoxels = kLeafDim * kLeafDim * kLeafDim;

}  // namespace vdbnoise
