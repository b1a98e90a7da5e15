#pragma once
//! Process-wide tuning of the C allocator, called first thing by the `patina` and
//! `patina-view` mains and by the benchmarks (bench/bench_meshes.h).
namespace patina {

//! Keeps freed memory in the process: blocks up to 32 MiB (glibc's limit for this setting) come from the heap rather than from
//! fresh mmap pages, and the heap is not trimmed back (glibc M_MMAP_THRESHOLD, M_TRIM_THRESHOLD;
//! no-op elsewhere). Each pipeline step allocates and frees large temporaries; with glibc's
//! defaults every one of them was mapped again and page-faulted in, which on the project's
//! 2-core VMs cost about 40 % of the bunny's resample (bench/RESULTS.md). Peak memory is
//! unchanged; the process keeps its peak until it exits.
void tune_allocator();

}  // namespace patina
