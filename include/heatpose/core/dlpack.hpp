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
/// byte_offset that is not a multiple of sizeof(T), or non-positive extents.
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
  std::size_t running = 1;  // unsigned: absurd shapes wrap, and the check below rejects them
  for (int d = Rank - 1; d >= 0; --d) {
    const auto ud = static_cast<std::size_t>(d);
    extents[ud] = static_cast<TensorIndex>(tensor.shape[d]);
    if (extents[ud] <= 0)
      return Error{ErrorCode::InvalidArgument, "view_from_dlpack: extent " + std::to_string(d) + " is " +
                                                   std::to_string(extents[ud]) + " (must be > 0)"};
    strides[ud] = tensor.strides != nullptr ? static_cast<TensorIndex>(tensor.strides[d]) : static_cast<TensorIndex>(running);
    running *= static_cast<std::size_t>(extents[ud]);
  }
  const auto* base = static_cast<const unsigned char*>(static_cast<const void*>(tensor.data)) + byte_offset;
  const TensorView<const T, Rank> view(reinterpret_cast<const T*>(base), extents, strides);
  if (Status s = validate_view(view, "view_from_dlpack"); !s) return s.error();  // count and stride overflow
  return view;
}

}  // namespace heatpose
