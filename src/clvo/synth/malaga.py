"""A rendered stereo sequence written as a Málaga urban extract: rectified jpg pairs named by their
Unix time, MRPT's rectified calibration and an ``*_all-sensors_GPS.txt`` of noisy fixes, so that the
paper's Malaga test (Fig. 7) runs on rendered data through the same reader and ``clvo convert
--from malaga`` as a real extract. The GPS is the rendered truth, sampled at ``gps_hz`` and
perturbed by ``gps_noise_m`` (isotropic, metres); a real receiver's errors are correlated in time,
these are not.
"""

from pathlib import Path

import numpy as np

from ..io import read_kitti_calib, read_kitti_poses, read_kitti_times

T0 = 1261228749.9  # the first extracts' epoch (December 2009)


def write_malaga_extract(kitti_root, name: str, folder, gps_noise_m: float = 1.0, gps_hz: float = 1.0, seed: int = 0,
                         t0: float = T0) -> Path:
    """Write ``kitti_root``'s stereo sequence ``name`` into ``folder`` (named as the extracts are,
    e.g. ``malaga-urban-dataset-extract-03``); returns ``folder``."""
    import cv2

    src, folder = Path(kitti_root) / "sequences" / name, Path(folder)
    left, right = sorted((src / "image_2").glob("*.png")), sorted((src / "image_3").glob("*.png"))
    if not left or len(left) != len(right):
        raise FileNotFoundError(f"{src}: a Malaga extract needs stereo frames (image_2 and image_3 of equal length); "
                                f"found {len(left)} left and {len(right)} right (render with --stereo)")
    times = read_kitti_times(src / "times.txt")
    stamps = t0 + times - times[0]
    images = folder / f"{folder.name}_rectified_Images"
    images.mkdir(parents=True, exist_ok=True)
    for t, lp, rp in zip(stamps, left, right):
        for side, p in (("left", lp), ("right", rp)):
            cv2.imwrite(str(images / f"img_CAMERA1_{t:.6f}_{side}.jpg"), cv2.imread(str(p)), [cv2.IMWRITE_JPEG_QUALITY, 95])
    P2, P3 = (read_kitti_calib(src / "calib.txt")[k] for k in ("P2", "P3"))
    h, w = cv2.imread(str(left[0])).shape[:2]
    block = f"resolution = [{w} {h}]\ncx = {P2[0, 2]}\ncy = {P2[1, 2]}\nfx = {P2[0, 0]}\nfy = {P2[1, 1]}\n"
    baseline = (P2[0, 3] - P3[0, 3]) / P2[0, 0]
    (folder / f"camera_params_rectified_a=0_{w}x{h}.txt").write_text(
        f"[CAMERA_PARAMS_LEFT]\n{block}[CAMERA_PARAMS_RIGHT]\n{block}[CAMERA_PARAMS_LEFT2RIGHT_POSE]\ntranslation_only = [{baseline} 0 0]\n")
    poses = read_kitti_poses(Path(kitti_root) / "poses" / f"{name}.txt").poses
    fixes = np.flatnonzero(np.diff(np.floor((times - times[0]) * gps_hz), prepend=-1) > 0)
    enu = np.stack([poses[fixes, 0, 3], poses[fixes, 2, 3], -poses[fixes, 1, 3]], axis=1)  # camera x, z, -y: east, north, up
    enu += np.random.default_rng(seed).normal(0.0, gps_noise_m, enu.shape)
    rows = [f"{stamps[k]:.6f} 0.64 -0.077 {60 + u:.3f} 1 9 5.0 0.0 {300 + e:.4f} {500 + n:.4f} {60 + u:.4f} 7"
            for k, (e, n, u) in zip(fixes, enu)]
    (folder / f"{folder.name}_all-sensors_GPS.txt").write_text(
        "% Time Lat Lon Alt fix #sats speed dir Local_X Local_Y Local_Z rawlog_ID\n" + "\n".join(rows) + "\n")
    return folder
