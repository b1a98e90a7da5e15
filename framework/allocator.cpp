#include "framework/allocator.h"

#include <cstddef>  // defines __GLIBC__ on glibc
#include <cstdio>
#include <cstdlib>
#include <new>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#include <unistd.h>
#endif

namespace patina {

namespace {

#if defined(__GLIBC__)
bool kernel_offers_thp() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(f, mode);
  return !mode.empty() && mode.find("[never]") == std::string::npos;
}

//! re-executes the program with glibc's THP tunable; returns only when it does not
void reexec_with_huge_pages(char** argv) {
  if (const char* off = std::getenv("PATINA_NO_HUGE_PAGES"); off && *off && std::string(off) != "0") return;
  const char* t = std::getenv("GLIBC_TUNABLES");
  std::string tunables = t ? t : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;  // chosen already (by us or the user)
  if (!kernel_offers_thp()) return;
  std::string cmdline;
  std::vector<char*> args;
  if (argv) {
    for (char** a = argv; *a; ++a) args.push_back(*a);
  } else {
    std::ifstream f("/proc/self/cmdline", std::ios::binary);
    cmdline.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    for (std::size_t i = 0; i < cmdline.size(); i += std::char_traits<char>::length(&cmdline[i]) + 1)
      args.push_back(&cmdline[i]);
  }
  if (args.empty()) return;
  args.push_back(nullptr);
  tunables = tunables.empty() ? "glibc.malloc.hugetlb=1" : tunables + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", args.data());
  // not replaced (no /proc, no permission): go on as we are, and do not try again in children
}
#endif

}  // namespace

void tune_malloc_thresholds() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest accepted value (64-bit)
  mallopt(M_TRIM_THRESHOLD, -1);  // as unsigned: never trim
#endif
}

void tune_allocator(char** argv) {
#if defined(__GLIBC__)
  reexec_with_huge_pages(argv);
#else
  (void)argv;
#endif
  tune_malloc_thresholds();
}

}  // namespace patina

// --- out of memory ----------------------------------------------------------------------------
// The global operator new is replaced (as the standard allows) only to throw OutOfMemory, which
// carries the size, instead of a bare std::bad_alloc; allocation itself is malloc as before.

namespace patina {

OutOfMemory::OutOfMemory(std::size_t bytes) : bytes_(bytes) {
  const double mib = double(bytes) / (1024.0 * 1024.0);
  if (mib >= 1024) std::snprintf(what_, sizeof what_, "an allocation of %.1f GiB failed", mib / 1024);
  else if (mib >= 1) std::snprintf(what_, sizeof what_, "an allocation of %.1f MiB failed", mib);
  else std::snprintf(what_, sizeof what_, "an allocation of %zu bytes failed", bytes);
}

OutOfMemory::OutOfMemory(const char* what) : bytes_(0) {
  std::snprintf(what_, sizeof what_, "an allocation for %s failed", what);
}

std::string out_of_memory_message(const std::bad_alloc& e) {
  const auto* oom = dynamic_cast<const OutOfMemory*>(&e);
  return std::string("out of memory: ") + (oom ? oom->what() : "an allocation failed") +
         " (the process's memory limit, `ulimit -v` or the machine's memory, is too small for this input; "
         "raise it or run on a smaller scan)";
}

}  // namespace patina

// Sanitizer runtimes replace operator new themselves (and pair it with their operator delete).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PATINA_KEEP_RUNTIME_NEW 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define PATINA_KEEP_RUNTIME_NEW 1
#endif

#ifndef PATINA_KEEP_RUNTIME_NEW
namespace {
void* allocate_or_throw(std::size_t n) {
  if (n == 0) n = 1;
  for (;;) {
    if (void* p = std::malloc(n)) return p;
    std::new_handler h = std::get_new_handler();
    if (!h) throw patina::OutOfMemory(n);
    h();
  }
}
}  // namespace

void* operator new(std::size_t n) { return allocate_or_throw(n); }
void* operator new[](std::size_t n) { return allocate_or_throw(n); }
#endif
