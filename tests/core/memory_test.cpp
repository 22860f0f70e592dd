// The huge-page allocator: aligned, usable, and a vector built on it behaves as any other.
#include "stereonav/core/memory.hpp"

#include <cstdint>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace stereonav {
namespace {

TEST(HugePageAllocator, GivesMemoryAlignedTo2MBThatHoldsWhatIsWritten) {
  std::vector<std::uint16_t, HugePageAllocator<std::uint16_t>> v(3'000'000);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % (std::uintptr_t{2} << 20), 0u);
  EXPECT_EQ(std::accumulate(v.begin(), v.end(), 0u), 0u) << "value-initialised, as std::allocator's";
  std::iota(v.begin(), v.end(), std::uint16_t{0});
  v.resize(5'000'000, 7);  // grows into a new block: the contents move
  EXPECT_EQ(v[123'456], static_cast<std::uint16_t>(123'456));
  EXPECT_EQ(v[4'999'999], 7);
  void* small = allocateHugePages(1);
  EXPECT_NE(small, nullptr);
  releaseHugePages(small);
}

}  // namespace
}  // namespace stereonav
