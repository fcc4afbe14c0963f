"""Typed use of heatpose as training and deployment code writes it; python/tests/test_typing.py runs
`mypy --strict` on this file (and the README block, examples/python/), and runs it: the overloads
give a single detection a PipelineResult and a batch a list, options are typed classes."""
from typing import List

import numpy as np
import numpy.typing as npt
from typing import assert_type

import heatpose as hp

CAMERA = (572.4114, 573.57043, 325.2611, 242.04899)


def scene() -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], hp.CropTransform, hp.HeatmapCodec]:
    rng = np.random.default_rng(0)
    keypoints: npt.NDArray[np.float64] = rng.uniform(-40.0, 40.0, (12, 3))
    x = keypoints + np.array([0.0, 0.0, 700.0])
    uv: npt.NDArray[np.float64] = np.c_[CAMERA[0] * x[:, 0] / x[:, 2] + CAMERA[2], CAMERA[1] * x[:, 1] / x[:, 2] + CAMERA[3]]
    codec = hp.HeatmapCodec(sigma=2.0)
    lo, hi = uv.min(0), uv.max(0)
    crop = hp.CropTransform.from_box((float(lo[0]) - 10, float(lo[1]) - 10, float(hi[0] - lo[0]) + 20,
                                      float(hi[1] - lo[1]) + 20), output_width=256, output_height=256)
    return keypoints, uv, crop, codec


def main() -> None:
    keypoints, uv, crop, codec = scene()
    maps, visibility = hp.render_heatmaps(codec, crop.image_to_crop(uv))
    assert_type(maps, npt.NDArray[np.float32])
    decoded = hp.decode_heatmaps(codec, maps, hp.DecodeOptions(refinement="dark", min_score=0.05))
    assert_type(decoded, hp.DecodedKeypoints)
    argmax = hp.decode_heatmaps(codec, maps, refinement="argmax")
    assert bool(decoded.valid.all()) and bool(argmax.valid.all())

    options = hp.PipelineOptions.paper(codec)
    options.pose.gate.image_width = 640
    options.codec.decoding.negative_tolerance = 0.5
    one = hp.estimate_pose(maps, crop, CAMERA, keypoints, options=options)
    assert_type(one, hp.PipelineResult)
    assert one.success and one.keypoints.xy.shape == (12, 2) and one.timings.total_us > 0
    many = hp.estimate_pose(np.stack([maps, maps]), [crop, crop], CAMERA, keypoints, codec=codec, threads=2)
    assert_type(many, List[hp.PipelineResult])
    assert all(r.success for r in many)
    kp: hp.KeypointPoseResult = hp.pose_from_keypoints(
        uv, CAMERA, keypoints, options=hp.KeypointPoseOptions(pnp=hp.PnpRansacOptions(threshold_px=2.0)))
    assert kp.success and float(np.abs(kp.t - one.t).max()) < 5.0
    pnp = hp.solve_pnp_ransac(keypoints, uv, CAMERA, solver="epnp", threshold_px=2.0)
    assert_type(pnp, hp.PnpRansacResult)
    report = hp.gate_pose(pnp.R, pnp.t, keypoints, pnp.inliers, CAMERA, image_width=640, image_height=480)
    assert report.accepted
    crop_options = hp.CropOptions(padding=1.2).replace(aspect="stretch")
    assert crop_options.aspect == "stretch"


if __name__ == "__main__":
    main()
    print("typed usage ok")
