// The heap settings of the tetpress command (see heap_settings.hpp).
#include "heap_settings.hpp"

#include <cstdlib>  // before the test below: it defines __GLIBC__ where glibc is the C library

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace tetpress::app {

void keep_large_blocks_on_the_heap() {
#if defined(__GLIBC__)
  constexpr int kLargestHeapBlock = 256 << 20;
  mallopt(M_MMAP_THRESHOLD, kLargestHeapBlock);
  mallopt(M_TRIM_THRESHOLD, kLargestHeapBlock);
#endif
}

}  // namespace tetpress::app
