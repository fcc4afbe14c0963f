// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/dlpack.hpp
/// A `TensorView` from a DLPack `DLTensor` (PyTorch, TensorFlow, JAX, CuPy, TVM, ...),
/// without including dlpack.h: the function is templated on the struct and reads only the
/// fields every DLPack version has (data, device.device_type, ndim, dtype.{code, bits,
/// lanes}, shape, strides, byte_offset).
///
///     #include <dlpack/dlpack.h>
///     auto view = heatpose::view_from_dlpack<float, 3>(managed->dl_tensor);
///     if (!view) { /* view.error().message says why */ }
///
/// CPU memory only (kDLCPU = 1, kDLCUDAHost = 3 and kDLCUDAManaged = 13 are host-readable
/// and accepted). NULL strides mean row-major (DLPack's rule); `byte_offset` is honoured.
/// The view does not own the tensor: keep the DLManagedTensor alive while you use it.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

#include "heatpose/core/expected.hpp"
#include "heatpose/core/half.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {

namespace detail {
// DLPack's DLDataTypeCode values (stable across versions).
constexpr int kDLInt = 0;
constexpr int kDLUInt = 1;
constexpr int kDLFloat = 2;
constexpr int kDLBfloat = 4;
// DLDeviceType values that are readable from the host.
constexpr int kDLCPU = 1;
constexpr int kDLCUDAHost = 3;
constexpr int kDLCUDAManaged = 13;

template <typename T>
struct DlpackCode;
template <>
struct DlpackCode<float> {
  static constexpr int code = kDLFloat, bits = 32;
};
template <>
struct DlpackCode<double> {
  static constexpr int code = kDLFloat, bits = 64;
};
template <>
struct DlpackCode<Float16> {
  static constexpr int code = kDLFloat, bits = 16;
};
template <>
struct DlpackCode<BFloat16> {
  static constexpr int code = kDLBfloat, bits = 16;
};
template <>
struct DlpackCode<std::uint8_t> {
  static constexpr int code = kDLUInt, bits = 8;
};
template <>
struct DlpackCode<std::int32_t> {
  static constexpr int code = kDLInt, bits = 32;
};
}  // namespace detail

/// A read-only view of a DLTensor whose element type is T (float, double, Float16,
/// BFloat16, uint8_t or int32_t) and whose ndim is Rank. Fails with a message for a device
/// that is not host memory, a rank or dtype mismatch, vector lanes, a null data pointer, a
/// byte_offset that is not a multiple of sizeof(T), non-positive extents, extents or strides
/// whose products overflow (validate_view), or a byte_offset so large that the tensor would
/// end more than PTRDIFF_MAX bytes past `data` or wrap the address space. (A byte_offset that
/// passes, like a shape that passes, is trusted to lie inside the caller's allocation.)
template <typename T, int Rank, typename DLTensorT>
Expected<TensorView<const T, Rank>> view_from_dlpack(const DLTensorT& tensor) {
  using Code = detail::DlpackCode<std::remove_cv_t<T>>;
  const int device = static_cast<int>(tensor.device.device_type);
  if (device != detail::kDLCPU && device != detail::kDLCUDAHost && device != detail::kDLCUDAManaged)
    return Error{ErrorCode::Unsupported,
                 "view_from_dlpack: device type " + std::to_string(device) + " is not host memory"};
  if (static_cast<int>(tensor.ndim) != Rank)
    return Error{ErrorCode::InvalidArgument, "view_from_dlpack: tensor has rank " + std::to_string(tensor.ndim) +
                                                 ", expected " + std::to_string(Rank)};
  if (static_cast<int>(tensor.dtype.code) != Code::code || static_cast<int>(tensor.dtype.bits) != Code::bits)
    return Error{ErrorCode::InvalidArgument,
                 "view_from_dlpack: dtype (code " + std::to_string(static_cast<int>(tensor.dtype.code)) + ", " +
                     std::to_string(static_cast<int>(tensor.dtype.bits)) + " bits) does not match the requested type"};
  if (static_cast<int>(tensor.dtype.lanes) != 1)
    return Error{ErrorCode::Unsupported, "view_from_dlpack: vector lanes are not supported"};
  if (tensor.data == nullptr) return Error{ErrorCode::InvalidArgument, "view_from_dlpack: null data pointer"};
  const auto byte_offset = static_cast<std::uint64_t>(tensor.byte_offset);
  if (byte_offset % sizeof(T) != 0)
    return Error{ErrorCode::InvalidArgument, "view_from_dlpack: byte_offset is not a multiple of the element size"};
  if (tensor.shape == nullptr) return Error{ErrorCode::InvalidArgument, "view_from_dlpack: null shape"};
  std::array<TensorIndex, static_cast<std::size_t>(Rank)> extents{};
  std::array<TensorIndex, static_cast<std::size_t>(Rank)> strides{};
  for (int d = 0; d < Rank; ++d) {
    const auto ud = static_cast<std::size_t>(d);
    extents[ud] = static_cast<TensorIndex>(tensor.shape[d]);
    if (extents[ud] <= 0)
      return Error{ErrorCode::InvalidArgument, "view_from_dlpack: extent " + std::to_string(d) + " is " +
                                                   std::to_string(extents[ud]) + " (must be > 0)"};
    if (tensor.strides != nullptr) strides[ud] = static_cast<TensorIndex>(tensor.strides[d]);
  }
  const auto* data = static_cast<const T*>(static_cast<const void*>(tensor.data));
  // Checked before any pointer arithmetic: element count and stride reach (validate_view).
  using View = TensorView<const T, Rank>;
  const View at_data = tensor.strides != nullptr ? View(data, extents, strides) : View(data, extents);
  if (Status s = validate_view(at_data, "view_from_dlpack"); !s) return s.error();
  // Bytes the elements reach above and below data + byte_offset (fit: validate_view bounds
  // the reach by PTRDIFF_MAX / sizeof(T)). data + byte_offset + [-below, above) must lie in
  // one object (at most PTRDIFF_MAX bytes) and must not wrap the address space.
  std::uint64_t above = sizeof(T), below = 0;
  for (int d = 0; d < Rank; ++d) {
    const TensorIndex st = at_data.stride(d);
    const auto far =
        static_cast<std::uint64_t>(st < 0 ? -st : st) * static_cast<std::uint64_t>(at_data.extent(d) - 1) * sizeof(T);
    (st < 0 ? below : above) += far;
  }
  const auto max_object = static_cast<std::uint64_t>(std::numeric_limits<std::ptrdiff_t>::max());
  const auto address = static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(tensor.data));
  const auto max_address = static_cast<std::uint64_t>(std::numeric_limits<std::uintptr_t>::max());
  if (above > max_object || byte_offset > max_object - above || byte_offset + above > max_address - address ||
      address + byte_offset < below)
    return Error{ErrorCode::InvalidArgument, "view_from_dlpack: byte_offset " + std::to_string(byte_offset) +
                                                 " overflows (the tensor would end more than PTRDIFF_MAX bytes "
                                                 "past data, or wrap the address space)"};
  return View(data + byte_offset / sizeof(T), at_data.extents(), at_data.strides());
}

}  // namespace heatpose
