"""Losses that train optical flow without labels, as unsupervised flow methods do (UnFlow, Meister
et al. 2018; DDFlow and ARFlow after them): the census error of the first image against the second
warped back by the flow (here the second image's census signature is warped, where those methods
take the census of the warped image), over the pixels that land inside the image (optionally only
where the flow passes the forward-backward check, UnFlow's occlusion mask), and an edge-aware
smoothness, and optionally a photometric term (the mean absolute grey difference, as ARFlow and
the self-supervised depth methods add beside a structural term).

The census transform compares each pixel with its neighbours, so the loss does not change under
the brightness and contrast changes of real cameras (exposure, vignetting) that a photometric
difference would score.
"""

import torch
import torch.nn.functional as F

from ..evaluation.flow import forward_backward_ok
from ..models.ops import warp


def soft_census(grey: torch.Tensor, radius: int = 3) -> torch.Tensor:
    """(B, (2r+1)^2, H, W) differentiable census signature of grey images (B, 1, H, W) in [0, 1]:
    each neighbour's difference from the centre in grey levels through d / sqrt(0.81 + d^2), a soft
    sign that saturates beyond a level or two (edges replicated)."""
    k = 2 * radius + 1
    grey = 255.0 * grey
    patches = F.unfold(F.pad(grey, (radius,) * 4, mode="replicate"), k).view(grey.shape[0], k * k, *grey.shape[2:])
    d = patches - grey
    return d / torch.sqrt(0.81 + d * d)


def census_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """(B, 1, H, W) robust distance of two soft census signatures, about the share of differing bits."""
    d = (a - b) ** 2
    return (d / (0.1 + d)).mean(1, keepdim=True)


def inside(flow: torch.Tensor) -> torch.Tensor:
    """(B, 1, H, W) whether each pixel's flow lands inside the image."""
    H, W = flow.shape[2:]
    v = torch.arange(H, dtype=flow.dtype, device=flow.device).view(1, H, 1)
    u = torch.arange(W, dtype=flow.dtype, device=flow.device).view(1, 1, W)
    x, y = u + flow[:, 0], v + flow[:, 1]
    return ((x >= 0) & (x <= W - 1) & (y >= 0) & (y <= H - 1)).unsqueeze(1)


def visible(fw: torch.Tensor, bw: torch.Tensor, check: bool = True) -> torch.Tensor:
    """(B, 1, H, W) float mask of the pixels whose forward flow (B, 2, H, W) lands inside the image
    and (``check``) passes the forward-backward check against the backward flow; no gradient."""
    with torch.no_grad():
        ok = inside(fw)
        if check:
            bw_at = warp(bw, fw)
            ok = ok & forward_backward_ok(fw.permute(0, 2, 3, 1), bw_at.permute(0, 2, 3, 1)).unsqueeze(1)
        return ok.to(fw.dtype)


def smoothness(flow: torch.Tensor, grey: torch.Tensor, edge: float = 10.0) -> torch.Tensor:
    """(B,) mean first-order edge-aware smoothness: |grad flow| weighted by exp(-edge |grad I|), so
    that the flow may jump where the image does (object boundaries)."""
    def grads(x):
        return x[..., :, 1:] - x[..., :, :-1], x[..., 1:, :] - x[..., :-1, :]

    (fx, fy), (ix, iy) = grads(flow), grads(grey)
    sx = (fx.abs().sum(1, keepdim=True) * torch.exp(-edge * ix.abs())).mean((1, 2, 3))
    sy = (fy.abs().sum(1, keepdim=True) * torch.exp(-edge * iy.abs())).mean((1, 2, 3))
    return sx + sy


def photometric(grey1: torch.Tensor, warped: torch.Tensor) -> torch.Tensor:
    """(B, 1, H, W) absolute grey difference, smoothed at zero (sqrt(d^2 + 1e-6)) for its gradient."""
    return torch.sqrt((grey1 - warped) ** 2 + 1e-6)


def unsupervised_flow_loss(grey1: torch.Tensor, grey2: torch.Tensor, fw: torch.Tensor, bw: torch.Tensor,
                           smooth_weight: float, occlusion: bool = False, photo_weight: float = 0.0) -> tuple[torch.Tensor, dict]:
    """The loss of forward and backward flows (B, 2, H, W) between grey images (B, 1, H, W) in
    [0, 1]: the census error over visible pixels (landing inside the other image and, with
    ``occlusion``, forward-backward consistent), both ways, plus ``photo_weight`` times the
    photometric error over the same pixels and ``smooth_weight`` times the smoothness; with its
    terms and the visible share."""
    c1, c2 = soft_census(grey1), soft_census(grey2)
    terms = {"census": 0.0, "photo": 0.0, "smooth": 0.0, "visible": 0.0}
    for flow, back, ca, cb, ga, gb in ((fw, bw, c1, c2, grey1, grey2), (bw, fw, c2, c1, grey2, grey1)):
        m = visible(flow, back, occlusion)
        n = m.sum().clamp_min(1.0)
        terms["census"] = terms["census"] + (census_distance(ca, warp(cb, flow)) * m).sum() / n / 2
        terms["photo"] = terms["photo"] + (photometric(ga, warp(gb, flow)) * m).sum() / n / 2
        terms["smooth"] = terms["smooth"] + smoothness(flow, ga).mean() / 2
        terms["visible"] = terms["visible"] + float(m.mean()) / 2
    return terms["census"] + photo_weight * terms["photo"] + smooth_weight * terms["smooth"], terms
