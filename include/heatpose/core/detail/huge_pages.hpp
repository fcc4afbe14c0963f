// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/detail/huge_pages.hpp
/// Large fresh buffers (a mesh's vertices, FPS's scratch at 10^6 points) cost their page
/// faults more than the work that fills them: one fault per 4 KiB page, 0.1 us on bare metal
/// and 10+ us under some hypervisors. Where Linux offers transparent huge pages in `madvise`
/// mode (the common default), advising a buffer before its first touch makes it fault in
/// 2 MiB at a time. Advice only: nothing changes where it is not supported or fails.
/// Define HEATPOSE_NO_HUGE_PAGES to turn the advice off.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace heatpose {
namespace detail {

/// Buffers smaller than this are not advised (a huge page must fit inside, twice).
constexpr std::size_t kHugePageAdviceMinBytes = std::size_t(4) << 20;

/// Advises the kernel to back the 2 MiB-aligned part of [data, data + bytes) with huge pages.
/// Call it on memory not yet written (just allocated, not value-initialised).
inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(HEATPOSE_NO_HUGE_PAGES)
  if (data == nullptr || bytes < kHugePageAdviceMinBytes) return;
  constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
  const auto start = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (start + huge - 1) & ~(huge - 1), end = (start + bytes) & ~(huge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

/// One block of raw scratch memory, kept while large enough and advised to huge pages when
/// (re)allocated: per-point arrays carved from one block share its huge pages, where
/// separate allocations of a few MB each would not hold a single aligned one.
class ScratchArena {
 public:
  /// At least `bytes` bytes, 64-byte aligned; contents unspecified. Invalidates earlier
  /// pointers when it grows.
  unsigned char* reserve(std::size_t bytes) {
    if (bytes + 64 > capacity_) {
      block_.reset(new unsigned char[bytes + 64]);
      capacity_ = bytes + 64;
      advise_huge_pages(block_.get(), capacity_);
    }
    const auto address = reinterpret_cast<std::uintptr_t>(block_.get());
    return block_.get() + ((64 - address % 64) % 64);
  }

 private:
  std::unique_ptr<unsigned char[]> block_;
  std::size_t capacity_ = 0;
};

/// Bytes for `count` objects of T, rounded up to a multiple of 64 (keeps carved arrays aligned).
template <typename T>
constexpr std::size_t arena_bytes(std::size_t count) {
  return (count * sizeof(T) + 63) / 64 * 64;
}

}  // namespace detail
}  // namespace heatpose
