"""Whole-sequence inference: relative poses in chunks that carry the LSTM state, then the
trajectory (paper Eq. 1)."""

import numpy as np
import torch

from ..geometry import compose_trajectory, pose_to_matrix


@torch.no_grad()
def predict_relative(model, frames: np.ndarray, normalizer, chunk: int = 32, progress: bool = False) -> np.ndarray:
    """(N, H, W, 3) uint8 frames -> (N-1, 6) relative poses; memory is one chunk whatever N."""
    from tqdm import tqdm

    was_training = model.training
    model.eval()
    state, out = None, []
    device = next(model.parameters()).device
    for start in tqdm(range(0, len(frames) - 1, chunk), disable=not progress, desc="inference", unit="chunk"):
        x = normalizer(frames[start : start + chunk + 1])[None].to(device)
        poses, state = model(x, state, return_state=True)
        out.append(poses[0].cpu())
    model.train(was_training)
    return torch.cat(out).double().numpy()


def trajectory_from_relative(rel: np.ndarray) -> np.ndarray:
    """(N-1, 6) relative pose vectors -> (N, 4, 4) camera-to-world poses, frame 0 at the identity."""
    return compose_trajectory(pose_to_matrix(torch.from_numpy(np.asarray(rel, np.float64)))).numpy()
