"""Trajectories for tests: car-like paths and noisy estimates of them (numpy, seeded)."""

import numpy as np
from scipy.spatial.transform import Rotation


def car_path(n: int, seed: int = 0, speed: float = 1.0, stop: tuple[int, int] | None = None) -> np.ndarray:
    """(n, 4, 4) camera-to-world poses driving forward (z) with gentle yaw, ``speed`` m per frame.

    ``stop`` = (start, end) frames where the car stands still (path distance plateaus).
    """
    rng = np.random.default_rng(seed)
    yaw = np.cumsum(rng.normal(0, 0.01, n))
    step = np.full(n, speed)
    step[0] = 0
    if stop:
        step[stop[0] : stop[1]] = 0
    pos = np.zeros((n, 3))
    pos[:, 0] = np.cumsum(step * np.sin(yaw))
    pos[:, 2] = np.cumsum(step * np.cos(yaw))
    pos[:, 1] = rng.normal(0, 0.01, n)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.from_euler("y", yaw[:, None]).as_matrix()
    T[:, :3, 3] = pos
    return T


def noisy_estimate(gt: np.ndarray, seed: int = 1, t_sigma: float = 0.02, r_sigma: float = 2e-4, scale: float = 1.0) -> np.ndarray:
    """Re-integrate the ground truth's relative motions with Gaussian noise: drift like a real VO."""
    rng = np.random.default_rng(seed)
    rel = np.linalg.inv(gt[:-1]) @ gt[1:]
    noise = np.tile(np.eye(4), (len(rel), 1, 1))
    noise[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, r_sigma, (len(rel), 3))).as_matrix()
    noise[:, :3, 3] = rng.normal(0, t_sigma, (len(rel), 3))
    rel = rel @ noise
    rel[:, :3, 3] *= scale
    est = [gt[0]]
    for r in rel:
        est.append(est[-1] @ r)
    return np.stack(est)


def malaga_tree_from_kitti(kitti_root, name: str, folder, gps_noise: float = 0.3, seed: int = 0, t0: float = 1261228749.9):
    """A Málaga-layout extract (stereo jpgs named by time, MRPT calibration, a 1 Hz GPS file with
    Local_X/Y/Z) made from a rendered stereo KITTI-layout sequence, for tests of the Malaga path."""
    from pathlib import Path

    import cv2

    from clvo.io import read_kitti_calib, read_kitti_poses

    src, folder = Path(kitti_root) / "sequences" / name, Path(folder)
    images = folder / f"{folder.name}_rectified_Images"
    images.mkdir(parents=True)
    left, right = sorted((src / "image_2").glob("*.png")), sorted((src / "image_3").glob("*.png"))
    stamps = t0 + 0.1 * np.arange(len(left))
    for t, lp, rp in zip(stamps, left, right):
        cv2.imwrite(str(images / f"img_CAMERA1_{t:.6f}_left.jpg"), cv2.imread(str(lp)), [cv2.IMWRITE_JPEG_QUALITY, 95])
        cv2.imwrite(str(images / f"img_CAMERA1_{t:.6f}_right.jpg"), cv2.imread(str(rp)), [cv2.IMWRITE_JPEG_QUALITY, 95])
    calib = read_kitti_calib(src / "calib.txt")
    P2, P3 = calib["P2"], calib["P3"]
    h, w = cv2.imread(str(left[0])).shape[:2]
    block = f"resolution = [{w} {h}]\ncx = {P2[0, 2]}\ncy = {P2[1, 2]}\nfx = {P2[0, 0]}\nfy = {P2[1, 1]}\n"
    baseline = (P2[0, 3] - P3[0, 3]) / P2[0, 0]
    (folder / f"camera_params_rectified_a=0_{w}x{h}.txt").write_text(
        f"[CAMERA_PARAMS_LEFT]\n{block}[CAMERA_PARAMS_RIGHT]\n{block}[CAMERA_PARAMS_LEFT2RIGHT_POSE]\ntranslation_only = [{baseline} 0 0]\n")
    poses = read_kitti_poses(Path(kitti_root) / "poses" / f"{name}.txt").poses
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(0, len(poses), 10):
        east, north, up = poses[k, 0, 3], poses[k, 2, 3], -poses[k, 1, 3]
        e, n, u = np.array([east, north, up]) + rng.normal(0, gps_noise, 3)
        rows.append(f"{stamps[k]:.6f} 0.64 -0.077 {60 + u:.3f} 1 9 5.0 0.0 {300 + e:.4f} {500 + n:.4f} {60 + u:.4f} 7")
    (folder / f"{folder.name}_all-sensors_GPS.txt").write_text(
        "% Time Lat Lon Alt fix #sats speed dir Local_X Local_Y Local_Z rawlog_ID\n" + "\n".join(rows) + "\n")
    return folder


def tiny_budget(cache, *overrides: str) -> str:
    """The budget block of the tiny end-to-end plans (one epoch of two batches of two short
    sub-trajectories), caching frames in ``cache``, with any further ``overrides``."""
    extra = "".join(f", {o}" for o in overrides)
    return f"""budget:
  epochs: 1
  overrides: [data.per_sequence=4, data.batch_size=2, data.min_len=3, data.max_len=5, data.val_len=10, "data.cache_dir={cache}",
              max_batches_per_epoch=2, accelerator=cpu, devices=1{extra}]
"""


def tiny_checkpoint(path, *, cache_dir, seed: int = 0, grey: bool = False, fit: str = "resize"):
    """A tiny CL-VO checkpoint as ``clvo train`` writes its slim form (untrained weights: for tests
    of the commands that read checkpoints, not of a model). ``cache_dir`` is the frame cache its
    config names: a test's own folder, so that nothing is left in the clone."""
    import dataclasses

    import torch

    from clvo.models import build_model, model_config
    from clvo.training.checkpoint import slim
    from clvo.training.subtrajectories import Normalizer

    torch.manual_seed(seed)
    model = build_model(model_config("clvo", "tiny", freeze_flow=True))
    config = {"model": dataclasses.asdict(model.config), "data": {"cache_dir": str(cache_dir), "grey": grey, "fit": fit}}
    ck = {"clvo": {"config": config, "normalizer": Normalizer(np.full(3, 0.45, np.float32)).state()}}
    torch.save(slim(ck, model.state_dict()), path)
    return path
