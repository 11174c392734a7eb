"""Fine-tune CL-VO's pose head on a camera's own frames, with losses that need no poses.

The cascade (frozen, unless it adapts first: below) gives each consecutive pair the features the
LSTM reads; the correspondences come from optical flow, forwards and backwards: DIS (OpenCV) at
twice the model's size by default, or the cascade's own FlowNet2-CS flow. Flow that is not
forward-backward consistent (occlusions, the image border, moving objects that break it) is left
out, as unsupervised flow methods do. The LSTM and regressor are then trained to predict relative
poses that explain the remaining flow: the Sampson error of every correspondence (rotation and
direction, see ``geometry``) and, given the camera's height above the road, the road homography's
error below the horizon (the metric scale), the road's pitch under the camera that of its direction
of travel (or level, or fitted with ``fit_tilt``). A weight pull to the checkpoint (L2-SP) keeps what the model learned elsewhere;
without a road term the checkpoint's speed is kept instead.

Chosen on rendered validation replays of KITTI's poses under randomized looks, never on the real
test clips: DIS over the cascade's flow (which under-reads the road's motion by up to a third on
frames unlike its training renders), the budget (``config``: a number of passes over the clip, so
that a clip of 160 frames gets more steps than one of 51; ``benchmarks/adapt_validation.py``), and
the road term's two readings of the road (``road_alignment``, since 2026-12-24): its motion from
one homography a pair aligned on its pixels (``road_align``; DIS's flow reads it about 8 % short)
and its pitch under the camera from the direction of travel (``road_tilt="travel"``; a fitted
tilt, ``fit_tilt``, drifts to degrees and biases the scale; a level camera leaves a mount pitch's
bias).

With ``cascade_steps`` the cascade first adapts its own flow to the clip (``cascade``: the census
loss, no labels), and the features and correspondences come from the adapted cascade. Off by
default: on the validation replays it made the flow more consistent but the poses after the head's
adaptation no better (README, "Your own camera").
"""

from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.nn.functional as F

from ..evaluation.flow import forward_backward_ok
from ..geometry import pose_to_matrix
from .cascade import adapt_cascade
from .config import AdaptConfig
from .geometry import cauchy, road_normal, road_px, sampson_px
from .road_alignment import road_homography, travel_pitch


@dataclass
class Correspondences:
    """Per pair (N-1 of them): LSTM features, epipolar and road correspondences with weights (0 = padding)."""

    features: torch.Tensor  # (P, F)
    p1: torch.Tensor  # (P, M, 2) pixels of frame t-1
    p2: torch.Tensor  # (P, M, 2) where the flow takes them in frame t
    w: torch.Tensor  # (P, M)
    r1: torch.Tensor  # (P, Mr, 2) road pixels
    r2: torch.Tensor
    rw: torch.Tensor
    consistent: float  # share of pixels whose flow passed the forward-backward check
    road_aligned: float | None = None  # share of pairs whose road homography the road's pixels refined (road_align)

    def pairs(self, idx) -> "Correspondences":
        """The same for the pairs ``idx`` (a slice or an index tensor over the pairs)."""
        return Correspondences(**{k: v[idx] if isinstance(v, torch.Tensor) else v for k, v in vars(self).items()})

    def to(self, device) -> "Correspondences":
        """The same on ``device`` (the model's: the losses run where the pose head does)."""
        tensors = {k: v.to(device) if isinstance(v, torch.Tensor) else v for k, v in vars(self).items()}
        return Correspondences(**tensors)


def _sample(points: torch.Tensor, mask: torch.Tensor, n: int, gen: torch.Generator):
    """Up to ``n`` of the masked points, padded with zero weight."""
    idx = torch.nonzero(mask).squeeze(1)
    if len(idx) > n:
        idx = idx[torch.randperm(len(idx), generator=gen)[:n]]
    out = torch.zeros(n, points.shape[1])
    w = torch.zeros(n)
    out[: len(idx)] = points[idx]
    w[: len(idx)] = 1.0
    return out, w


def consistent(fw: torch.Tensor, bw: torch.Tensor, cfg: AdaptConfig) -> tuple[torch.Tensor, torch.Tensor]:
    """(where each pixel's forward flow lands (B, H*W, 2), whether it passes the forward-backward
    check (B, H*W)) of flows (B, 2, H, W): the backward flow, read where the forward flow lands,
    must bring it back (UnFlow's test); pixels near the border or landing outside are left out."""
    B, _, H, W = fw.shape
    v, u = torch.meshgrid(torch.arange(H, dtype=torch.float32), torch.arange(W, dtype=torch.float32), indexing="ij")
    grid = torch.stack([u, v], -1).reshape(-1, 2)
    margin = ((u >= 2) & (u <= W - 3) & (v >= 2) & (v <= H - 3)).reshape(-1)
    fwf = fw.permute(0, 2, 3, 1).reshape(B, -1, 2)
    target = grid[None] + fwf
    norm_t = torch.stack([2 * target[..., 0] / (W - 1) - 1, 2 * target[..., 1] / (H - 1) - 1], -1)
    bw_at = F.grid_sample(bw, norm_t[:, :, None], align_corners=True).squeeze(-1).transpose(1, 2)
    ok = forward_backward_ok(fwf, bw_at, cfg.fb_relative, cfg.fb_absolute) & margin[None]
    return target, ok & (norm_t.abs() <= 1).all(-1)


def dis_flows(grey: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Forward and backward DIS flow (OpenCV, medium preset) of consecutive grey frames (N, H, W)."""
    import cv2

    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    fw = np.stack([dis.calc(a, b, None) for a, b in zip(grey[:-1], grey[1:])])
    bw = np.stack([dis.calc(b, a, None) for a, b in zip(grey[:-1], grey[1:])])
    return torch.from_numpy(fw).permute(0, 3, 1, 2), torch.from_numpy(bw).permute(0, 3, 1, 2)


@torch.no_grad()
def correspondences(model, frames: np.ndarray, normalizer, K: np.ndarray, cfg: AdaptConfig, fine: np.ndarray | None = None,
                    chunk: int = 16) -> Correspondences:
    """The features the LSTM reads for every consecutive pair of ``frames`` (N, H, W, 3) uint8 at
    the model's size, and the correspondences the losses score, in pixels of that size (``K`` its
    intrinsics): from the cascade's flow, or (``cfg.flow == "dis"``) from DIS on ``fine``, the
    same frames in grey at a multiple of that size."""
    import cv2

    if not hasattr(model, "flow_and_features"):
        raise ValueError("clvo adapt needs a CL-VO checkpoint: it fine-tunes the pose head on CL-VO's cascade features (DeepVO has none)")
    if cfg.flow not in ("cascade", "dis"):
        raise ValueError(f"flow must be cascade or dis, got {cfg.flow!r}")
    if cfg.flow == "dis" and fine is None:
        raise ValueError("DIS correspondences need the frames at the finer size (fine=)")
    model.eval()
    device = next(model.parameters()).device
    H, W = frames.shape[1:3]
    gen = torch.Generator().manual_seed(cfg.seed)
    factor = 1.0 if cfg.flow == "cascade" else fine.shape[2] / W
    cy = float(K[1, 2])
    align = cfg.road_align and cfg.camera_height is not None
    grey = None if not align else fine if cfg.flow == "dis" else np.stack([cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in frames])
    feats, p1s, p2s, ws, r1s, r2s, rws, ok_share, aligned = [], [], [], [], [], [], [], [], []
    for s in range(0, len(frames) - 1, chunk):
        x = normalizer(frames[s : s + chunk + 1]).to(device)
        fw, f = model.flow_and_features(torch.cat([x[:-1], x[1:]], 1))
        feats.append(f.cpu())
        if cfg.flow == "cascade":
            bw, _ = model.flow_and_features(torch.cat([x[1:], x[:-1]], 1))
            fw, bw = fw.cpu(), bw.cpu()
        else:
            fw, bw = dis_flows(fine[s : s + chunk + 1])
        target_px, ok = consistent(fw, bw, cfg)
        h, w = fw.shape[2:]
        v, u = torch.meshgrid(torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32), indexing="ij")
        pixels = torch.stack([u, v], -1).reshape(-1, 2)
        # pixel centres of the finer frames in pixels of the model's size (resizing maps corner to corner)
        grid = (pixels + 0.5) / factor - 0.5
        target = (target_px + 0.5) / factor - 0.5
        road = (grid[:, 1] >= cy + cfg.road_top * (H - 1 - cy)) & ((grid[:, 0] - (W - 1) / 2).abs() <= cfg.road_width * W / 2)
        pixels_np, road_img = pixels.numpy(), road.numpy().reshape(h, w)
        for k in range(len(fw)):
            ok_share.append(float(ok[k].float().mean()))
            pts = torch.cat([grid, target[k]], 1)
            e, wt = _sample(pts, ok[k], cfg.points, gen)
            road_pts = pts
            if align:
                m = (ok[k] & road).numpy()
                Hr = road_homography(grey[s + k], grey[s + k + 1], pixels_np[m], target_px[k].numpy()[m], road_img)
                aligned.append(Hr is not None)
                if Hr is not None:
                    moved = torch.from_numpy(cv2.perspectiveTransform(pixels_np[:, None].astype(np.float64), Hr)[:, 0]).float()
                    road_pts = torch.cat([grid, (moved + 0.5) / factor - 0.5], 1)
            r, rw = _sample(road_pts, ok[k] & road, cfg.road_points, gen)
            p1s.append(e[:, :2]), p2s.append(e[:, 2:]), ws.append(wt)
            r1s.append(r[:, :2]), r2s.append(r[:, 2:]), rws.append(rw)
    st = torch.stack
    return Correspondences(torch.cat(feats), st(p1s), st(p2s), st(ws), st(r1s), st(r2s), st(rws), float(np.mean(ok_share)),
                           float(np.mean(aligned)) if aligned else None)


class PoseLosses(torch.nn.Module):
    """The adaptation objective of a stretch of pairs; holds the road's tilt as parameters (the
    pitch starting at ``pitch`` radians)."""

    def __init__(self, K: np.ndarray, cfg: AdaptConfig, pitch: float = 0.0):
        super().__init__()
        self.register_buffer("K", torch.as_tensor(K, dtype=torch.float32))
        self.cfg = cfg
        self.pitch = torch.nn.Parameter(torch.tensor(float(pitch)), requires_grad=cfg.fit_tilt)
        self.roll = torch.nn.Parameter(torch.zeros(()), requires_grad=cfg.fit_tilt)

    def forward(self, rel: torch.Tensor, c: Correspondences, idx: slice) -> dict[str, torch.Tensor]:
        """``rel`` (P, 6) predicted poses of the pairs ``idx``."""
        T = pose_to_matrix(rel)
        s = self.cfg.robust_px
        w = c.w[idx]
        out = {"epipolar": (cauchy(sampson_px(T, c.p1[idx], c.p2[idx], self.K), s) * w).sum() / w.sum().clamp_min(1)}
        if self.cfg.camera_height is not None:
            rw = c.rw[idx]
            r = road_px(T, c.r1[idx], c.r2[idx], self.K, road_normal(self.pitch, self.roll), self.cfg.camera_height)
            out["road"] = (cauchy(r, s) * rw).sum() / rw.sum().clamp_min(1)
        return out


def adapt(model, c: Correspondences, K: np.ndarray, cfg: AdaptConfig, progress: bool = True) -> dict:
    """Fine-tune ``model``'s regressor in place on ``c``; returns the log (losses before and after,
    the fitted road tilt)."""
    from tqdm import tqdm

    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    head = model.regressor
    c = c.to(next(head.parameters()).device)
    start = [p.detach().clone() for p in head.parameters()]
    pitch, tilt = None, {}
    if cfg.road_tilt == "travel" and cfg.camera_height is not None:
        pitch = travel_pitch(c.p1.cpu().numpy(), c.p2.cpu().numpy(), c.w.cpu().numpy(), K)
        tilt = {"travel_pitch_deg": None if pitch is None else round(float(np.degrees(pitch)), 3)}
    losses = PoseLosses(K, cfg, pitch or 0.0).to(c.features.device)
    n = len(c.features)
    with torch.no_grad():
        rel0 = head(c.features[None])[0][0]
    speed0 = rel0[:, :3].norm(dim=-1)

    def objective(idx: slice, rel: torch.Tensor) -> tuple[torch.Tensor, dict]:
        terms = losses(rel, c, idx)
        total = terms["epipolar"] + cfg.road_weight * terms.get("road", 0.0)
        if "road" not in terms:
            terms["speed"] = ((rel[:, :3].norm(dim=-1) - speed0[idx]) ** 2).mean()
            total = total + cfg.speed_weight * terms["speed"]
        return total, terms

    def whole() -> dict:
        with torch.no_grad():
            rel = head(c.features[None])[0][0]
            total, terms = objective(slice(0, n), rel)
        return {"total": float(total), **{k: float(v) for k, v in terms.items()}}

    before = whole()
    opt = torch.optim.Adam([{"params": list(head.parameters()), "lr": cfg.lr}, {"params": list(losses.parameters()), "lr": 10 * cfg.lr}])
    was_training = head.training
    head.eval()  # no dropout: the objective, not a regulariser, shapes the poses
    steps = cfg.steps_for(n)
    for _ in tqdm(range(steps), desc="adapt", unit="step", disable=not progress, mininterval=1.0):
        s = 0 if n <= cfg.segment else int(rng.integers(0, n - cfg.segment + 1))
        idx = slice(s, min(n, s + cfg.segment))
        rel = head(c.features[idx][None])[0][0]
        total, _ = objective(idx, rel)
        pull = sum(((p - p0) ** 2).sum() for p, p0 in zip(head.parameters(), start))
        opt.zero_grad()
        (total + cfg.anchor * pull).backward()
        opt.step()
    head.train(was_training)
    after = whole()
    aligned = {} if c.road_aligned is None else {"road_aligned_share": round(c.road_aligned, 4)}
    return {"config": asdict(cfg), "pairs": n, "steps": steps, "flow_consistent_share": round(c.consistent, 4), **aligned, **tilt,
            "loss_before": before, "loss_after": after,
            "road_pitch_deg": float(np.degrees(losses.pitch.item())), "road_roll_deg": float(np.degrees(losses.roll.item()))}


@torch.no_grad()
def head_relative(model, features: torch.Tensor) -> np.ndarray:
    """(N-1, 6) relative poses of the LSTM and regressor on the cascade's features (N-1, F) of a
    whole clip: what :func:`clvo.training.predict.predict_relative` gives on its frames, without
    running the cascade again (adaptation leaves the cascade's features as they were)."""
    head = model.regressor
    was_training = head.training
    head.eval()
    rel = head(features[None].to(next(head.parameters()).device))[0][0]
    head.train(was_training)
    return rel.cpu().double().numpy()


def load_frames(checkpoint, rec, cfg: AdaptConfig, device: str = "cpu") -> dict:
    """``checkpoint`` loaded on ``device`` and the Recording ``rec``'s frames as the adaptation reads
    them (undistorted and cropped as it says, then fitted to the model's input as its training
    fitted them; in grey at ``cfg.fine_scale`` x that size for DIS), with the intrinsics at the
    model's input and what the model's field of view and exposure do to them, said for a user."""
    import cv2

    from ..recordings.convert import FramePipeline
    from ..recordings.frames import FrameSpec, exposure_note, fov_note, model_input
    from ..training.checkpoint import load_trained

    model, norm, train_cfg = load_trained(checkpoint, device)
    spec = FrameSpec.of(train_cfg)
    H, W = spec.height, spec.width
    pipe = FramePipeline(rec.camera, rec.crop)
    K = spec.camera(pipe.camera).K
    frames, fine, exposure = [], [], None
    for name, img in rec.frames.frames():
        img = pipe(name, img)
        if not frames:
            exposure = exposure_note(spec, img, pipe.camera.K)
        frames.append(model_input(img, spec, pipe.camera.K))
        if cfg.flow == "dis":
            img = spec.fitted(img, pipe.camera.K)
            g = np.ascontiguousarray(img) if img.ndim == 2 else cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
            fine.append(cv2.resize(g, (W * cfg.fine_scale, H * cfg.fine_scale), interpolation=cv2.INTER_AREA))
    frames = np.stack(frames)
    if len(frames) < 3:
        raise ValueError(f"{rec.source}: {len(frames)} frames; adaptation needs at least 3")
    return {"model": model, "normalizer": norm, "K": K, "frames": frames, "fine": np.stack(fine) if fine else None,
            "fov_note": fov_note(spec, pipe.camera), "exposure_note": exposure}


def adapt_recording(checkpoint, rec, cfg: AdaptConfig, progress: bool = True, device: str = "cpu") -> dict:
    """Load ``checkpoint`` on ``device`` (:func:`clvo.models.device.resolve_device`), adapt it on the
    Recording ``rec`` (:func:`load_frames`), and return the model, its normaliser, the relative poses
    before and after (N-1, 6) and the log. ``rec``'s poses are not read."""
    import time

    from ..training.predict import predict_relative

    d = load_frames(checkpoint, rec, cfg, device)
    model, norm, K, frames = d["model"], d["normalizer"], d["K"], d["frames"]
    t0 = time.time()
    before = predict_relative(model, frames, norm) if cfg.cascade_steps else None  # the cascade changes below
    cascade = adapt_cascade(model, frames, norm, cfg, progress=progress)
    c = correspondences(model, frames, norm, K, cfg, d["fine"])
    if before is None:
        before = head_relative(model, c.features)
    log = adapt(model, c, K, cfg, progress=progress)
    if cascade:
        log["cascade"] = cascade
    after = head_relative(model, c.features)
    log.update(wall_s=round(time.time() - t0, 1), source=str(rec.source), checkpoint=str(checkpoint), frames=len(frames),
               device=str(next(model.parameters()).device),
               intrinsics_at_model_size=[round(float(v), 4) for v in (K[0, 0], K[1, 1], K[0, 2], K[1, 2])], field_of_view=d["fov_note"],
               exposure=d["exposure_note"])
    return {"model": model, "normalizer": norm, "before": before, "after": after, "log": log}
