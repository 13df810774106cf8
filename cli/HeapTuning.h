#pragma once

/// @file HeapTuning.h
/// @brief Malloc settings for the volume commands (cloud, marble, field, run).

namespace vdbnoise::cli {

/// A volume is tens of thousands of 2 KiB leaf buffers, each first write to a fresh 4 KiB page a
/// page fault (20 µs on a paravirtualised VM). The main arena grown in 256 MiB steps of
/// transparent huge pages instead cuts the sampler's allocation cost about threefold (bench/:
/// `cli` section); the other threads keep their own arenas, so that parallel allocation (the
/// compression of a file's leaves) does not wait on one lock. Linux and glibc only, advice only
/// (harmless where unsupported); VDBNOISE_HEAP_TUNING=0 turns it off.
void tuneHeapForVolumes();

}  // namespace vdbnoise::cli
