"""Flow accuracy of a FlowNet2 checkpoint, stage by stage, beside zero flow, OpenCV DIS and
Farneback on the same pairs at the same resolution (``clvo flow-eval``, benchmarks/bench_flow)."""

import time

import numpy as np
import torch

from ..baselines.optical_flow import CLASSICAL
from ..evaluation.flow import flow_errors
from ..models.flownet import FlowNet2C, FlowNet2CS, FlowNet2S, nvidia_normalize
from .flow_pairs import FlowPairSet

STAGE_NAMES = {FlowNet2C: ["FlowNet2-C"], FlowNet2S: ["FlowNet2-S"]}


def stage_names(model) -> list[str]:
    if isinstance(model, FlowNet2CS):
        return ["FlowNet2-C", "FlowNet2-CS", "FlowNet2-CSS"][: model.stages + 1]
    return STAGE_NAMES[type(model)]


@torch.no_grad()
def network_flows(model, images: np.ndarray, batch: int = 16) -> dict[str, np.ndarray]:
    """(N, 2, H, W, 3) uint8 pairs -> {stage name: (N, H, W, 2) flow}."""
    names = stage_names(model)
    out = {n: [] for n in names}
    device = next(model.parameters()).device
    for s in range(0, len(images), batch):
        x = torch.from_numpy(np.asarray(images[s : s + batch], np.float32)).permute(0, 4, 1, 2, 3).to(device)
        if isinstance(model, FlowNet2CS):
            flows = model.flows(nvidia_normalize(x))
        else:
            flows = [model(x)]
        for n, f in zip(names, flows):
            out[n].append(f.permute(0, 2, 3, 1).cpu().numpy())
    return {n: np.concatenate(v) for n, v in out.items()}


def evaluate_flow(model, pairs: FlowPairSet, classical: bool = True) -> tuple[dict, dict, dict]:
    """({method: metrics}, {method: seconds per pair}, {method: flows}) over every pair."""
    gt, valid = np.asarray(pairs.flow), np.asarray(pairs.valid)
    results, seconds, flows = {}, {}, {}
    results["zero flow"] = flow_errors(np.zeros_like(gt), gt, valid)
    if model is not None:
        t = time.perf_counter()
        flows.update(network_flows(model, pairs.images))
        per = (time.perf_counter() - t) / len(pairs)
        for name in stage_names(model):
            results[name] = flow_errors(flows[name], gt, valid)
            seconds[name] = per
    if classical:
        for name, fn in CLASSICAL.items():
            t = time.perf_counter()
            est = np.stack([fn(pairs.images[i, 0], pairs.images[i, 1]) for i in range(len(pairs))])
            seconds[name] = (time.perf_counter() - t) / len(pairs)
            flows[name] = est
            results[name] = flow_errors(est, gt, valid)
    return results, seconds, flows


def evaluate_unlabeled(model, images: np.ndarray, road: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[dict, dict]:
    """({method: label-free errors}, {method: seconds per pair}) of consecutive-frame pairs
    (N, 2, H, W, 3) uint8 RGB without flow ground truth (real frames): photometric and census
    error after warping and the forward-backward consistent share, for zero flow, every stage and
    the classical methods; with ``road``, the road's flow under the true motion and its mask (N, H,
    W, 2) and (N, H, W) (:func:`clvo.evaluation.road_flow.road_pairs`), also ``road_epe``,
    ``road_ratio`` and ``road_pixels`` (:func:`clvo.evaluation.road_flow.road_flow_scores`)."""
    import cv2

    from ..evaluation.flow import unlabeled_errors_of_pairs

    images = np.asarray(images)
    grey = np.stack([[cv2.cvtColor(np.ascontiguousarray(p), cv2.COLOR_RGB2GRAY) for p in pair] for pair in images])
    forward, backward, seconds = {}, {}, {}
    zero = np.zeros(images.shape[:1] + images.shape[2:4] + (2,), np.float32)
    forward["zero flow"], backward["zero flow"] = zero, zero
    if model is not None:
        t = time.perf_counter()
        forward.update(network_flows(model, images))
        seconds.update({n: (time.perf_counter() - t) / len(images) for n in stage_names(model)})
        backward.update(network_flows(model, np.ascontiguousarray(images[:, ::-1])))
    for name, fn in CLASSICAL.items():
        t = time.perf_counter()
        forward[name] = np.stack([fn(a, b) for a, b in images])
        seconds[name] = (time.perf_counter() - t) / len(images)
        backward[name] = np.stack([fn(b, a) for a, b in images])
    results = {name: unlabeled_errors_of_pairs(grey[:, 0], grey[:, 1], forward[name], backward[name]) for name in forward}
    if road is not None:
        from ..evaluation.road_flow import road_flow_scores

        for name, flow in forward.items():
            r = road_flow_scores(flow, *road)
            results[name].update(road_epe=r["epe"], road_ratio=r["ratio"], road_pixels=r["pixels"])
    return results, seconds
