"""Which flow scores without labels agree with the flow's true error: on rendered pairs whose flow
is known, each method's end-point error beside the label-free scores (photometric and census error
after warping) and the road score that needs poses instead of labels (``clvo flow-eval --unlabeled
--camera-height``: the lane ahead against the flow the true motion gives a flat road); then the
same scores on the shared real KITTI clips, where only the last two can be had.

Rendered sets: README's ``runs/flow-test`` commands (rendered here where missing, about a minute),
sequences 00-07 of each at 64x192, each sequence's camera height from its manifest. Real: KITTI 06
and 01 of ../shared/data/kitti_mini at the shipped model's input (KITTI's camera 1.65 m up).
Methods: the committed prior's three stages, the shipped model's cascade (FlowNet2-CS: the flow its
pose head reads), OpenCV DIS (medium) and Farneback, zero flow, and on renders the truth; on the
real clips also the road correspondences ``clvo adapt`` scales its poses with (its defaults, the
road aligned on its pixels, and DIS's road flow without the alignment), scored on their points that
lie on the lane ahead. Last, the shipped model's path-length ratio beside its cascade's road flow
ratio on the rendered validation replays (``adapt_validation.py``'s, rendered here where missing)
and on the real clips: their quotient, the pose head's gain, says whether the head reads the speed
its own flow of the road shows.

Run: .venv/bin/python benchmarks/flow_measures.py   (about 3 min here)
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "kitti_mini"
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402

RENDERS = {  # README, "Fine-tuned on the randomized look": the flow-test sets
    "slow, plain look": ["--preset", "demo", "--seed", "900", "--frames", "40", "--flow"],
    "slow, randomized look": ["--preset", "randomized", "--seed", "920", "--frames", "40", "--flow"],
    "fast, plain look": ["--preset", "flow", "--seed", "910", "--frames", "40"],
    "fast, randomized look": ["--preset", "flow", "--look", "randomized", "--seed", "930", "--frames", "40"],
}
FOLDERS = dict(zip(RENDERS, ["slow-plain", "slow-rand", "fast-plain", "fast-rand"]))
SEQUENCES = [f"{i:02d}" for i in range(8)]
KITTI_CAMERA_HEIGHT = 1.65


def cascade_flow(model, first, second, chunk: int = 32) -> np.ndarray:
    """(N, H, W, 2) flow of a CL-VO model's cascade from normalised frames ``first`` to ``second``
    (N, 3, H, W), a chunk at a time."""
    import torch

    with torch.no_grad():
        flow = torch.cat([model.cascade_flow(torch.cat([first[i : i + chunk], second[i : i + chunk]], 1)) for i in range(0, len(first), chunk)])
    return flow.permute(0, 2, 3, 1).numpy()


def method_flows(images: np.ndarray, prior, shipped, normalizer) -> dict[str, np.ndarray]:
    """{method: (N, H, W, 2) flow} of pairs (N, 2, H, W, 3) uint8 RGB."""

    from clvo.baselines.optical_flow import CLASSICAL
    from clvo.training.flow_eval import network_flows

    flows = {f"committed prior, {k}": v for k, v in network_flows(prior, images).items()}
    flows["shipped model's cascade (FlowNet2-CS)"] = cascade_flow(shipped, normalizer(images[:, 0]), normalizer(images[:, 1]))
    for name, fn in CLASSICAL.items():
        flows[f"OpenCV {name}"] = np.stack([fn(a, b) for a, b in images])
    flows["zero flow"] = np.zeros(images.shape[:1] + images.shape[2:4] + (2,), np.float32)
    return flows


def label_free(images: np.ndarray, flow: np.ndarray) -> dict:
    import cv2

    from clvo.evaluation.flow import unlabeled_errors_of_pairs

    grey = np.stack([[cv2.cvtColor(np.ascontiguousarray(f), cv2.COLOR_RGB2GRAY) for f in p] for p in images])
    return unlabeled_errors_of_pairs(grey[:, 0], grey[:, 1], flow, np.zeros_like(flow))


def rendered_rows(name: str, prior, shipped, normalizer) -> list[list[str]]:
    from clvo.evaluation.flow import flow_errors
    from clvo.evaluation.road_flow import road_flow_scores, road_pairs
    from clvo.recordings.frames import FrameSpec
    from clvo.recordings.readers.kitti import find_sequence, sequence_camera
    from clvo.training.flow_pairs import load_flow_pairs

    root = ROOT / "runs" / "flow-test" / FOLDERS[name]
    if not (root / "manifest.json").is_file():
        subprocess.run([str(ROOT / ".venv" / "bin" / "clvo"), "synth", *RENDERS[name], "--out", str(root), "--no-progress"], check=True)
    looks = json.loads((root / "manifest.json").read_text())["sequences"]
    pairs = load_flow_pairs(root, SEQUENCES, 64, 192, None, False, 0)
    images, truth, valid = np.asarray(pairs.images), np.asarray(pairs.flow), np.asarray(pairs.valid)
    roads, lanes = [], []
    for s in SEQUENCES:
        files = find_sequence(root, s)
        K = FrameSpec(64, 192).camera(sequence_camera(files)).K
        r, m = road_pairs(K, files.poses, [k for n, k in pairs.index if n == s], (64, 192),
                          looks[s].get("look", {}).get("height_m", KITTI_CAMERA_HEIGHT))
        roads.append(r)
        lanes.append(m)
    roads, lanes = np.concatenate(roads), np.concatenate(lanes) & valid
    flows = {"truth": truth, **method_flows(images, prior, shipped, normalizer)}
    rows = []
    for method, flow in flows.items():
        lf, road, true_lane = label_free(images, flow), road_flow_scores(flow, roads, lanes), road_flow_scores(flow, truth, lanes)
        rows.append([name, method, f"{flow_errors(flow, truth, valid)['epe']:.3f}", f"{lf['photometric']:.4f}", f"{lf['census']:.4f}",
                     f"{true_lane['epe']:.3f} / {true_lane['ratio']:.3f}", f"{road['epe']:.3f} / {road['ratio']:.3f}"])
    return rows


def real_rows(prior, shipped, normalizer, config) -> list[list[str]]:
    from clvo.evaluation.road_flow import pose_pitch, road_flow_scores, road_pairs
    from clvo.recordings.frames import FrameSpec, load_frame
    from clvo.recordings.readers.kitti import find_sequence, sequence_camera

    rows = []
    spec = FrameSpec.of(config)
    for s in ("06", "01"):
        files = find_sequence(REAL, s)
        cam = sequence_camera(files)
        frames = np.stack([load_frame(p, spec, cam.K) for p in files.images])
        images = np.stack([frames[:-1], frames[1:]], 1)
        roads, lanes = road_pairs(spec.camera(cam).K, files.poses, list(range(len(images))), frames.shape[1:3], KITTI_CAMERA_HEIGHT)
        pitch = np.degrees(pose_pitch(files.poses))
        for method, flow in method_flows(images, prior, shipped, normalizer).items():
            lf, road = label_free(images, flow), road_flow_scores(flow, roads, lanes)
            rows.append([f"KITTI {s} (pitch {pitch:.2f} deg)", method, f"{lf['photometric']:.4f}", f"{lf['census']:.4f}",
                         f"{road['epe']:.3f}", f"{road['ratio']:.3f}"])
        lane = lanes.any(0)
        for method, (est, road_points) in adapt_road_rows(files, spec.camera(cam).K, lane):
            r = road_flow_scores(est[:, None, None], road_points[:, None, None], np.ones((len(est), 1, 1), bool))
            rows.append([f"KITTI {s} (pitch {pitch:.2f} deg)", f"{method}, {r['pixels']} points", "", "", f"{r['epe']:.3f}",
                         f"{r['ratio']:.3f}"])
    return rows


def adapt_road_rows(files, spec_K: np.ndarray, lane: np.ndarray) -> list[tuple[str, tuple[np.ndarray, np.ndarray]]]:
    """The road correspondences of ``clvo adapt`` (shipped model, default settings, and without
    ``road_align``) on one real clip: (label, (their flow, the road model's flow)) at their points
    inside the lane ahead, (M, 2) each."""
    from clvo.adaptation.adapt import correspondences, load_frames
    from clvo.adaptation.config import config_from_overrides
    from clvo.evaluation.road_flow import motion_homography, pose_pitch
    from clvo.recordings.readers import read_kitti

    rec = read_kitti(REAL, files.name, "auto")
    pitch = pose_pitch(files.poses)
    rows = []
    for label, overrides in (("clvo adapt's road term (aligned on the road's pixels, its default)", []),
                             ("clvo adapt's road term without road_align (DIS's road flow)", ["road_align=false"])):
        cfg = config_from_overrides(overrides)
        d = load_frames(str(ROOT / "weights" / "clvo_tiny_synth.ckpt"), rec, cfg)
        c = correspondences(d["model"], d["frames"], d["normalizer"], d["K"], cfg, d["fine"])
        est, road = [], []
        for k in range(len(c.r1)):
            keep = c.rw[k].numpy() > 0
            p1, p2 = c.r1[k].numpy()[keep].astype(np.float64), c.r2[k].numpy()[keep].astype(np.float64)
            on_lane = lane[np.clip(np.round(p1[:, 1]).astype(int), 0, lane.shape[0] - 1), np.clip(np.round(p1[:, 0]).astype(int), 0, lane.shape[1] - 1)]
            Hm = motion_homography(spec_K, np.linalg.inv(files.poses[k]) @ files.poses[k + 1], KITTI_CAMERA_HEIGHT, pitch)
            x = np.c_[p1[on_lane], np.ones(on_lane.sum())] @ Hm.T
            est.append(p2[on_lane] - p1[on_lane])
            road.append(x[:, :2] / x[:, 2:] - p1[on_lane])
        rows.append((label, (np.concatenate(est), np.concatenate(road))))
    return rows


def head_gain_rows(recs: dict, heights: dict) -> list[list[str]]:
    """Per recording: the shipped model's path ratio, its cascade's road flow ratio (the first 160
    frames) and their quotient."""

    from clvo.adaptation.adapt import load_frames
    from clvo.adaptation.config import config_from_overrides
    from clvo.cli.adapt import trajectory_scores
    from clvo.evaluation.road_flow import road_flow_scores, road_pairs
    from clvo.training.predict import predict_relative, trajectory_from_relative

    rows = []
    for name, rec in recs.items():
        d = load_frames(str(ROOT / "weights" / "clvo_tiny_synth.ckpt"), rec, config_from_overrides(["flow=cascade"]))
        frames, poses = d["frames"][:160], rec.poses[:160]
        path = trajectory_scores(poses, trajectory_from_relative(predict_relative(d["model"], frames, d["normalizer"])))["path_length_ratio"]
        x = d["normalizer"](frames)
        roads, lanes = road_pairs(d["K"], poses, list(range(len(frames) - 1)), frames.shape[1:3], heights[name])
        road = road_flow_scores(cascade_flow(d["model"], x[:-1], x[1:]), roads, lanes)["ratio"]
        rows.append([name, f"{path:.3f}", f"{road:.3f}", f"{path / road:.2f}"])
    return rows


def main() -> None:
    import torch

    from clvo.models.checkpoints import load_flownet2
    from clvo.training.checkpoint import load_trained

    torch.set_num_threads(2)
    prior = load_flownet2(str(ROOT / "weights" / "flownet2css_tiny_synth.pth.tar"))
    shipped, normalizer, config = load_trained(str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    rows = [r for name in RENDERS for r in rendered_rows(name, prior, shipped, normalizer)]
    print_table("rendered pairs at 64x192 (8 sequences of 40 frames each): the true error beside the scores without labels",
                ["pairs", "flow", "EPE (px)", "photometric error", "census error", "lane ahead vs truth: EPE / ratio",
                 "lane ahead vs the road model: EPE / ratio"], rows)
    if REAL.is_dir():
        print_table("real KITTI clips (50 pairs each) at the shipped model's input, camera 1.65 m over a flat road",
                    ["clip", "flow", "photometric error", "census error", "road EPE (px)", "road flow ratio"],
                    real_rows(prior, shipped, normalizer, config))
    else:
        print(f"{REAL} is missing: no real rows (the shared clips live in ../shared/data/kitti_mini)")
    from adapt_validation import render

    from clvo.recordings.readers import read_kitti

    data = ROOT / "runs" / "adapt-val"
    names = render(data, 160)
    recs = {f"validation replay {n}": read_kitti(data / n, n, "auto") for n in names}
    heights = {f"validation replay {n}": json.loads((data / n / "manifest.json").read_text())["sequences"][n]["look"]["height_m"] for n in names}
    if REAL.is_dir():
        for n in ("06", "01"):
            recs[f"real KITTI {n}"] = read_kitti(REAL, n, "auto")
            heights[f"real KITTI {n}"] = KITTI_CAMERA_HEIGHT
    print_table("the shipped model's pose head against its own cascade's reading of the road (first 160 frames)",
                ["recording", "path-length ratio", "cascade's road flow ratio", "head gain"], head_gain_rows(recs, heights))


if __name__ == "__main__":
    main()
