// keep_freed_memory(): let glibc keep the memory a frame frees for the next frame.
//
// Image stages allocate and free buffers of megabytes every frame. By default glibc serves
// those with mmap and returns them to the kernel on free (and trims the heap), so each frame
// faults the same pages in again: on two cores that was a quarter of the towel graph's time,
// in the kernel. Raising the mmap and trim thresholds keeps the freed memory in the process,
// bounded by the largest working set a run reaches. Call it once, first thing in main().
#pragma once

#include <malloc.h>

namespace graspflow {

inline void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's largest: buffers up to 32 MiB come from the heap
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
}

}  // namespace graspflow
