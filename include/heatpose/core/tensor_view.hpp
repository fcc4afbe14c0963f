// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/tensor_view.hpp
/// `TensorView<T, Rank>`: how a network's output buffer reaches heatpose.
///
/// A view is a pointer, `Rank` extents and `Rank` strides counted in **elements** (not
/// bytes), the DLPack / mdspan `layout_stride` / LibTorch convention:
///
///     element(i0, ..., iR-1) = data[i0 * stride(0) + ... + iR-1 * stride(R-1)]
///
/// **The view never owns memory.** It is two small arrays and a pointer; copying it copies
/// no data. The buffer must outlive every use of the view (and of views made from it), and
/// must not be reallocated meanwhile: a view into an ONNX Runtime `Ort::Value` or a
/// `torch::Tensor` is valid only while that tensor is alive. `T` may be const (read-only
/// view); a `TensorView<T>` converts to a `TensorView<const T>`.
///
/// Heatmaps are `[K, H, W]` or `[N, K, H, W]`; NCHW, NHWC and padded rows are all just
/// strides (see the factories at the end). Element access is bounds-checked through
/// HEATPOSE_ASSERT (debug builds). Functions that take a view check it with
/// `validate_view()` and return an error, not a crash, for a null pointer, an empty or
/// negative extent, or extents and strides whose products overflow. Nothing here overflows
/// on hostile extents: a row-major view whose extents' product overflows gets zero strides
/// and size() 0, and validate_view() rejects it.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>

#include "heatpose/config.hpp"
#include "heatpose/core/expected.hpp"
#include "heatpose/core/half.hpp"

namespace heatpose {

/// Element counts and strides: signed, like Eigen::Index and DLPack's int64_t.
using TensorIndex = std::ptrdiff_t;

namespace detail {
/// out = a * b; false (out unspecified) when the product overflows TensorIndex.
inline bool checked_index_mul(TensorIndex a, TensorIndex b, TensorIndex& out) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  return !__builtin_mul_overflow(a, b, &out);
#else
  constexpr TensorIndex hi = std::numeric_limits<TensorIndex>::max(), lo = std::numeric_limits<TensorIndex>::min();
  if (a > 0 ? (b > 0 ? a > hi / b : b < lo / a) : (b > 0 ? a < lo / b : (a != 0 && b < hi / a))) return false;
  out = a * b;
  return true;
#endif
}
}  // namespace detail

template <typename T, int Rank>
class TensorView {
  static_assert(Rank >= 1, "TensorView: Rank must be at least 1");

 public:
  using element_type = T;
  using value_type = std::remove_cv_t<T>;
  using Extents = std::array<TensorIndex, static_cast<std::size_t>(Rank)>;
  static constexpr int rank = Rank;

  /// An empty view (null data, zero extents); validate_view() rejects it.
  TensorView() noexcept : data_(nullptr), extents_{}, strides_{} {}

  /// Row-major (C-contiguous) view: the last index varies fastest. If the extents' product
  /// overflows TensorIndex, the strides are all zero and validate_view() rejects the view.
  TensorView(T* data, const Extents& extents) noexcept : data_(data), extents_(extents), strides_{} {
    Extents strides{};
    TensorIndex stride = 1;
    for (int d = Rank - 1; d >= 0; --d) {
      strides[idx(d)] = stride;
      if (!detail::checked_index_mul(stride, extents_[idx(d)], stride)) return;
    }
    strides_ = strides;
  }

  /// Arbitrary strides, in elements (may be zero for broadcasting or negative for flips).
  TensorView(T* data, const Extents& extents, const Extents& strides) noexcept
      : data_(data), extents_(extents), strides_(strides) {}

  /// TensorView<T> -> TensorView<const T>.
  template <typename U, typename = std::enable_if_t<std::is_same<const U, T>::value && !std::is_same<U, T>::value>>
  TensorView(const TensorView<U, Rank>& other) noexcept  // NOLINT: implicit by design
      : data_(other.data()), extents_(other.extents()), strides_(other.strides()) {}

  T* data() const noexcept { return data_; }
  const Extents& extents() const noexcept { return extents_; }
  const Extents& strides() const noexcept { return strides_; }
  TensorIndex extent(int d) const {
    HEATPOSE_ASSERT(d >= 0 && d < Rank, "TensorView::extent: dimension out of range");
    return extents_[idx(d)];
  }
  TensorIndex stride(int d) const {
    HEATPOSE_ASSERT(d >= 0 && d < Rank, "TensorView::stride: dimension out of range");
    return strides_[idx(d)];
  }
  /// Number of elements (product of extents); 0 if any extent is <= 0 or if the product
  /// overflows TensorIndex (validate_view() rejects both).
  TensorIndex size() const noexcept {
    TensorIndex n = 1;
    for (int d = 0; d < Rank; ++d)
      if (extents_[idx(d)] <= 0 || !detail::checked_index_mul(n, extents_[idx(d)], n)) return 0;
    return n;
  }
  bool empty() const noexcept { return size() == 0; }

  /// True when the strides are row-major with no gaps (false if the extents' product overflows).
  bool is_contiguous() const noexcept {
    TensorIndex expected = 1;
    for (int d = Rank - 1; d >= 0; --d) {
      if (extents_[idx(d)] != 1 && strides_[idx(d)] != expected) return false;
      if (!detail::checked_index_mul(expected, extents_[idx(d)], expected)) return false;
    }
    return true;
  }

  /// Element access; indices are bounds-checked in debug builds.
  template <typename... Indices>
  T& operator()(Indices... indices) const {
    static_assert(sizeof...(Indices) == static_cast<std::size_t>(Rank), "TensorView: wrong number of indices");
    const std::array<TensorIndex, static_cast<std::size_t>(Rank)> i{static_cast<TensorIndex>(indices)...};
    TensorIndex offset = 0;
    for (int d = 0; d < Rank; ++d) {
      HEATPOSE_ASSERT(i[idx(d)] >= 0 && i[idx(d)] < extents_[idx(d)], "TensorView: index out of bounds");
      offset += i[idx(d)] * strides_[idx(d)];
    }
    return data_[offset];
  }

  /// The view with the leading index fixed: [N, K, H, W] -> [K, H, W] -> [H, W].
  template <int R = Rank, typename = std::enable_if_t<(R > 1)>>
  TensorView<T, Rank - 1> operator[](TensorIndex i) const {
    HEATPOSE_ASSERT(i >= 0 && i < extents_[0], "TensorView::operator[]: index out of bounds");
    std::array<TensorIndex, static_cast<std::size_t>(Rank - 1)> e{};
    std::array<TensorIndex, static_cast<std::size_t>(Rank - 1)> s{};
    for (int d = 1; d < Rank; ++d) {
      e[idx(d - 1)] = extents_[idx(d)];
      s[idx(d - 1)] = strides_[idx(d)];
    }
    return TensorView<T, Rank - 1>(data_ + i * strides_[0], e, s);
  }
  template <int R = Rank, typename = std::enable_if_t<(R > 1)>>
  TensorView<T, Rank - 1> subview(TensorIndex i) const {
    return (*this)[i];
  }

 private:
  static constexpr std::size_t idx(int d) noexcept { return static_cast<std::size_t>(d); }

  T* data_;
  Extents extents_;
  Extents strides_;
};

/// Checks that a view can be read: non-null data and every extent > 0. `what` names the
/// argument in the error message ("heatmaps").
template <typename T, int Rank>
Status validate_view(const TensorView<T, Rank>& view, const char* what = "tensor") {
  if (view.data() == nullptr) return Status(ErrorCode::InvalidArgument, std::string(what) + ": null data pointer");
  for (int d = 0; d < Rank; ++d) {
    if (view.extent(d) <= 0)
      return Status(ErrorCode::InvalidArgument, std::string(what) + ": extent " + std::to_string(d) + " is " +
                                                    std::to_string(view.extent(d)) + " (must be > 0)");
  }
  // The element count and the farthest element offset, sum_d |stride_d| (extent_d - 1), must
  // fit in TensorIndex (and in bytes): otherwise indexing wraps and reads outside the buffer.
  const TensorIndex limit = std::numeric_limits<TensorIndex>::max() / static_cast<TensorIndex>(sizeof(T));
  TensorIndex count = 1, reach = 0;
  for (int d = 0; d < Rank; ++d) {
    const TensorIndex e = view.extent(d), st = view.stride(d);
    if (count > limit / e) {
      std::string shape;
      for (int k = 0; k < Rank; ++k) shape += (k == 0 ? "" : " x ") + std::to_string(view.extent(k));
      return Status(ErrorCode::InvalidArgument, std::string(what) + ": the extents' product overflows (" + shape +
                                                    " elements of " + std::to_string(sizeof(T)) + " bytes)");
    }
    count *= e;
    if (st == std::numeric_limits<TensorIndex>::min())
      return Status(ErrorCode::InvalidArgument, std::string(what) + ": stride " + std::to_string(d) + " overflows");
    const TensorIndex a = st < 0 ? -st : st;
    if (a != 0 && (e - 1) > (limit - reach) / a)
      return Status(ErrorCode::InvalidArgument, std::string(what) + ": strides x extents overflow (stride " +
                                                    std::to_string(d) + " = " + std::to_string(st) + ")");
    reach += a * (e - 1);
  }
  return Status::ok();
}

/// validate_view() plus required extents; a negative entry in `required` means "any".
template <typename T, int Rank>
Status validate_view(const TensorView<T, Rank>& view,
                     const std::array<TensorIndex, static_cast<std::size_t>(Rank)>& required,
                     const char* what = "tensor") {
  Status status = validate_view(view, what);
  if (!status) return status;
  for (int d = 0; d < Rank; ++d) {
    const TensorIndex want = required[static_cast<std::size_t>(d)];
    if (want >= 0 && view.extent(d) != want)
      return Status(ErrorCode::InvalidArgument, std::string(what) + ": extent " + std::to_string(d) + " is " +
                                                    std::to_string(view.extent(d)) + ", expected " +
                                                    std::to_string(want));
  }
  return Status::ok();
}

/// [N, C, H, W] over a contiguous NCHW buffer.
template <typename T>
TensorView<T, 4> nchw_view(T* data, TensorIndex n, TensorIndex c, TensorIndex h, TensorIndex w) {
  return TensorView<T, 4>(data, {n, c, h, w});
}
/// [N, C, H, W] (logical order) over a contiguous NHWC buffer (channels last). Extents whose
/// product overflows give zero strides, which validate_view() rejects (as the row-major constructor).
template <typename T>
TensorView<T, 4> nhwc_view(T* data, TensorIndex n, TensorIndex h, TensorIndex w, TensorIndex c) {
  TensorIndex wc = 0, hwc = 0;
  if (!detail::checked_index_mul(w, c, wc) || !detail::checked_index_mul(h, wc, hwc))
    return TensorView<T, 4>(data, {n, c, h, w}, {});
  return TensorView<T, 4>(data, {n, c, h, w}, {hwc, 1, wc, c});
}
/// [C, H, W] over a contiguous CHW buffer.
template <typename T>
TensorView<T, 3> chw_view(T* data, TensorIndex c, TensorIndex h, TensorIndex w) {
  return TensorView<T, 3>(data, {c, h, w});
}
/// [C, H, W] (logical order) over a contiguous HWC buffer (overflow: as nhwc_view).
template <typename T>
TensorView<T, 3> hwc_view(T* data, TensorIndex h, TensorIndex w, TensorIndex c) {
  TensorIndex wc = 0;
  if (!detail::checked_index_mul(w, c, wc)) return TensorView<T, 3>(data, {c, h, w}, {});
  return TensorView<T, 3>(data, {c, h, w}, {1, wc, c});
}

/// A read-only view of 16-bit words as IEEE binary16 / bfloat16 elements.
template <int Rank>
TensorView<const Float16, Rank> float16_view(const std::uint16_t* data,
                                             const std::array<TensorIndex, static_cast<std::size_t>(Rank)>& extents,
                                             const std::array<TensorIndex, static_cast<std::size_t>(Rank)>& strides) {
  return TensorView<const Float16, Rank>(reinterpret_cast<const Float16*>(data), extents, strides);
}
template <int Rank>
TensorView<const BFloat16, Rank> bfloat16_view(const std::uint16_t* data,
                                               const std::array<TensorIndex, static_cast<std::size_t>(Rank)>& extents,
                                               const std::array<TensorIndex, static_cast<std::size_t>(Rank)>& strides) {
  return TensorView<const BFloat16, Rank>(reinterpret_cast<const BFloat16*>(data), extents, strides);
}

}  // namespace heatpose
