"""``clvo adapt``'s settings, without torch: the command line and the plans read them at start-up.

Chosen on rendered validation replays, never on the real test clips (README, "Your own camera";
``benchmarks/adapt_validation.py`` repeats the comparison).
"""

import math
from dataclasses import dataclass


@dataclass
class AdaptConfig:
    """``clvo adapt``'s settings (a plan's adapted rows set them as KEY=VALUE overrides)."""

    steps: int = 0  # optimiser steps; 0: from passes
    passes: float = 240.0  # else steps enough that each pair is in about this many steps' stretches (240 steps up to 65 frames, 597 on 160)
    lr: float = 3e-4
    segment: int = 64  # pairs a step: the whole clip when shorter, else a random stretch of it
    camera_height: float | None = 1.65  # metres above the road; None (handheld): no road term, the model's speed kept
    road_weight: float = 1.0
    anchor: float = 1e-2  # weight of the pull of every weight to the checkpoint's value
    speed_weight: float = 10.0  # without a road term: (|t| - |t| of the checkpoint)^2 in m^2
    points: int = 2000  # correspondences a pair for the epipolar term
    road_points: int = 1500
    robust_px: float = 1.0  # scale of the Cauchy cost
    road_top: float = 0.35  # the road region: from this share of the way down from the principal point to the bottom
    road_width: float = 0.6  # ... and this central share of the columns
    fit_tilt: bool = False  # fit the road's pitch and roll under the camera during the adaptation (needs road_tilt=level)
    road_tilt: str = "travel"  # the camera's pitch over the road: the elevation of its direction of travel (road_alignment), or level
    road_align: bool = True  # the road term's correspondences from one homography a pair aligned on the road's pixels (road_alignment)
    fb_relative: float = 0.01  # forward-backward check (evaluation.flow.forward_backward_ok): relative and absolute (px^2) terms
    fb_absolute: float = 0.5
    flow: str = "dis"  # the correspondences' flow: DIS (OpenCV) on the frames at fine_scale x the model's size, or the model's cascade
    fine_scale: int = 2
    cascade_steps: int = 0  # steps of the cascade's own adaptation (census loss, adaptation.cascade) before the pose head's; 0: frozen
    cascade_lr: float = 1e-4
    cascade_pairs: int = 4  # pairs a step, each forwards and backwards
    cascade_anchor: float = 0.0  # weight of the pull of the cascade's weights to the checkpoint's
    smooth_weight: float = 0.0  # of the flow's edge-aware smoothness beside the census error (0: chosen on validation replays)
    cascade_occlusion: bool = False  # score only forward-backward consistent pixels (UnFlow's mask)
    photo_weight: float = 3.0  # of the absolute grey difference (grey in [0, 1]) beside the census error (chosen on validation replays)
    refine_steps: int = 0  # clvo infer --refine: Adam steps on each pair's own pose (pose_refinement); 0: the model's rotation and direction
    refine_lr: float = 1e-3
    scale_window: int = 5  # clvo infer --camera-height: pairs of the running median of the road's scale (road_scale; chosen on validation replays)
    seed: int = 0

    def __post_init__(self):
        if self.cascade_steps < 0 or self.cascade_pairs < 1:
            raise ValueError(f"cascade_steps must be >= 0 and cascade_pairs >= 1, got {self.cascade_steps} and {self.cascade_pairs}")
        if self.cascade_lr <= 0 or self.cascade_anchor < 0 or self.smooth_weight < 0 or self.photo_weight < 0:
            raise ValueError(f"cascade_lr must be > 0, cascade_anchor, smooth_weight and photo_weight >= 0, got {self.cascade_lr}, "
                             f"{self.cascade_anchor}, {self.smooth_weight} and {self.photo_weight}")
        if self.road_tilt not in ("level", "travel"):
            raise ValueError(f"road_tilt must be level or travel, got {self.road_tilt!r}")
        if self.road_tilt == "travel" and self.fit_tilt:
            raise ValueError("road_tilt=travel sets the road's pitch; fit_tilt fits it: choose one")
        if self.scale_window < 1 or self.refine_steps < 0 or self.refine_lr <= 0:
            raise ValueError(f"scale_window must be at least 1 pair, refine_steps >= 0 and refine_lr > 0, got {self.scale_window}, "
                             f"{self.refine_steps} and {self.refine_lr}")
        if self.steps < 0 or self.passes <= 0:
            raise ValueError(f"steps must be >= 0 and passes > 0, got {self.steps} and {self.passes}")

    def steps_for(self, pairs: int) -> int:
        """The optimiser steps on a clip of ``pairs`` consecutive pairs: ``steps``, or ``passes``
        times the clip's pairs over the pairs a step sees."""
        return self.steps or max(1, math.ceil(self.passes * pairs / min(self.segment, pairs)))


def config_from_overrides(overrides: list[str], **defaults) -> AdaptConfig:
    """An AdaptConfig from ``KEY=VALUE`` strings (a plan's adapted rows), types checked by OmegaConf."""
    from omegaconf import OmegaConf

    base = OmegaConf.structured(AdaptConfig(**defaults))
    return OmegaConf.to_object(OmegaConf.merge(base, OmegaConf.from_dotlist(list(overrides))))
