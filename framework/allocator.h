#pragma once
#include <cstddef>
#include <new>
#include <string>

//! Process-wide tuning of the C allocator, called first thing by the `patina` and
//! `patina-view` mains and by the benchmarks (bench/bench_meshes.h).
namespace patina {

//! Keeps freed memory in the process: blocks up to 32 MiB (glibc's limit for this setting) come from the heap rather than from
//! fresh mmap pages, and the heap is not trimmed back (glibc M_MMAP_THRESHOLD, M_TRIM_THRESHOLD;
//! no-op elsewhere). Each pipeline step allocates and frees large temporaries; with glibc's
//! defaults every one of them was mapped again and page-faulted in, which on the project's
//! 2-core VMs cost about 40 % of the bunny's resample (bench/RESULTS.md). Peak memory is
//! unchanged; the process keeps its peak until it exits.
//!
//! Transparent huge pages for the heap: glibc (>= 2.35) madvises its heap and arenas for THP
//! only when the tunable `glibc.malloc.hugetlb=1` is set at process start, so when the kernel
//! offers THP (`/sys/kernel/mm/transparent_hugepage/enabled` is not `[never]`) and
//! GLIBC_TUNABLES does not mention it, this adds it and re-executes the program
//! (/proc/self/exe) with the same arguments; argv == nullptr reads them from /proc/self/cmdline.
//! A first touch of fresh memory costs one fault per 2 MiB instead of per 4 KiB: the bunny's
//! cold resample node 2.6-2.8 s -> 2.1-2.2 s (bench/RESULTS.md). Results do not change.
//! PATINA_NO_HUGE_PAGES=1 in the environment turns it off; if the exec fails, the program
//! simply goes on without.
void tune_allocator(char** argv = nullptr);
//! The in-process part of tune_allocator (the mmap and trim thresholds), without the re-execution:
//! for a library loaded into another program (the Python module).
void tune_malloc_thresholds();

//! What `operator new` throws when memory runs out (a `ulimit -v` too small for the input,
//! or the machine's memory): a std::bad_alloc that says how much was asked for.
class OutOfMemory : public std::bad_alloc {
 public:
  explicit OutOfMemory(std::size_t bytes);
  //! for a library that reports only that its allocation failed: "an allocation for WHAT failed"
  explicit OutOfMemory(const char* what);
  const char* what() const noexcept override { return what_; }
  std::size_t bytes() const { return bytes_; }

 private:
  std::size_t bytes_;
  char what_[96];
};

//! "out of memory: an allocation of 1.2 GiB failed (...)" for any bad_alloc.
std::string out_of_memory_message(const std::bad_alloc& e);

}  // namespace patina
