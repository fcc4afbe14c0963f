// A byte reader for the fuzz targets: every read succeeds (zeros once the input runs out),
// so any byte string is a valid test case and libFuzzer's mutations stay meaningful.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace heatpose_fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : std::uint8_t(0); }
  bool flag() { return (byte() & 1u) != 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  /// An integer in [lo, hi].
  long long integer(long long lo, long long hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    std::uint64_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
    return lo + static_cast<long long>(v % span);
  }
  /// A value in [lo, hi] on a 16-bit grid.
  double in_range(double lo, double hi) { return lo + (hi - lo) * (u16() / 65535.0); }
  /// Usually a value in [lo, hi]; one time in eight a hostile one (0, negative, huge, tiny,
  /// infinite, NaN, or any double's bits).
  double option(double lo, double hi) {
    const std::uint8_t selector = byte();
    if ((selector & 7u) != 0) return in_range(lo, hi);
    static const double special[] = {0.0,
                                     -1.0,
                                     1e308,
                                     -1e308,
                                     1e-310,
                                     std::numeric_limits<double>::infinity(),
                                     -std::numeric_limits<double>::infinity(),
                                     std::numeric_limits<double>::quiet_NaN()};
    const int which = selector >> 4;
    if (which < 8) return special[which];
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits = (bits << 8) | byte();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::size_t remaining() const { return size_ - at_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

}  // namespace heatpose_fuzz
