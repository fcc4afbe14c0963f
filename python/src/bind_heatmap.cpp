// heatpose Python bindings: the heatmap codec, target rendering and decoding.
#include "common.hpp"
#include "options.hpp"

#include "heatpose/heatmap/codec.hpp"
#include "heatpose/heatmap/decode.hpp"
#include "heatpose/heatmap/loss.hpp"
#include "heatpose/heatmap/render.hpp"
#include "heatpose/heatmap/scheme.hpp"
#include "heatpose/pipeline/parallel.hpp"

namespace heatpose_python {

namespace {

using Codec = hp::HeatmapCodec<double>;

hp::Alignment alignment_of(const std::string& name) {
  if (name == "pixel_area") return hp::Alignment::PixelArea;
  if (name == "corner") return hp::Alignment::Corner;
  raise_value_error("HeatmapCodec: alignment must be 'pixel_area' or 'corner', got '" + name + "'");
}
const char* alignment_name(hp::Alignment a) { return a == hp::Alignment::Corner ? "corner" : "pixel_area"; }

const std::array<Choice<hp::Refinement>, 4> kRefinements = {{{hp::Refinement::Dark, "dark"},
                                                             {hp::Refinement::Argmax, "argmax"},
                                                             {hp::Refinement::QuarterOffset, "quarter_offset"},
                                                             {hp::Refinement::SoftArgmax, "soft_argmax"}}};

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

/// render_heatmaps(codec, keypoints (K, 2) | (N, K, 2), out, options, **fields) -> (maps, visibility).
py::tuple render(const Codec& codec, const ArrayLike& keypoints, const OptionalArray& out,
                 const OptionalOf<hp::HeatmapTargetOptions>& options, const py::kwargs& fields) {
  const auto o = options_of<hp::HeatmapTargetOptions>(options, fields, "render_heatmaps");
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
      return hp::render_heatmaps(codec, columns, hp::TensorView<float, 4>(data, {n, k, h, w}, {s[0], s[1], s[2], s[3]}),
                                 o, results.data());
    return hp::render_heatmaps(codec, columns, hp::TensorView<float, 3>(data, {k, h, w}, {s[0], s[1], s[2]}), o,
                               results.data());
  }));
  py::array_t<double> visibility(std::vector<py::ssize_t>(shape.begin(), shape.end() - 2));
  for (std::size_t i = 0; i < results.size(); ++i) visibility.mutable_data()[i] = results[i].visibility;
  return py::make_tuple(target, visibility);
}

/// decode_heatmaps(codec, heatmaps (K, H, W) | (N, K, H, W), options, threads, **fields).
DecodedArrays decode(const Codec& codec, const ArrayLike& heatmaps, const OptionalOf<DecodeOptions>& options,
                     int threads, const py::kwargs& fields) {
  const auto o = options_of<DecodeOptions>(options, fields, "decode_heatmaps");
  const MapArray maps = as_maps(heatmaps, "decode_heatmaps: heatmaps", 3, 4);
  const std::vector<py::ssize_t> lead(maps.shape.begin(), maps.shape.end() - 2);
  std::size_t count = 1;
  for (const py::ssize_t e : lead) count *= static_cast<std::size_t>(e);
  std::vector<hp::DecodedKeypointD> kps(count);
  check(without_gil([&] {
    if (maps.shape.size() == 4)
      return with_view<4>(maps, [&](const auto& v) {
        return hp::decode_heatmaps(codec, v, o, kps.data(), hp::ParallelOptions{threads});
      });
    return with_view<3>(maps, [&](const auto& v) { return hp::decode_heatmaps(codec, v, o, kps.data()); });
  }));
  return to_arrays(kps, lead);
}

using Scheme = hp::HeatmapScheme<double>;

void bind_decode_options(py::module_& m) {
  OptionsClass<DecodeOptions>(m, "DecodeOptions", "How decode_heatmaps reads maps (C++ DecodeOptions).")
      .choice("refinement", &DecodeOptions::refinement, kRefinements,
              "'dark' (default: Gaussian modulation + Newton step), 'argmax', 'quarter_offset', 'soft_argmax'")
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
  OptionsClass<Scheme>(m, "HeatmapScheme",
                       "A network's heatmap convention: the codec (geometry, sigma), how targets are drawn and how\n"
                       "maps are decoded (C++ HeatmapScheme).")
      .field("codec", &Scheme::codec, "HeatmapCodec: crop <-> heatmap px and sigma")
      .field("target", &Scheme::target, "HeatmapTargetOptions: how targets are drawn")
      .field("decoding", &Scheme::decoding, "DecodeOptions: how maps are read")
      .finish([](const Scheme& o) -> hp::Status {
        if (hp::Status s = o.codec.validate(); !s) return s;
        return o.decoding.validate("HeatmapScheme.decoding");
      });
}

Codec make_codec(int input_width, int input_height, int heatmap_width, int heatmap_height, double sigma,
                 const std::string& alignment, double truncation) {
  Codec c;
  c.input_width = input_width;
  c.input_height = input_height;
  c.heatmap_width = heatmap_width;
  c.heatmap_height = heatmap_height;
  c.sigma = sigma;
  c.alignment = alignment_of(alignment);
  c.truncation = truncation;
  check(c.validate());
  return c;
}

std::string codec_repr(const Codec& c) {
  return "HeatmapCodec(input=" + std::to_string(c.input_width) + "x" + std::to_string(c.input_height) +
         ", heatmap=" + std::to_string(c.heatmap_width) + "x" + std::to_string(c.heatmap_height) +
         ", sigma=" + std::to_string(c.sigma) + ", alignment='" + alignment_name(c.alignment) + "')";
}

py::object codec_state(const Codec& c) {
  return py::make_tuple(kStateVersion, c.input_width, c.input_height, c.heatmap_width, c.heatmap_height, c.sigma,
                        std::string(alignment_name(c.alignment)), c.truncation);
}

bool codec_equal(const Codec& a, const py::object& other) {
  if (!py::isinstance<Codec>(other)) return false;
  return codec_state(a).equal(codec_state(other.cast<const Codec&>()));
}

py::int_ codec_hash(const Codec& c) { return py::int_(py::hash(codec_state(c))); }

Codec codec_from_state(const py::object& state) {
  const char* type = "HeatmapCodec";
  const py::tuple f = state_fields(state, type, 7);
  const int iw = state_value<int>(f, 0, type, "input_width"), ih = state_value<int>(f, 1, type, "input_height");
  const int hw = state_value<int>(f, 2, type, "heatmap_width"), hh = state_value<int>(f, 3, type, "heatmap_height");
  const double sigma = state_value<double>(f, 4, type, "sigma"),
               truncation = state_value<double>(f, 6, type, "truncation");
  const auto alignment = state_value<std::string>(f, 5, type, "alignment");
  try {
    return make_codec(iw, ih, hw, hh, sigma, alignment, truncation);
  } catch (const py::error_already_set& e) {  // validate()'s message
    if (!e.matches(PyExc_ValueError)) throw;
    raise_bad_state(type, py::str(e.value()).cast<std::string>());
  } catch (const py::value_error& e) {  // alignment_of's
    raise_bad_state(type, e.what());
  }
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
  py::class_<Codec>(m, "HeatmapCodec",
                    "The one affine map between crop pixels (network input) and heatmap pixels (output), with the\n"
                    "target Gaussian's sigma (heatmap px). alignment 'pixel_area': x_crop = s (x_hm + 0.5) - 0.5 with\n"
                    "s = input / heatmap; 'corner' (UDP): x_crop = s x_hm with s = (input - 1) / (heatmap - 1).\n"
                    "A value (==, hash); pickleable (copy / deepcopy too).")
      .def(py::init(&make_codec), py::kw_only(), py::arg("input_width") = 256, py::arg("input_height") = 256,
           py::arg("heatmap_width") = 64, py::arg("heatmap_height") = 64, py::arg("sigma") = 2.0,
           py::arg("alignment") = "pixel_area", py::arg("truncation") = 3.0)
      .def_readonly("input_width", &Codec::input_width)
      .def_readonly("input_height", &Codec::input_height)
      .def_readonly("heatmap_width", &Codec::heatmap_width)
      .def_readonly("heatmap_height", &Codec::heatmap_height)
      .def_readonly("sigma", &Codec::sigma)
      .def_readonly("truncation", &Codec::truncation)
      .def_property_readonly("alignment", [](const Codec& c) { return alignment_name(c.alignment); })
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
          py::arg("xy"), "(K, 2) heatmap px -> crop px")
      .def("__repr__", &codec_repr)
      .def("__eq__", &codec_equal)
      .def("__hash__", &codec_hash)
      .def(py::pickle(&codec_state, &codec_from_state));

  bind_decode_options(m);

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
        "0 when it misses. options: HeatmapTargetOptions; keyword arguments set its fields (peak_on_pixel=True).");

  m.def("decode_heatmaps", &decode, py::arg("codec"), py::arg("heatmaps"), py::arg("options") = py::none(),
        py::kw_only(), py::arg("threads") = 1,
        "Decodes (K, H, W) or (N, K, H, W) heatmaps into keypoints in crop px. float32 / float16 are read in place\n"
        "(any strides), float64 is converted to float32 once (a copy); numpy arrays, CPU tensors (requires_grad is\n"
        "fine: read only) or any __dlpack__ CPU tensor. options: DecodeOptions; keyword arguments set its fields\n"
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
