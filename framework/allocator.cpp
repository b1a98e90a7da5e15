#include "framework/allocator.h"

#include <cstddef>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace patina {

void tune_allocator() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest accepted value (64-bit)
  mallopt(M_TRIM_THRESHOLD, -1);  // as unsigned: never trim
#endif
}

}  // namespace patina
