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


def tiny_budget(cache, *overrides: str) -> str:
    """The budget block of the tiny end-to-end plans (one epoch of two batches of two short
    sub-trajectories), caching frames in ``cache``, with any further ``overrides``."""
    extra = "".join(f", {o}" for o in overrides)
    return f"""budget:
  epochs: 1
  overrides: [data.per_sequence=4, data.batch_size=2, data.min_len=3, data.max_len=5, data.val_len=10, "data.cache_dir={cache}",
              max_batches_per_epoch=2, accelerator=cpu, devices=1{extra}]
"""


def tiny_checkpoint(path, *, cache_dir, seed: int = 0, grey: bool = False, fit: str = "resize", fov: list | None = None):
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
    config = {"model": dataclasses.asdict(model.config), "data": {"cache_dir": str(cache_dir), "grey": grey, "fit": fit, "fov": fov}}
    ck = {"clvo": {"config": config, "normalizer": Normalizer(np.full(3, 0.45, np.float32)).state()}}
    torch.save(slim(ck, model.state_dict()), path)
    return path
