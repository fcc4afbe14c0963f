// Hostile input at the tensor boundary: TensorView extents and strides whose products
// overflow, null data, and DLPack tensors that lie about their device, dtype, rank, lanes,
// shape, strides or offset.
#include <catch2/catch.hpp>

#include <heatpose/core/crop.hpp>
#include <heatpose/core/dlpack.hpp>
#include <heatpose/core/tensor_view.hpp>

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
