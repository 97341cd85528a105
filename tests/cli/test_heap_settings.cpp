// The command's heap settings: a 64 MB block is mapped by glibc's defaults, and comes from the
// heap (and stays there when freed) once keep_large_blocks_on_the_heap() has run.
#include <gtest/gtest.h>

#include <cstdlib>

#include "heap_settings.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace {

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
std::size_t mapped_bytes() { return mallinfo2().hblkhd; }

// A block of `bytes`, written at both ends so that it is really there.
char* touched_block(std::size_t bytes) {
  auto* block = static_cast<char*>(std::malloc(bytes));
  volatile char* ends = block;
  ends[0] = 1;
  ends[bytes - 1] = 1;
  return block;
}
#endif

TEST(HeapSettings, LargeBlocksComeFromTheHeapOnceSet) {
#if !defined(__GLIBC__) || defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "glibc's own allocator only";
#else
  constexpr std::size_t kBlock = std::size_t{64} << 20;
  const std::size_t mapped_at_start = mapped_bytes();
  char* by_default = touched_block(kBlock);
  EXPECT_GE(mapped_bytes(), mapped_at_start + kBlock);  // glibc's default: a mapping of its own
  std::free(by_default);
  tetpress::app::keep_large_blocks_on_the_heap();
  const std::size_t mapped_before = mapped_bytes();
  char* on_heap = touched_block(kBlock);
  EXPECT_EQ(mapped_bytes(), mapped_before);
  const std::size_t heap_with_block = mallinfo2().arena;
  EXPECT_GE(heap_with_block, kBlock);
  std::free(on_heap);
  EXPECT_EQ(mallinfo2().arena, heap_with_block);  // not trimmed: the next array finds it
#endif
}

}  // namespace
