"""The heatmap codec from Python: targets against the Gaussian formula, decoding, layouts."""
import numpy as np
import pytest

import heatpose as hp


def gaussian_oracle(codec, keypoints):
    """exp(-|p - c|^2 / (2 sigma^2)) in heatmap px over the truncation window, 0 elsewhere."""
    s = np.array([codec.input_width / codec.heatmap_width, codec.input_height / codec.heatmap_height])
    centres = (np.asarray(keypoints) + 0.5) / s - 0.5
    r = codec.truncation * codec.sigma
    ys, xs = np.mgrid[0 : codec.heatmap_height, 0 : codec.heatmap_width]
    out = np.zeros((len(centres), codec.heatmap_height, codec.heatmap_width))
    for k, (cx, cy) in enumerate(centres):
        inside = (xs >= np.ceil(cx - r)) & (xs <= np.floor(cx + r)) & (ys >= np.ceil(cy - r)) & (ys <= np.floor(cy + r))
        out[k] = np.where(inside, np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * codec.sigma**2)), 0.0)
    return out


@pytest.fixture
def codec():
    return hp.HeatmapCodec(input_width=256, input_height=256, heatmap_width=64, heatmap_height=64, sigma=2.0)


@pytest.fixture
def keypoints():
    return np.random.default_rng(3).uniform(10, 245, size=(20, 2))


def test_targets_match_the_gaussian_formula(codec, keypoints):
    maps, visibility = hp.render_heatmaps(codec, keypoints)
    assert maps.dtype == np.float32 and maps.shape == (20, 64, 64)
    np.testing.assert_allclose(maps, gaussian_oracle(codec, keypoints), atol=2e-7, rtol=2e-6)
    np.testing.assert_array_equal(visibility, np.ones(20))


def test_codec_maps_are_inverse_affine(codec, keypoints):
    hm = codec.crop_to_heatmap(keypoints)
    np.testing.assert_allclose(hm, (keypoints + 0.5) / 4 - 0.5, rtol=0, atol=1e-12)
    np.testing.assert_allclose(codec.heatmap_to_crop(hm), keypoints, rtol=0, atol=1e-12)
    corner = hp.HeatmapCodec(alignment="corner")
    np.testing.assert_allclose(corner.crop_to_heatmap(keypoints), keypoints * 63 / 255, atol=1e-12)


@pytest.mark.filterwarnings("ignore::heatpose.DecoderMismatchWarning")  # every decoder, on purpose
def test_clean_targets_decode_where_they_were_drawn(codec, keypoints):
    maps, _ = hp.render_heatmaps(codec, keypoints)
    for refinement, tol in [("dark", 2e-3), ("argmax", 2.0 * 4), ("soft_argmax", 1.0), ("quarter_offset", 4.0),
                            ("gaussian_fit", 2e-3)]:
        d = hp.decode_heatmaps(codec, maps, refinement=refinement)
        assert d.valid.all()
        assert np.abs(d.xy - keypoints).max() < tol, refinement
    d = hp.decode_heatmaps(codec, maps)
    assert d.covariance.shape == (20, 2, 2)
    np.testing.assert_array_equal(d.covariance, np.transpose(d.covariance, (0, 2, 1)))
    assert np.all(np.linalg.eigvalsh(d.covariance) > 0)
    np.testing.assert_array_equal(d.reason, np.zeros(20))


@pytest.mark.filterwarnings("ignore::heatpose.DecoderMismatchWarning")  # every decoder, on purpose
def test_the_codec_owns_its_target_style_and_decoder(codec, keypoints):
    matched = codec.replace(target=hp.HeatmapTargetOptions(peak_on_pixel=True),
                            decoding=hp.DecodeOptions(refinement="argmax"))
    maps, _ = hp.render_heatmaps(matched, keypoints)  # drawn with matched.target
    on_pixel, _ = hp.render_heatmaps(codec, keypoints, peak_on_pixel=True)
    np.testing.assert_array_equal(maps, on_pixel)
    assert not np.array_equal(maps, hp.render_heatmaps(codec, keypoints)[0])
    # decode_heatmaps reads with the codec's decoding; options= or keywords override it.
    own = hp.decode_heatmaps(matched, maps)
    argmax = hp.decode_heatmaps(codec, maps, refinement="argmax")
    np.testing.assert_array_equal(own.xy, argmax.xy)
    dark = hp.decode_heatmaps(matched, maps, hp.DecodeOptions())
    np.testing.assert_array_equal(dark.xy, hp.decode_heatmaps(codec, maps).xy)
    assert not np.array_equal(dark.xy, own.xy)
    assert hp.decode_heatmaps(matched, maps, min_score=2.0).valid.sum() == 0  # a keyword on the codec's decoding
    # argmax on peak-on-pixel targets: the nearest heatmap pixel, within half a heatmap px (2 crop px)
    assert np.abs(own.xy - keypoints).max() <= 2.0 + 1e-9
    matched.decoding.refinement = "dark"  # nested fields write into the codec
    assert matched.decoding.refinement == "dark"
    with pytest.raises(ValueError, match="min_variance"):
        hp.HeatmapCodec(decoding=hp.DecodeOptions(), sigma=2.0).replace(decoding=hp.DecodeOptions(min_variance=-1.0))


def test_a_mismatched_decoder_is_named_and_warned(codec, keypoints):
    # The rule, written out: peak-on-pixel targets match argmax and gaussian_fit, sub-pixel
    # Gaussians any refinement but argmax; among those, the codec's recorded refinement.
    pixel = codec.replace(target=hp.HeatmapTargetOptions(peak_on_pixel=True),
                          decoding=hp.DecodeOptions(refinement="argmax"))
    for refinement in ("argmax", "quarter_offset", "dark", "soft_argmax", "gaussian_fit"):
        why = hp.decoder_mismatch(pixel, refinement)
        assert (why is None) == (refinement == "argmax"), refinement
        if refinement == "gaussian_fit":  # consistent with the targets, but argmax is recorded
            assert "not the refinement the codec records" in why and "'argmax'" in why
        elif why is not None:
            assert "takes the cut for an offset" in why and f"'{refinement}'" in why and "'argmax'" in why
        fitted = pixel.replace(decoding=hp.DecodeOptions(refinement="gaussian_fit"))  # the shipped network's record
        why = hp.decoder_mismatch(fitted, refinement)
        assert (why is None) == (refinement == "gaussian_fit"), refinement
        if refinement == "argmax":
            assert "not the refinement the codec records" in why
        elif why is not None:
            assert "takes the cut for an offset" in why
        why = hp.decoder_mismatch(codec, refinement)  # sub-pixel targets, DARK recorded
        assert (why is None) == (refinement == "dark"), refinement
        if refinement == "argmax":
            assert "discards up to half a heatmap pixel" in why
        elif why is not None:
            assert "not the refinement the codec records" in why and "'dark'" in why
    with pytest.raises(ValueError, match="refinement"):
        hp.decoder_mismatch(codec, "nearest")
    maps, _ = hp.render_heatmaps(pixel, keypoints)
    with pytest.warns(hp.DecoderMismatchWarning, match="takes the cut for an offset"):
        hp.decode_heatmaps(pixel, maps, refinement="dark")
    with pytest.warns(hp.DecoderMismatchWarning, match="'gaussian_fit'"):
        hp.decode_heatmaps(pixel, maps, hp.DecodeOptions(refinement="gaussian_fit"))
    assert issubclass(hp.DecoderMismatchWarning, UserWarning)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the matched decoder, its own or passed explicitly, is silent
        hp.decode_heatmaps(pixel, maps)
        hp.decode_heatmaps(pixel, maps, refinement="argmax")
        hp.decode_heatmaps(codec, hp.render_heatmaps(codec, keypoints)[0])
        with pytest.raises(hp.DecoderMismatchWarning):  # and as an error when the filter says so
            hp.decode_heatmaps(codec, maps, refinement="argmax")


def test_float16_and_batches_and_threads_agree(codec, keypoints):
    maps, _ = hp.render_heatmaps(codec, keypoints)
    half = maps.astype(np.float16)
    d16 = hp.decode_heatmaps(codec, half)
    assert np.abs(d16.xy - keypoints).max() < 0.01
    batch = np.stack([maps, maps[::-1], maps])
    b = hp.decode_heatmaps(codec, batch)
    assert b.xy.shape == (3, 20, 2)
    single = hp.decode_heatmaps(codec, maps)
    np.testing.assert_array_equal(b.xy[0], single.xy)
    np.testing.assert_array_equal(b.xy[1], single.xy[::-1])
    np.testing.assert_array_equal(hp.decode_heatmaps(codec, batch, threads=2).xy, b.xy)
    np.testing.assert_array_equal(hp.decode_heatmaps(codec, batch, threads=0).covariance, b.covariance)


def test_maps_are_read_in_place_with_any_strides(codec, keypoints):
    maps, _ = hp.render_heatmaps(codec, keypoints)
    assert hp._testing.maps_address(maps) == maps.ctypes.data
    # (H, W) transposed and every other map: still a view, decoded in place.
    wide = np.zeros((40, 64, 64), dtype=np.float32)
    wide[::2] = np.transpose(maps, (0, 2, 1))
    view = np.transpose(wide[::2], (0, 2, 1))
    assert not view.flags.c_contiguous
    assert hp._testing.maps_address(view) == view.__array_interface__["data"][0]
    np.testing.assert_array_equal(hp.decode_heatmaps(codec, view).xy, hp.decode_heatmaps(codec, maps).xy)
    flipped = maps[::-1]  # negative stride
    np.testing.assert_array_equal(hp.decode_heatmaps(codec, flipped).xy, hp.decode_heatmaps(codec, maps).xy[::-1])


def test_render_into_a_callers_array(codec, keypoints):
    reference, _ = hp.render_heatmaps(codec, keypoints)
    out = np.full((20, 64, 64), 7.0, dtype=np.float32)
    maps, _ = hp.render_heatmaps(codec, keypoints, out=out)
    assert maps is out or maps.ctypes.data == out.ctypes.data
    np.testing.assert_array_equal(out, reference)
    strided = np.full((64, 20, 64), 7.0, dtype=np.float32).transpose(1, 0, 2)
    hp.render_heatmaps(codec, keypoints, out=strided)
    np.testing.assert_array_equal(strided, reference)
    batch, vis = hp.render_heatmaps(codec, np.stack([keypoints, keypoints + 1000]))
    assert batch.shape == (2, 20, 64, 64) and vis.shape == (2, 20)
    np.testing.assert_array_equal(batch[0], reference)
    assert not batch[1].any() and not vis[1].any()  # far off the map: all zero, visibility 0


def test_bad_maps_are_invalid_keypoints_and_bad_calls_raise(codec, keypoints):
    maps, _ = hp.render_heatmaps(codec, keypoints)
    maps[3, 10, 10] = np.nan
    maps[4] = 0
    d = hp.decode_heatmaps(codec, maps)
    assert not d.valid[3] and hp.DECODE_FAILURES[d.reason[3]] == "heatmap has NaN or Inf entries"
    assert not d.valid[4] and hp.DECODE_FAILURES[d.reason[4]] == "heatmap is flat at its maximum"
    assert d.valid[[0, 1, 2, 5]].all()
    with pytest.raises(TypeError, match="float32, float16 or float64"):
        hp.decode_heatmaps(codec, np.zeros(maps.shape, np.int32))
    with pytest.raises(ValueError, match="dimensions"):
        hp.decode_heatmaps(codec, maps[0])
    with pytest.raises(ValueError, match="32x64|64x32|heatmap"):
        hp.decode_heatmaps(codec, maps[:, :32, :])
    with pytest.raises(ValueError, match="refinement"):
        hp.decode_heatmaps(codec, maps, refinement="magic")
    with pytest.raises(ValueError, match="sigma"):
        hp.HeatmapCodec(sigma=-1.0)
    with pytest.raises(ValueError, match="alignment"):
        hp.HeatmapCodec(alignment="centre")
    with pytest.raises(ValueError, match="keypoints"):
        hp.render_heatmaps(codec, np.zeros((5, 3)))
    with pytest.raises(ValueError, match="shape"):
        hp.render_heatmaps(codec, keypoints, out=np.zeros((19, 64, 64), dtype=np.float32))
    with pytest.raises(TypeError, match="float32"):
        hp.render_heatmaps(codec, keypoints, out=np.zeros((20, 64, 64)))
    read_only = np.zeros((20, 64, 64), dtype=np.float32)
    read_only.setflags(write=False)
    with pytest.raises(ValueError, match="read-only"):
        hp.render_heatmaps(codec, keypoints, out=read_only)
    nan_keypoints = keypoints.copy()
    nan_keypoints[2] = np.nan
    maps, vis = hp.render_heatmaps(codec, nan_keypoints)
    assert not maps[2].any() and vis[2] == 0


def test_torch_tensors_go_in_without_a_copy(codec, keypoints):
    torch = pytest.importorskip("torch")
    maps, _ = hp.render_heatmaps(codec, keypoints)
    tensor = torch.from_numpy(maps)
    assert hp._testing.maps_address(tensor) == tensor.data_ptr()
    np.testing.assert_array_equal(hp.decode_heatmaps(codec, tensor).xy, hp.decode_heatmaps(codec, maps).xy)
    half = tensor.half()
    assert hp._testing.maps_address(half) == half.data_ptr()
    assert np.abs(hp.decode_heatmaps(codec, half).xy - keypoints).max() < 0.01
