// heatpose Python bindings: the heatmap codec, target rendering and decoding.
#include "common.hpp"
#include "options.hpp"

#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/grid.hpp"
#include "heatpose/heatmap/loss.hpp"
#include "heatpose/heatmap/render.hpp"
#include "heatpose/pipeline/parallel.hpp"

#include <optional>
#include <string>

namespace heatpose_python {

namespace {

using Codec = hp::HeatmapCodec<double>;

const std::array<Choice<hp::Alignment>, 2> kAlignments = {
    {{hp::Alignment::PixelArea, "pixel_area"}, {hp::Alignment::Corner, "corner"}}};

const std::array<Choice<hp::Refinement>, 5> kRefinements = {{{hp::Refinement::Dark, "dark"},
                                                             {hp::Refinement::Argmax, "argmax"},
                                                             {hp::Refinement::QuarterOffset, "quarter_offset"},
                                                             {hp::Refinement::SoftArgmax, "soft_argmax"},
                                                             {hp::Refinement::GaussianFit, "gaussian_fit"}}};

/// Decoded keypoints as arrays with the maps' leading shape L = (K,) or (N, K).
struct DecodedArrays {
  py::array_t<double> xy, xy_hm, covariance, score;
  py::array_t<bool> valid, on_border;
  py::array_t<std::int8_t> reason;
  py::array_t<std::int32_t> peak_hm, plateau_pixels;
};

DecodedArrays to_arrays(const std::vector<hp::DecodedKeypointD>& kps, const std::vector<py::ssize_t>& lead) {
  auto shape = [&](std::initializer_list<py::ssize_t> tail) {
    std::vector<py::ssize_t> s = lead;
    s.insert(s.end(), tail);
    return s;
  };
  DecodedArrays out{
      py::array_t<double>(shape({2})),     py::array_t<double>(shape({2})),       py::array_t<double>(shape({2, 2})),
      py::array_t<double>(shape({})),      py::array_t<bool>(shape({})),          py::array_t<bool>(shape({})),
      py::array_t<std::int8_t>(shape({})), py::array_t<std::int32_t>(shape({2})), py::array_t<std::int32_t>(shape({}))};
  double* xy = out.xy.mutable_data();
  double* xy_hm = out.xy_hm.mutable_data();
  double* cov = out.covariance.mutable_data();
  double* score = out.score.mutable_data();
  bool* valid = out.valid.mutable_data();
  bool* border = out.on_border.mutable_data();
  std::int8_t* reason = out.reason.mutable_data();
  std::int32_t* peak = out.peak_hm.mutable_data();
  std::int32_t* plateau = out.plateau_pixels.mutable_data();
  for (std::size_t i = 0; i < kps.size(); ++i) {
    const hp::DecodedKeypointD& k = kps[i];
    xy[2 * i] = k.xy.x();
    xy[2 * i + 1] = k.xy.y();
    xy_hm[2 * i] = k.xy_hm.x();
    xy_hm[2 * i + 1] = k.xy_hm.y();
    cov[4 * i] = k.covariance(0, 0);
    cov[4 * i + 1] = k.covariance(0, 1);
    cov[4 * i + 2] = k.covariance(1, 0);
    cov[4 * i + 3] = k.covariance(1, 1);
    score[i] = k.score;
    valid[i] = k.valid;
    border[i] = k.on_border;
    reason[i] = static_cast<std::int8_t>(k.reason);
    peak[2 * i] = k.peak_hm.x();
    peak[2 * i + 1] = k.peak_hm.y();
    plateau[i] = k.plateau_pixels;
  }
  return out;
}

using DecodeOptions = hp::DecodeOptions<double>;
/// The float32 target array of render_heatmaps: `out` checked (dtype, shape, whole-element
/// strides, writeable), or a new one; its strides in elements.
py::array_t<float> target_array(const py::object& out, const std::vector<py::ssize_t>& shape,
                                std::vector<hp::TensorIndex>& strides) {
  py::array_t<float> target;
  if (out.is_none()) {
    target = py::array_t<float>(shape);
  } else {
    if (!py::isinstance<py::array>(out) || py::reinterpret_borrow<py::array>(out).dtype().itemsize() != 4 ||
        py::reinterpret_borrow<py::array>(out).dtype().kind() != 'f')
      raise_type_error("render_heatmaps: out must be a float32 array");
    target = py::reinterpret_borrow<py::array_t<float>>(out);
    if (!target.writeable()) raise_value_error("render_heatmaps: out is read-only");
    if (target.ndim() != static_cast<py::ssize_t>(shape.size()) ||
        !std::equal(shape.begin(), shape.end(), target.shape()))
      raise_value_error("render_heatmaps: out must have shape " + std::string(py::str(py::tuple(py::cast(shape)))));
    for (py::ssize_t d = 0; d < target.ndim(); ++d)
      if (target.strides(d) % 4 != 0)
        raise_value_error("render_heatmaps: out's strides must be whole float32 elements");
  }
  for (py::ssize_t d = 0; d < target.ndim(); ++d)
    strides.push_back(static_cast<hp::TensorIndex>(target.strides(d) / 4));
  return target;
}

/// `options` (None: `fallback`, the codec's own) with `fields` applied.
template <typename T>
T options_or(const py::object& options, const py::dict& fields, const T& fallback, const char* who) {
  return options_of<T>(options.is_none() ? py::cast(fallback) : options, fields, who);
}

/// render_heatmaps(codec, keypoints (K, 2) | (N, K, 2), out, options, **fields) -> (maps, visibility).
py::tuple render(const Codec& codec, const ArrayLike& keypoints, const OptionalArray& out,
                 const OptionalOf<hp::HeatmapTargetOptions>& options, const py::kwargs& fields) {
  const auto o = options_or<hp::HeatmapTargetOptions>(options, fields, codec.target, "render_heatmaps");
  const auto kp = as_contiguous<double>(keypoints, "keypoints");
  if (kp.ndim() < 2 || kp.ndim() > 3 || kp.shape(kp.ndim() - 1) != 2)
    raise_value_error("render_heatmaps: keypoints must be (K, 2) or (N, K, 2) crop px");
  const bool batch = kp.ndim() == 3;
  const py::ssize_t n = batch ? kp.shape(0) : 1, k = kp.shape(batch ? 1 : 0);
  std::vector<py::ssize_t> shape = {k, codec.heatmap_height, codec.heatmap_width};
  if (batch) shape.insert(shape.begin(), n);
  std::vector<hp::TensorIndex> s;
  py::array_t<float> target = target_array(out, shape, s);
  float* data = target.mutable_data();
  const Eigen::Map<const Matrix2X<double>> columns(kp.data(), 2, n * k);
  std::vector<hp::RenderedKeypoint<double>> results(static_cast<std::size_t>(n * k));
  check(without_gil([&] {
    const hp::TensorIndex h = codec.heatmap_height, w = codec.heatmap_width;
    if (batch)
      return hp::render_heatmaps(codec.grid(), columns,
                                 hp::TensorView<float, 4>(data, {n, k, h, w}, {s[0], s[1], s[2], s[3]}), o,
                                 results.data());
    return hp::render_heatmaps(codec.grid(), columns, hp::TensorView<float, 3>(data, {k, h, w}, {s[0], s[1], s[2]}), o,
                               results.data());
  }));
  py::array_t<double> visibility(std::vector<py::ssize_t>(shape.begin(), shape.end() - 2));
  for (std::size_t i = 0; i < results.size(); ++i) visibility.mutable_data()[i] = results[i].visibility;
  return py::make_tuple(target, visibility);
}

/// heatpose.DecoderMismatchWarning, created by bind_heatmap (kept for the module's lifetime).
PyObject* g_decoder_mismatch_warning = nullptr;

/// What decoder_mismatch says of reading `codec`'s maps with `refinement`, naming both
/// refinements; empty when matched.
std::string mismatch_message(const Codec& codec, hp::Refinement refinement) {
  const hp::DecoderMismatch m = hp::decoder_mismatch(codec, refinement);
  if (m == hp::DecoderMismatch::None) return {};
  return std::string("refinement '") + choice_name(kRefinements, refinement) + "' on this codec (it records '" +
         choice_name(kRefinements, codec.decoding.refinement) + "'" +
         (codec.target.peak_on_pixel ? ", peak-on-pixel targets" : ", sub-pixel targets") + "): " + hp::to_string(m);
}

/// decode_heatmaps(codec, heatmaps (K, H, W) | (N, K, H, W), options, threads, **fields).
DecodedArrays decode(const Codec& codec, const ArrayLike& heatmaps, const OptionalOf<DecodeOptions>& options,
                     int threads, const py::kwargs& fields) {
  const auto o = options_or<DecodeOptions>(options, fields, codec.decoding, "decode_heatmaps");
  const MapArray maps = as_maps(heatmaps, "decode_heatmaps: heatmaps", 3, 4);
  if (const std::string why = mismatch_message(codec, o.refinement); !why.empty())
    if (PyErr_WarnEx(g_decoder_mismatch_warning, ("decode_heatmaps: " + why).c_str(), 1) != 0)
      throw py::error_already_set();  // warnings turned into errors
  const std::vector<py::ssize_t> lead(maps.shape.begin(), maps.shape.end() - 2);
  std::size_t count = 1;
  for (const py::ssize_t e : lead) count *= static_cast<std::size_t>(e);
  std::vector<hp::DecodedKeypointD> kps(count);
  check(without_gil([&] {
    if (maps.shape.size() == 4)
      return with_view<4>(maps, [&](const auto& v) {
        return hp::decode_heatmaps(codec.grid(), v, o, kps.data(), hp::ParallelOptions{threads});
      });
    return with_view<3>(maps, [&](const auto& v) { return hp::decode_heatmaps(codec.grid(), v, o, kps.data()); });
  }));
  return to_arrays(kps, lead);
}

void bind_decode_options(py::module_& m) {
  OptionsClass<DecodeOptions>(m, "DecodeOptions", "How decode_heatmaps reads maps (C++ DecodeOptions).")
      .choice("refinement", &DecodeOptions::refinement, kRefinements,
              "'dark' (default: Gaussian modulation + Newton step), 'argmax', 'quarter_offset', 'soft_argmax',\n"
              "'gaussian_fit' (weighted least-squares Gaussian on the log map: unbiased on blobs cut by a silhouette)")
      .field("min_score", &DecodeOptions::min_score, "the peak must be strictly above this to be valid")
      .field("negative_tolerance", &DecodeOptions::negative_tolerance,
             "an entry below -negative_tolerance * max(peak, 0) makes the map invalid (0.3: MSE heads decode;\n"
             "0 rejects any negative entry, inf accepts all)")
      .field("reject_border_peaks", &DecodeOptions::reject_border_peaks,
             "True: a peak on the outermost row/column is invalid (False: decoded, flagged on_border)")
      .field("dark_sigma", &DecodeOptions::dark_sigma,
             "std of DARK's modulation blur, heatmap px (<= 0: the codec's sigma)")
      .field("dark_truncation", &DecodeOptions::dark_truncation,
             "the blur kernel reaches this many blur sigmas (capped at 32 px)")
      .field("soft_argmax_radius", &DecodeOptions::soft_argmax_radius,
             "half-width of the soft_argmax window, heatmap px (<= 0: ceil(truncation * sigma))")
      .field("min_variance", &DecodeOptions::min_variance, "floor of the covariance eigenvalues, heatmap px^2")
      .finish([](const DecodeOptions& o) { return o.validate("DecodeOptions"); });
  OptionsClass<hp::HeatmapTargetOptions>(m, "HeatmapTargetOptions", "How render_heatmaps draws targets.")
      .field("peak_on_pixel", &hp::HeatmapTargetOptions::peak_on_pixel,
             "centre each Gaussian on the nearest pixel (value exactly 1 there), CenterNet style")
      .finish([](const hp::HeatmapTargetOptions&) { return hp::Status(); });
}

/// HeatmapCodec: the grid's fields, how targets are drawn and how maps are read.
void bind_codec(py::module_& m) {
  OptionsClass<Codec> codec(
      m, "HeatmapCodec",
      "A network's heatmap convention (C++ HeatmapCodec), one object for both directions as mmpose's codecs:\n"
      "the grid (crop px <-> heatmap px, the target Gaussian's sigma in heatmap px; alignment 'pixel_area':\n"
      "x_crop = s (x_hm + 0.5) - 0.5 with s = input / heatmap, 'corner' (UDP): x_crop = s x_hm with\n"
      "s = (input - 1) / (heatmap - 1)), `target` (how render_heatmaps draws) and `decoding` (how\n"
      "decode_heatmaps reads: the refinement matched to the targets).");
  codec.field("input_width", &Codec::input_width, "crop (network input) width, px")
      .field("input_height", &Codec::input_height, "crop height, px")
      .field("heatmap_width", &Codec::heatmap_width, "heatmap width, px")
      .field("heatmap_height", &Codec::heatmap_height, "heatmap height, px")
      .field("sigma", &Codec::sigma, "the targets' Gaussian standard deviation, heatmap px")
      .choice("alignment", &Codec::alignment, kAlignments, "'pixel_area' (default) or 'corner' (UDP)")
      .field("truncation", &Codec::truncation, "targets are drawn within truncation * sigma")
      .field("target", &Codec::target, "HeatmapTargetOptions: how render_heatmaps draws targets")
      .field("decoding", &Codec::decoding, "DecodeOptions: how decode_heatmaps reads maps");
  codec.cls()
      .def(
          "crop_to_heatmap",
          [](const Codec& c, const py::handle& xy) {
            return map_rows2(xy, "xy", [&](const Eigen::Vector2d& p) { return c.crop_to_heatmap(p); });
          },
          py::arg("xy"), "(K, 2) crop px -> heatmap px")
      .def(
          "heatmap_to_crop",
          [](const Codec& c, const py::handle& xy) {
            return map_rows2(xy, "xy", [&](const Eigen::Vector2d& p) { return c.heatmap_to_crop(p); });
          },
          py::arg("xy"), "(K, 2) heatmap px -> crop px");
  codec.finish([](const Codec& c) { return c.validate(); });
}

py::object decoded_state(const DecodedArrays& d) {
  return py::make_tuple(kStateVersion, d.xy, d.xy_hm, d.covariance, d.score, d.valid, d.on_border, d.reason, d.peak_hm,
                        d.plateau_pixels);
}

DecodedArrays decoded_from_state(const py::object& state) {
  const char* type = "DecodedKeypoints";
  const py::tuple f = state_fields(state, type, 9);
  const py::array score = py::array::ensure(f[3]);
  if (!score || score.ndim() < 1 || score.ndim() > 2) raise_bad_state(type, "score must be a (K,) or (N, K) array");
  const std::vector<py::ssize_t> lead(score.shape(), score.shape() + score.ndim());
  auto with = [&](std::initializer_list<py::ssize_t> tail) {
    std::vector<py::ssize_t> s = lead;
    s.insert(s.end(), tail);
    return s;
  };
  DecodedArrays d;
  d.xy = state_array<double>(f, 0, type, "xy", with({2}));
  d.xy_hm = state_array<double>(f, 1, type, "xy_hm", with({2}));
  d.covariance = state_array<double>(f, 2, type, "covariance", with({2, 2}));
  d.score = state_array<double>(f, 3, type, "score", with({}));
  d.valid = state_array<bool>(f, 4, type, "valid", with({}));
  d.on_border = state_array<bool>(f, 5, type, "on_border", with({}));
  d.reason = state_array<std::int8_t>(f, 6, type, "reason", with({}));
  d.peak_hm = state_array<std::int32_t>(f, 7, type, "peak_hm", with({2}));
  d.plateau_pixels = state_array<std::int32_t>(f, 8, type, "plateau_pixels", with({}));
  return d;
}

}  // namespace

py::object decoded_keypoints(const std::vector<hp::DecodedKeypoint<double>>& keypoints) {
  return py::cast(to_arrays(keypoints, {static_cast<py::ssize_t>(keypoints.size())}));
}

void bind_heatmap(py::module_& m) {
  m.def(
      "focal_heatmap_loss",
      [](const py::handle& pred, const py::handle& target, double alpha, double beta, double clamp) {
        const auto p = as_contiguous<float>(pred, "pred");
        const auto t = as_contiguous<float>(target, "target");
        if (p.ndim() != t.ndim()) raise_value_error("focal_heatmap_loss: pred and target must have the same shape");
        for (py::ssize_t d = 0; d < p.ndim(); ++d)
          if (p.shape(d) != t.shape(d))
            raise_value_error("focal_heatmap_loss: pred and target must have the same shape");
        const hp::TensorView<const float, 1> pv(p.data(), {static_cast<hp::TensorIndex>(p.size())});
        const hp::TensorView<const float, 1> tv(t.data(), {static_cast<hp::TensorIndex>(t.size())});
        return unwrap(without_gil([&] { return hp::focal_heatmap_loss(pv, tv, alpha, beta, clamp); }));
      },
      py::arg("pred"), py::arg("target"), py::arg("alpha") = 2.0, py::arg("beta") = 4.0, py::arg("clamp") = 1e-4,
      "CenterNet's penalty-reduced focal loss, which the HeatNet paper trains with (heatmap/loss.hpp):\n"
      "L = -1/N [sum_{y=1} (1-p)^alpha log p + sum_{y<1} (1-y)^beta p^alpha log(1-p)], N = #(y == 1)\n"
      "(the negative sum alone when N == 0); p clamped to [clamp, 1 - clamp]. Any shape, float32.");
  bind_decode_options(m);
  bind_codec(m);
  g_decoder_mismatch_warning = PyErr_NewExceptionWithDoc(
      "heatpose.DecoderMismatchWarning",
      "decode_heatmaps was asked for a refinement that is not the one matched to the codec's\n"
      "targets (heatpose.decoder_mismatch says why).",
      PyExc_UserWarning, nullptr);
  if (g_decoder_mismatch_warning == nullptr) throw py::error_already_set();
  m.attr("DecoderMismatchWarning") = py::handle(g_decoder_mismatch_warning);  // the module holds a reference too
  m.def(
      "decoder_mismatch",
      [](const Codec& codec, const std::string& refinement) -> std::optional<std::string> {
        const std::string why =
            mismatch_message(codec, choice_value(kRefinements, refinement, "decoder_mismatch", "refinement"));
        if (why.empty()) return std::nullopt;
        return why;
      },
      py::arg("codec"), py::arg("refinement"),
      "None when `refinement` is the decoder matched to the codec's targets, else why not: a sub-pixel\n"
      "refinement on peak-on-pixel targets, argmax on sub-pixel Gaussian targets, or a refinement other than\n"
      "the one the codec records (codec.decoding.refinement). decode_heatmaps warns\n"
      "(DecoderMismatchWarning) with the same message.");

  py::class_<DecodedArrays>(m, "DecodedKeypoints", "decode_heatmaps' result: arrays with the maps' leading shape.")
      .def_readonly("xy", &DecodedArrays::xy)
      .def_readonly("xy_hm", &DecodedArrays::xy_hm)
      .def_readonly("covariance", &DecodedArrays::covariance)
      .def_readonly("score", &DecodedArrays::score)
      .def_readonly("valid", &DecodedArrays::valid)
      .def_readonly("on_border", &DecodedArrays::on_border)
      .def_readonly("reason", &DecodedArrays::reason)
      .def_readonly("peak_hm", &DecodedArrays::peak_hm)
      .def_readonly("plateau_pixels", &DecodedArrays::plateau_pixels)
      .def(py::pickle(&decoded_state, &decoded_from_state));

  m.def("render_heatmaps", &render, py::arg("codec"), py::arg("keypoints"), py::arg("out") = py::none(),
        py::arg("options") = py::none(),
        "Gaussian targets for (K, 2) or (N, K, 2) keypoints in crop px: returns (maps float32 (K, H, W) or\n"
        "(N, K, H, W), visibility (K,) or (N, K)). `out`, a float32 array of that shape (any strides), is\n"
        "filled in place and returned (else a new array). visibility is 1 on the map, the tail's peak off it,\n"
        "0 when it misses. options: HeatmapTargetOptions (None: the codec's target); keyword arguments set its\n"
        "fields (peak_on_pixel=True).");

  m.def("decode_heatmaps", &decode, py::arg("codec"), py::arg("heatmaps"), py::arg("options") = py::none(),
        py::kw_only(), py::arg("threads") = 1,
        "Decodes (K, H, W) or (N, K, H, W) heatmaps into keypoints in crop px. float32 / float16 are read in place\n"
        "(any strides), float64 is converted to float32 once (a copy); numpy arrays, CPU tensors (requires_grad is\n"
        "fine: read only) or any __dlpack__ CPU tensor. options: DecodeOptions (None: the codec's decoding);\n"
        "keyword arguments set its fields\n"
        "(refinement='argmax', min_score=0.1, negative_tolerance=...). Result (DecodedKeypoints, new arrays): .xy\n"
        "(..., 2), .covariance (..., 2, 2) crop px^2, .score, .valid, .reason (0 = valid), .xy_hm, .peak_hm,\n"
        ".on_border, .plateau_pixels. threads > 1 (or 0: all cores) splits a batch over threads.");

  m.attr("DECODE_FAILURES") =
      py::make_tuple(hp::to_string(hp::DecodeFailure::None), hp::to_string(hp::DecodeFailure::NonFinite),
                     hp::to_string(hp::DecodeFailure::Negative), hp::to_string(hp::DecodeFailure::Flat),
                     hp::to_string(hp::DecodeFailure::LowScore), hp::to_string(hp::DecodeFailure::PeakOnBorder),
                     hp::to_string(hp::DecodeFailure::NotConcave));
}

}  // namespace heatpose_python
