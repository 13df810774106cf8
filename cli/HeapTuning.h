#pragma once

/// @file HeapTuning.h
/// @brief Malloc settings for the volume commands (cloud, marble, field, run).

namespace vdbnoise::cli {

/// A volume is tens of thousands of 2 KiB leaf buffers, each first write to a fresh 4 KiB page a
/// page fault (20 µs on a paravirtualised VM), and glibc grows its per-thread arenas a page at a
/// time with mprotect. One arena grown in 256 MiB steps of transparent huge pages instead cuts the
/// sampler's allocation cost about fourfold (bench/: `cli` section). Linux and glibc only, advice
/// only (harmless where unsupported); VDBNOISE_HEAP_TUNING=0 turns it off.
void tuneHeapForVolumes();

}  // namespace vdbnoise::cli
