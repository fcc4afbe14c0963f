// Hostile input at the tensor boundary: TensorView extents and strides whose products
// overflow (size(), is_contiguous() and the row-major strides included), null data, and
// DLPack tensors that lie about their device, dtype, rank, lanes, shape, strides or offset.
#include <catch2/catch.hpp>

#include <heatpose/core/crop.hpp>
#include <heatpose/core/dlpack.hpp>
#include <heatpose/core/tensor_view.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "hostile/hostile_support.hpp"
#include "support/fake_dlpack.hpp"

using namespace heatpose;
using heatpose_hostile::contains;

using Tensor = heatpose_test::FakeDLTensor;

TEST_CASE("hostile views: overflowing extents and strides, null data", "[core][errors]") {
  std::vector<float> buffer(64, 0.f);
  const TensorIndex huge = std::numeric_limits<TensorIndex>::max() / 2;
  const TensorView<const float, 3> overflow_extents(buffer.data(), {huge, huge, 4});
  CHECK_FALSE(validate_view(overflow_extents, "maps"));
  const TensorView<const float, 2> overflow_strides(buffer.data(), {4, 4}, {huge, 1});
  CHECK_FALSE(validate_view(overflow_strides, "maps"));
  const TensorView<const float, 2> null_data(nullptr, {4, 4});
  const Status null_status = validate_view(null_data, "maps");
  REQUIRE_FALSE(null_status);
  CHECK(contains(null_status.error().message, "maps"));
  const TensorView<const float, 2> zero_extent(buffer.data(), {0, 4});
  CHECK_FALSE(validate_view(zero_extent, "maps"));
  const TensorView<const float, 2> fine(buffer.data(), {8, 8});
  CHECK(validate_view(fine, "maps"));
}

TEST_CASE("hostile views: DLPack tensors that lie", "[core][errors]") {
  std::vector<float> buffer(2 * 4 * 4, 1.f);
  std::int64_t shape[3] = {2, 4, 4};
  std::int64_t strides[3] = {16, 4, 1};
  const Tensor good{buffer.data(), {1, 0}, 3, {2, 32, 1}, shape, strides, 0};
  REQUIRE(view_from_dlpack<float, 3>(good));
  auto fails = [](const Tensor& t, const char* part) {
    const auto v = view_from_dlpack<float, 3>(t);
    REQUIRE_FALSE(v);
    CAPTURE(v.error().message);
    CHECK(contains(v.error().message, part));
  };
  Tensor t = good;
  t.device.device_type = 2;  // CUDA memory
  fails(t, "device");
  t = good;
  t.ndim = 4;
  fails(t, "rank");
  t = good;
  t.dtype = {2, 16, 1};  // float16 read as float
  fails(t, "dtype");
  t = good;
  t.dtype.lanes = 4;
  fails(t, "lanes");
  t = good;
  t.data = nullptr;
  fails(t, "null data");
  t = good;
  t.shape = nullptr;
  fails(t, "null shape");
  t = good;
  t.byte_offset = 2;
  fails(t, "byte_offset");
  std::int64_t bad_shape[3] = {2, -4, 4};
  t = good;
  t.shape = bad_shape;
  fails(t, "extent");
  std::int64_t overflowing[3] = {std::numeric_limits<std::int64_t>::max() / 4, 4, 4};
  t = good;
  t.shape = overflowing;
  t.strides = nullptr;
  CHECK_FALSE(view_from_dlpack<float, 3>(t));
  std::int64_t huge_strides[3] = {std::numeric_limits<std::int64_t>::max() / 2, 4, 1};
  t = good;
  t.strides = huge_strides;
  CHECK_FALSE(view_from_dlpack<float, 3>(t));
}

TEST_CASE("hostile views: row-major extents whose product overflows give a view validate_view rejects",
          "[core][errors]") {
  // Found by the -O2 -DNDEBUG ASan + UBSan run: {2^62, 64, 64} overflowed (signed) in
  // size() and is_contiguous(), and the row-major strides wrapped.
  std::vector<float> buffer(64, 0.f);
  const TensorIndex big = TensorIndex{1} << 62;
  const std::array<TensorIndex, 3> shapes[] = {{big, 64, 64}, {64, big, 64}, {3, 5, big + 1}};
  for (const auto& shape : shapes) {
    const TensorView<const float, 3> view(buffer.data(), shape);
    CHECK(view.size() == 0);
    CHECK(view.empty());
    CHECK_FALSE(view.is_contiguous());
    for (int d = 0; d < 3; ++d) CHECK(view.stride(d) == 0);
    const Status status = validate_view(view, "maps");
    REQUIRE_FALSE(status);
    CAPTURE(status.error().message);
    CHECK(contains(status.error().message, "maps: the extents' product overflows"));
  }
  const Status big_first = validate_view(TensorView<const float, 3>(buffer.data(), {big, 64, 64}), "maps");
  REQUIRE_FALSE(big_first);
  CHECK(big_first.error().message ==
        "maps: the extents' product overflows (4611686018427387904 x 64 x 64 elements of 4 bytes)");
  // The channels-last factories multiply extents into strides the same way.
  const TensorIndex t40 = TensorIndex{1} << 40;
  const auto nhwc = nhwc_view(buffer.data(), 1, t40, t40, t40);
  CHECK(nhwc.size() == 0);
  CHECK(contains(validate_view(nhwc, "maps").error().message, "extents' product overflows"));
  const auto hwc = hwc_view(buffer.data(), 2, big, 4);
  CHECK(hwc.size() == 0);
  CHECK(contains(validate_view(hwc, "maps").error().message, "extents' product overflows"));
  // Nothing changes for a plausible view.
  const TensorView<const float, 3> fine(buffer.data(), {4, 4, 4});
  CHECK(fine.size() == 64);
  CHECK(fine.is_contiguous());
  CHECK(fine.stride(0) == 16);
  CHECK(validate_view(fine, "maps"));
}

TEST_CASE("hostile views: size() of an explicit-stride view whose extents' product overflows", "[core][errors]") {
  float cell = 0.f;
  const TensorIndex t40 = TensorIndex{1} << 40;
  const TensorView<const float, 3> view(&cell, {t40, t40, t40}, {0, 0, 0});
  CHECK(view.size() == 0);
  CHECK(view.empty());
  CHECK_FALSE(view.is_contiguous());
  const Status status = validate_view(view, "maps");
  REQUIRE_FALSE(status);
  CHECK(contains(status.error().message, "maps: the extents' product overflows"));
  const TensorView<const float, 2> negative(&cell, {-t40, t40}, {0, 0});
  CHECK(negative.size() == 0);
  CHECK_FALSE(validate_view(negative, "maps"));
}

TEST_CASE("hostile views: DLPack byte_offset near 2^63 or wrapping the address space", "[core][errors]") {
  // Found by the -O2 -DNDEBUG ASan + UBSan run: byte_offset ~2^63 was accepted, then decode
  // read through the wrapped pointer (SEGV).
  std::vector<float> buffer(2 * 4 * 4, 1.f);
  std::int64_t shape[3] = {2, 4, 4};
  const Tensor good{buffer.data(), {1, 0}, 3, {2, 32, 1}, shape, nullptr, 0};
  REQUIRE(view_from_dlpack<float, 3>(good));
  auto fails = [](const Tensor& t) {
    const auto v = view_from_dlpack<float, 3>(t);
    REQUIRE_FALSE(v);
    CAPTURE(v.error().message);
    CHECK(contains(v.error().message, "view_from_dlpack: byte_offset "));
    CHECK(contains(v.error().message, " overflows"));
  };
  Tensor t = good;
  for (const std::uint64_t offset : {(std::uint64_t{1} << 63) - 64, std::uint64_t{1} << 63,
                                     (std::uint64_t{1} << 63) + 64, std::numeric_limits<std::uint64_t>::max() - 63}) {
    t.byte_offset = offset;
    fails(t);
  }
  t.byte_offset = (std::uint64_t{1} << 63) - 64;
  CHECK(view_from_dlpack<float, 3>(t).error().message ==
        "view_from_dlpack: byte_offset 9223372036854775744 overflows (the tensor would end more than PTRDIFF_MAX "
        "bytes past data, or wrap the address space)");
  // Explicit strides too, and the same check for double.
  std::int64_t strides[3] = {16, 4, 1};
  t.strides = strides;
  fails(t);
  std::vector<double> doubles(32, 1.0);
  Tensor d{doubles.data(), {1, 0}, 3, {2, 64, 1}, shape, nullptr, std::uint64_t{1} << 63};
  CHECK_FALSE(view_from_dlpack<double, 3>(d));
  // Addresses that would wrap past the top or below zero (the views are never read).
  t = good;
  t.data = reinterpret_cast<void*>(std::numeric_limits<std::uintptr_t>::max() - 63);
  t.byte_offset = 64;
  fails(t);
  std::int64_t flipped[3] = {-16, -4, -1};
  t = good;
  t.data = reinterpret_cast<void*>(std::uintptr_t{64});
  t.strides = flipped;
  fails(t);
  // A byte_offset inside the buffer still works, with flipped strides as well.
  std::int64_t one_map[3] = {1, 4, 4};
  t = good;
  t.shape = one_map;
  t.byte_offset = 4 * sizeof(float);
  const auto offset_view = view_from_dlpack<float, 3>(t);
  REQUIRE(offset_view);
  CHECK(offset_view->data() == buffer.data() + 4);
  t = good;
  t.strides = flipped;
  t.byte_offset = 31 * sizeof(float);
  const auto flipped_view = view_from_dlpack<float, 3>(t);
  REQUIRE(flipped_view);
  CHECK(&(*flipped_view)(1, 3, 3) == buffer.data());
}

TEST_CASE("hostile views: crops from boxes too large or small for a finite scale", "[core][errors]") {
  // Found by fuzzing estimate_pose: a 1e308 px box padded by 1.2 overflowed to an infinite
  // region and a zero scale (an assert in debug, a broken crop in release).
  for (const double size : {1e308, 1e-320}) {
    const auto crop = CropTransformD::from_box({0, 0, size, size});
    REQUIRE_FALSE(crop);
    CHECK(contains(crop.error().message, "finite crop scale"));
  }
  CHECK_FALSE(CropTransformD::from_box({std::numeric_limits<double>::infinity(), 0, 10, 10}));
  CHECK_FALSE(CropTransformD::from_box({0, 0, 0, 10}));
  CHECK(CropTransformD::from_box({0, 0, 1e-3, 1e-3}));
}
