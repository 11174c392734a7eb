"""A whole clip's poses from a model, corrected by what the frames' geometry fixes without any
training: each pair's rotation and direction refined on the flow (``pose_refinement``, ``clvo infer
--refine``) and each step's length read off the road (``road_scale``, ``clvo infer --camera-height``).
"""

import time

import numpy as np

from .config import AdaptConfig


def corrected(rel: np.ndarray, c, K: np.ndarray, pitch: float | None, cfg: AdaptConfig) -> tuple[np.ndarray, dict]:
    """``rel`` (P, 6) after the corrections ``cfg`` asks for, on the clip's correspondences ``c``
    (``adapt.Correspondences``, on the CPU) and the road's pitch under the camera (radians, None:
    level), and what they did, for the log."""
    from .pose_refinement import refine_poses
    from .road_scale import road_lengths, road_scaled

    after = refine_poses(rel, c, K, cfg.refine_steps, cfg.refine_lr, cfg.robust_px) if cfg.refine_steps else rel
    log = {"pairs": len(rel), "refine_steps": cfg.refine_steps, "camera_height_m": cfg.camera_height}
    if cfg.camera_height is not None:
        lengths = road_lengths(after, c, K, pitch or 0.0, cfg)
        after, gain = road_scaled(after, lengths, cfg.scale_window)
        log.update(scale_window=cfg.scale_window, pairs_with_road=int(np.isfinite(lengths).sum()),
                   travel_pitch_deg=None if pitch is None else round(float(np.degrees(pitch)), 3), median_gain=round(float(np.median(gain)), 4))
    return after, log


def geometric_poses(checkpoint, rec, cfg: AdaptConfig, device: str = "cpu") -> dict:
    """``checkpoint``'s relative poses (N-1, 6) of the Recording ``rec`` as the model reads them and
    after the corrections ``cfg`` asks for (``refine_steps`` > 0; ``camera_height`` not None), and a
    log. Needs the recording's intrinsics; its poses are not read."""
    from .adapt import correspondences, head_relative, load_frames
    from .road_alignment import travel_pitch

    if cfg.camera_height is None and not cfg.refine_steps:
        raise ValueError("nothing to correct: give the camera's height above the road (--camera-height) or --refine")
    d = load_frames(checkpoint, rec, cfg, device)
    t0 = time.time()
    c = correspondences(d["model"], d["frames"], d["normalizer"], d["K"], cfg, d["fine"]).to("cpu")
    before = head_relative(d["model"], c.features)
    pitch = None
    if cfg.camera_height is not None and cfg.road_tilt == "travel":
        pitch = travel_pitch(c.p1.numpy(), c.p2.numpy(), c.w.numpy(), d["K"])
    after, log = corrected(before, c, d["K"], pitch, cfg)
    log.update(wall_s=round(time.time() - t0, 1), source=str(rec.source), checkpoint=str(checkpoint), frames=len(d["frames"]),
               field_of_view=d["fov_note"], exposure=d["exposure_note"])
    return {"before": before, "after": after, "log": log}
