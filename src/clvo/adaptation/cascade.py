"""Fine-tune CL-VO's cascade on a camera's own frames without labels, before its pose head adapts.

FlowNet2-C and the first FlowNet2-S stage (whose flow the last stage warps the second image by)
are trained on random pairs of the clip with the census loss, forwards and backwards, over the
pixels that land inside the other image (``flow_losses``), plus a photometric term over the same
pixels (``photo_weight``, 3 as chosen on the validation replays). Options, off by default as
chosen there: only forward-backward consistent pixels (``cascade_occlusion``), an edge-aware
smoothness (``smooth_weight``), a pull of every weight to the checkpoint's
(``cascade_anchor``, L2-SP). The last stage's encoder, which the LSTM reads, is not trained: no
flow of it reaches a loss (CL-VO keeps no decoder there), and the pose head adapts afterwards to
the features the new flow gives.
"""

import numpy as np
import torch

from .config import AdaptConfig
from .flow_losses import unsupervised_flow_loss


def _grey(frames: np.ndarray) -> torch.Tensor:
    """(N, 1, H, W) grey in [0, 1] of (N, H, W, 3) uint8 frames."""
    return torch.from_numpy(np.ascontiguousarray(frames)).float().mean(-1, keepdim=True).permute(0, 3, 1, 2) / 255.0


def _loss(model, x: torch.Tensor, grey: torch.Tensor, idx: np.ndarray, cfg: AdaptConfig):
    """The unsupervised flow loss of the pairs (idx, idx + 1), both ways in one batch."""
    a, b = x[idx], x[idx + 1]
    fw, bw = model.cascade_flow(torch.cat([torch.cat([a, b], 1), torch.cat([b, a], 1)])).chunk(2)
    return unsupervised_flow_loss(grey[idx], grey[idx + 1], fw, bw, cfg.smooth_weight, cfg.cascade_occlusion, cfg.photo_weight)


@torch.no_grad()
def clip_flow_loss(model, x: torch.Tensor, grey: torch.Tensor, cfg: AdaptConfig, chunk: int = 16) -> dict:
    """The census, photometric and smoothness terms and the visible share over every consecutive pair, averaged."""
    n, sums = len(x) - 1, {}
    for s in range(0, n, chunk):
        idx = np.arange(s, min(n, s + chunk))
        _, terms = _loss(model, x, grey, idx, cfg)
        for k, v in terms.items():
            sums[k] = sums.get(k, 0.0) + float(v) * len(idx)
    return {k: round(v / n, 5) for k, v in sums.items()}


def adapt_cascade(model, frames: np.ndarray, normalizer, cfg: AdaptConfig, progress: bool = True) -> dict:
    """Fine-tune ``model``'s FlowNet2-C and -S1 in place for ``cfg.cascade_steps`` steps of
    ``cfg.cascade_pairs`` random pairs of ``frames`` (N, H, W, 3) uint8 at the model's size; returns
    the log (the clip's flow loss before and after). Nothing happens at 0 steps."""
    from tqdm import tqdm

    if not cfg.cascade_steps:
        return {}
    if not hasattr(model, "cascade_flow"):
        raise ValueError("the cascade adapts only in a CL-VO checkpoint (DeepVO has no flow)")
    device = next(model.parameters()).device
    x, grey = normalizer(frames).to(device), _grey(frames).to(device)
    params = [p for m in (model.flownetc, model.flownets_1) for p in m.parameters()]
    trainable = [p.requires_grad for p in params]
    start = [p.detach().clone() for p in params]
    was_training = model.training
    model.eval()
    before = clip_flow_loss(model, x, grey, cfg)
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    opt = torch.optim.Adam(params, lr=cfg.cascade_lr)
    n = len(frames) - 1
    try:
        for p in params:
            p.requires_grad_(True)
        for _ in tqdm(range(cfg.cascade_steps), desc="adapt cascade", unit="step", disable=not progress, mininterval=1.0):
            idx = rng.choice(n, size=min(cfg.cascade_pairs, n), replace=False)
            loss, _ = _loss(model, x, grey, idx, cfg)
            if cfg.cascade_anchor:
                loss = loss + cfg.cascade_anchor * sum(((p - p0) ** 2).sum() for p, p0 in zip(params, start))
            opt.zero_grad()
            loss.backward()
            opt.step()
    finally:
        for p, t in zip(params, trainable):
            p.requires_grad_(t)
            p.grad = None
        model.train(was_training)
    model.eval()
    after = clip_flow_loss(model, x, grey, cfg)
    model.train(was_training)
    return {"steps": cfg.cascade_steps, "loss_before": before, "loss_after": after}
