#include "HeapTuning.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#endif

namespace vdbnoise::cli {

void tuneHeapForVolumes()
{
#if defined(__linux__) && defined(__GLIBC__) && defined(M_TOP_PAD) && defined(MADV_HUGEPAGE)
    if (const char* off = std::getenv("VDBNOISE_HEAP_TUNING"); off && std::strcmp(off, "0") == 0)
        return;
    // The main arena (brk heap) grows 256 MiB at a time (address space only until touched), keeps
    // what it freed, and serves blocks up to 32 MiB itself. The other threads keep arenas of their
    // own: with all of them on one arena, the compression of a file's leaves, which allocates and
    // frees several blocks per leaf on every thread, waits on its lock (a 1024³ cloud wrote in
    // 0.7 s instead of 0.3 s, bench/: `cloud` section).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    mallopt(M_TOP_PAD, 256 << 20);
    void* volatile grow = std::malloc(1 << 20);  // beyond the top chunk: the heap grows now
    // Ask for transparent huge pages over the heap as it stands (2 MiB aligned).
    if (FILE* maps = std::fopen("/proc/self/maps", "r")) {
        char line[512];
        unsigned long lo = 0, hi = 0;
        while (std::fgets(line, sizeof line, maps)) {
            if (std::strstr(line, "[heap]")) std::sscanf(line, "%lx-%lx", &lo, &hi);
        }
        std::fclose(maps);
        const unsigned long huge = 2ul << 20, start = (lo + huge - 1) & ~(huge - 1);
        if (hi > start) madvise(reinterpret_cast<void*>(start), hi - start, MADV_HUGEPAGE);
    }
    std::free(grow);
#endif
}

}  // namespace vdbnoise::cli
