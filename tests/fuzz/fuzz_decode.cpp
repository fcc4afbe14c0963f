// libFuzzer target for the network-output boundary: a DLPack tensor built from the bytes
// (rank, dtype, extents, strides, byte offset, any of them wrong), read by view_from_dlpack
// and decoded by decode_heatmaps under fuzzed codec and decode options. Any input must give
// an error or keypoints that keep the decoder's promises (valid => finite position on the
// map and a finite symmetric positive-definite covariance; invalid => zero covariance and
// a reason), never a crash or a sanitizer report. The bytes only ever describe tensors
// that lie inside the harness's own buffer: reading outside it would be the caller's lie.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "../support/fake_dlpack.hpp"
#include "fuzz_input.hpp"
#include "heatpose/core/dlpack.hpp"
#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/decode.hpp"

namespace {

using Tensor = heatpose_test::FakeDLTensor;

void require(bool condition) {
  if (!condition) std::abort();
}

template <typename T>
T from_float(float v);
template <>
float from_float<float>(float v) {
  return v;
}
template <>
heatpose::Float16 from_float<heatpose::Float16>(float v) {
  return heatpose::to_float16(v);
}
template <>
heatpose::BFloat16 from_float<heatpose::BFloat16>(float v) {
  return heatpose::to_bfloat16(v);
}

template <typename Scalar>
void check_keypoints(const std::vector<heatpose::DecodedKeypoint<Scalar>>& keypoints,
                     const heatpose::HeatmapCodec<Scalar>& codec) {
  for (const auto& kp : keypoints) {
    require(kp.valid == (kp.reason == heatpose::DecodeFailure::None));
    if (!kp.valid) {
      require(kp.covariance.isZero());
      continue;
    }
    require(kp.xy.allFinite() && kp.xy_hm.allFinite() && kp.covariance.allFinite());
    const double x = static_cast<double>(kp.xy_hm.x()), y = static_cast<double>(kp.xy_hm.y());
    require(x >= -0.5 && x <= codec.heatmap_width - 0.5 && y >= -0.5 && y <= codec.heatmap_height - 0.5);
    const auto& c = kp.covariance;
    require(c(0, 1) == c(1, 0) && c(0, 0) > 0 && c(1, 1) > 0 && c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0) > 0);
    require(kp.plateau_pixels >= 1);
  }
}

template <typename T, typename Scalar>
void run(heatpose_fuzz::FuzzInput& in) {
  const int rank = in.flag() ? 4 : 3;
  const int requested_rank = in.byte() < 240 ? rank : 7 - rank;  // sometimes the wrong rank
  std::int64_t shape[4];
  const int n = rank == 4 ? static_cast<int>(in.integer(1, 3)) : 1;
  const int k = static_cast<int>(in.integer(1, 5));
  const int h = static_cast<int>(in.integer(1, 40)), w = static_cast<int>(in.integer(1, 40));
  int d = 0;
  if (rank == 4) shape[d++] = n;
  shape[d++] = k;
  shape[d++] = h;
  shape[d++] = w;
  if (in.byte() == 0) shape[static_cast<int>(in.integer(0, rank - 1))] = in.flag() ? 0 : -3;  // bad extent
  // Strides: row-major (null or explicit), column-major, or fuzzed (zero, negative, padded).
  std::int64_t strides[4];
  const int stride_mode = static_cast<int>(in.integer(0, 3));
  std::int64_t running = 1;
  for (int i = rank - 1; i >= 0; --i) {
    strides[i] = running;
    running *= std::max<std::int64_t>(shape[i], 1);
  }
  if (stride_mode == 2) {
    running = 1;
    for (int i = 0; i < rank; ++i) {
      strides[i] = running;
      running *= std::max<std::int64_t>(shape[i], 1);
    }
  } else if (stride_mode == 3) {
    for (int i = 0; i < rank; ++i) strides[i] = in.integer(-2000, 2000);
  }
  // The span the strides address, from the first element: the harness allocates exactly it.
  std::int64_t lo = 0, hi = 0;
  for (int i = 0; i < rank; ++i) {
    const std::int64_t reach = (std::max<std::int64_t>(shape[i], 1) - 1) * strides[i];
    lo += std::min<std::int64_t>(0, reach);
    hi += std::max<std::int64_t>(0, reach);
  }
  if (hi - lo > (1 << 20)) return;  // keep each case small
  std::vector<T> buffer(static_cast<std::size_t>(hi - lo + 1));
  // Contents: raw bytes, quantised values (ties and plateaus), or Gaussians (the DARK path).
  const int fill = static_cast<int>(in.integer(0, 2));
  if (fill == 0) {
    for (auto& v : buffer) {
      std::uint8_t raw[sizeof(T)];
      for (auto& b : raw) b = in.byte();
      std::memcpy(&v, raw, sizeof(T));
    }
  } else {
    const double cx = in.in_range(-3, w + 2), cy = in.in_range(-3, h + 2), sigma = in.in_range(0.3, 6);
    const double gain = in.in_range(0.05, 8), levels = static_cast<double>(in.integer(2, 255));
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      // The element's (x, y) if the layout were row-major [.., h, w]; close enough to place
      // a peak whatever the strides are.
      const double x = static_cast<double>(i % static_cast<std::size_t>(w));
      const double y = static_cast<double>((i / static_cast<std::size_t>(w)) % static_cast<std::size_t>(h));
      double v = std::min(1.0, gain * std::exp(-((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sigma * sigma)));
      if (fill == 1) v = std::round(v * levels) / levels;
      buffer[i] = from_float<T>(static_cast<float>(v));
    }
    for (int corrupt = static_cast<int>(in.integer(0, 3)); corrupt > 0; --corrupt) {
      const std::size_t at = static_cast<std::size_t>(in.integer(0, static_cast<long long>(buffer.size()) - 1));
      buffer[at] = from_float<T>(static_cast<float>(in.option(-1, 2)));
    }
  }

  Tensor tensor{};
  tensor.data = buffer.data();
  tensor.device = {in.byte() < 250 ? 1 : 2, 0};
  tensor.ndim = rank;
  tensor.dtype = {static_cast<std::uint8_t>(heatpose::detail::DlpackCode<T>::code),
                  static_cast<std::uint8_t>(heatpose::detail::DlpackCode<T>::bits), 1};
  if (in.byte() == 0) tensor.dtype.bits = 8;
  if (in.byte() == 0) tensor.dtype.lanes = 2;
  tensor.shape = in.byte() == 0 ? nullptr : shape;
  tensor.strides = stride_mode == 0 ? nullptr : strides;
  tensor.byte_offset = static_cast<std::uint64_t>(-lo) * sizeof(T);

  heatpose::HeatmapCodec<Scalar> codec;
  codec.heatmap_width = in.byte() < 230 ? w : static_cast<int>(in.integer(-1, 50));
  codec.heatmap_height = in.byte() < 230 ? h : static_cast<int>(in.integer(-1, 50));
  codec.input_width = static_cast<int>(in.integer(0, 512));
  codec.input_height = static_cast<int>(in.integer(0, 512));
  codec.sigma = static_cast<Scalar>(in.option(0.3, 6));
  codec.truncation = static_cast<Scalar>(in.option(0.5, 5));
  codec.alignment = in.flag() ? heatpose::Alignment::Corner : heatpose::Alignment::PixelArea;
  heatpose::DecodeOptions<Scalar> options;
  options.refinement = static_cast<heatpose::Refinement>(in.integer(0, 4));
  options.min_score = static_cast<Scalar>(in.flag() ? in.option(0, 0.5) : 0.0);
  options.negative_tolerance = static_cast<Scalar>(in.flag() ? in.option(0, 0.5) : 0.0);
  options.reject_border_peaks = in.flag();
  if (in.flag()) options.dark_sigma = static_cast<Scalar>(in.option(0.3, 6));
  if (in.flag()) options.dark_truncation = static_cast<Scalar>(in.option(0.5, 4));
  if (in.flag()) options.soft_argmax_radius = static_cast<int>(in.integer(-5, 1 << 30));
  if (in.flag()) options.min_variance = static_cast<Scalar>(in.option(1e-3, 1));

  if (requested_rank == 3) {
    const auto view = heatpose::view_from_dlpack<T, 3>(tensor);
    if (!view) return;
    require(rank == 3);
    const auto keypoints = heatpose::decode_heatmaps(codec, *view, options);
    if (keypoints) {
      require(static_cast<int>(keypoints->size()) == k);
      check_keypoints(*keypoints, codec);
    }
    std::vector<heatpose::DecodedKeypoint<Scalar>> storage(static_cast<std::size_t>(k));
    require(!heatpose::decode_heatmaps(codec, *view, options, nullptr));
    require(static_cast<bool>(heatpose::decode_heatmaps(codec, *view, options, storage.data())) ==
            static_cast<bool>(keypoints));
  } else {
    const auto view = heatpose::view_from_dlpack<T, 4>(tensor);
    if (!view) return;
    require(rank == 4);
    const auto keypoints = heatpose::decode_heatmaps(codec, *view, options);
    if (keypoints) {
      require(static_cast<int>(keypoints->size()) == n * k);
      check_keypoints(*keypoints, codec);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  heatpose_fuzz::FuzzInput in(data, size);
  switch (in.integer(0, 5)) {
    case 0: run<float, double>(in); break;
    case 1: run<float, float>(in); break;
    case 2: run<heatpose::Float16, double>(in); break;
    case 3: run<heatpose::Float16, float>(in); break;
    case 4: run<heatpose::BFloat16, double>(in); break;
    default: run<heatpose::BFloat16, float>(in); break;
  }
  return 0;
}
