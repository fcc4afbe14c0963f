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
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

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

/// Arrays from this size up are placed in whole, aligned huge pages (HugePageArray).
constexpr std::size_t kHugePageArrayMinBytes = std::size_t(512) << 10;
constexpr std::size_t kHugePageBytes = std::size_t(2) << 20;

/// A fixed-size array of n trivially copyable T, contents uninitialised. From 512 KiB up it
/// occupies whole 2 MiB-aligned huge pages, advised before the first touch (so a few faults
/// instead of one per 4 KiB page, at the price of up to 2 MiB of slack); smaller arrays use
/// plain operator new. Copies are deep.
///
/// The alignment is done by hand inside a plain allocation 2 MiB larger (the slack is never
/// touched, so never resident): glibc serves an aligned operator new of this size with a
/// fresh mmap every time, zeroed page by page by the kernel, where a plain one comes from the
/// heap from the second call on (its mmap threshold rises to the size last freed).
template <typename T>
class HugePageArray {
  static_assert(std::is_trivially_copyable<T>::value, "HugePageArray: T must be trivially copyable");

 public:
  HugePageArray() = default;
  explicit HugePageArray(std::size_t n) { allocate(n); }
  HugePageArray(const HugePageArray& other) : HugePageArray(other.size_) {
    if (size_ > 0) std::memcpy(data_, other.data_, size_ * sizeof(T));
  }
  HugePageArray(HugePageArray&& other) noexcept : data_(other.data_), size_(other.size_), block_(other.block_) {
    other.data_ = nullptr;
    other.size_ = 0;
    other.block_ = nullptr;
  }
  HugePageArray& operator=(HugePageArray other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(block_, other.block_);
    return *this;
  }
  ~HugePageArray() { release(); }

  std::size_t size() const { return size_; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void allocate(std::size_t n) {
    size_ = n;
    const std::size_t bytes = n * sizeof(T);
    if (bytes == 0) return;
    if (bytes < kHugePageArrayMinBytes) {
      block_ = ::operator new(bytes);
      data_ = static_cast<T*>(block_);
      return;
    }
    const std::size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    block_ = ::operator new(rounded + kHugePageBytes);
    const auto start = reinterpret_cast<std::uintptr_t>(block_);
    data_ = reinterpret_cast<T*>((start + kHugePageBytes - 1) & ~(std::uintptr_t(kHugePageBytes) - 1));
#if defined(__linux__) && defined(MADV_HUGEPAGE) && !defined(HEATPOSE_NO_HUGE_PAGES)
    (void)madvise(static_cast<void*>(data_), rounded, MADV_HUGEPAGE);
#endif
  }
  void release() {
    if (block_ != nullptr) ::operator delete(block_);
    block_ = nullptr;
    data_ = nullptr;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  void* block_ = nullptr;  // what operator new returned
};

/// One block of raw scratch memory, kept while large enough: per-point arrays carved from
/// one block share its huge pages (a HugePageArray: whole aligned ones, where separate
/// allocations of a few MB each, or an unaligned block, would leave megabytes of 4 KiB
/// pages at its ends).
class ScratchArena {
 public:
  /// At least `bytes` bytes, 64-byte aligned; contents unspecified. Invalidates earlier
  /// pointers when it grows.
  unsigned char* reserve(std::size_t bytes) {
    if (bytes + 64 > block_.size()) block_ = HugePageArray<unsigned char>(bytes + 64);
    const auto address = reinterpret_cast<std::uintptr_t>(block_.data());
    return block_.data() + ((64 - address % 64) % 64);
  }

 private:
  HugePageArray<unsigned char> block_;
};

/// Bytes for `count` objects of T, rounded up to a multiple of 64 (keeps carved arrays aligned).
template <typename T>
constexpr std::size_t arena_bytes(std::size_t count) {
  return (count * sizeof(T) + 63) / 64 * 64;
}

}  // namespace detail
}  // namespace heatpose
