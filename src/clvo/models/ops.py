"""FlowNet2's three CUDA operations, in pure PyTorch: correlation, warping and channel norm.

Semantics follow NVIDIA's kernels (docs/design.md, FlowNet2 compatibility):
correlation with zero padding, kernel 1, displacements -d..d in steps of ``stride2``, the mean
over feature channels, channel index (dy/s + r) * (2r + 1) + (dx/s + r); backward warping by
bilinear sampling with border replication (= ``grid_sample(border, align_corners=True)``); and
the per-pixel L2 norm over channels.
"""

import torch
import torch.nn.functional as F

ALLPAIRS_MAX_POSITIONS = 4096


def _offsets(max_displacement: int, stride2: int, device) -> torch.Tensor:
    r = max_displacement // stride2
    d = torch.arange(-r, r + 1, device=device) * stride2
    dy, dx = torch.meshgrid(d, d, indexing="ij")
    return torch.stack([dy.reshape(-1), dx.reshape(-1)], 1)  # (K, 2), dy the slow index


def correlation_allpairs(f1: torch.Tensor, f2: torch.Tensor, max_displacement: int = 20, stride2: int = 2) -> torch.Tensor:
    """All-pairs dot products by one batched matmul, then a gather of the wanted displacements.

    Fast (BLAS), but holds an (H W)^2 matrix per sample: for small feature maps.
    """
    B, C, H, W = f1.shape
    off = _offsets(max_displacement, stride2, f1.device)
    full = torch.bmm(f1.flatten(2).transpose(1, 2), f2.flatten(2)) * (1.0 / C)  # (B, HW, HW)
    ys = torch.arange(H, device=f1.device).view(H, 1, 1)
    xs = torch.arange(W, device=f1.device).view(1, W, 1)
    qy, qx = ys + off[:, 0], xs + off[:, 1]  # (H, W, K)
    valid = (qy >= 0) & (qy < H) & (qx >= 0) & (qx < W)
    idx = (qy.clamp(0, H - 1) * W + qx.clamp(0, W - 1)).reshape(1, H * W, -1)
    out = torch.gather(full, 2, idx.expand(B, -1, -1)) * valid.reshape(1, H * W, -1).to(f1.dtype)
    return out.transpose(1, 2).reshape(B, -1, H, W)


def correlation_rows(f1: torch.Tensor, f2: torch.Tensor, max_displacement: int = 20, stride2: int = 2) -> torch.Tensor:
    """Row-banded products: each row of f1 against the 2 d / s + 1 rows of f2 it can reach, all
    in one batched matmul, then a gather of the wanted column displacements.

    Memory (H W) x W x (2 d / s + 1) grows with the image's area, not its square as all-pairs'
    does; for large feature maps, with no Python loop over displacements.
    """
    B, C, H, W = f1.shape
    r = max_displacement // stride2
    P = r * stride2
    f2p = F.pad(f2, (0, 0, P, P))  # zero rows above and below: out-of-image rows correlate to 0
    reach = f2p.unfold(2, 2 * P + 1, 1)[..., ::stride2]  # (B, C, H, W, Ky): row y + dy of f2
    prod = torch.matmul(f1.permute(0, 2, 3, 1).unsqueeze(2), reach.permute(0, 2, 4, 1, 3))  # (B, H, Ky, W, W)
    dx = torch.arange(-r, r + 1, device=f1.device) * stride2
    qx = torch.arange(W, device=f1.device).view(W, 1) + dx  # (W, Kx)
    valid = ((qx >= 0) & (qx < W)).to(f1.dtype)
    out = torch.gather(prod, 4, qx.clamp(0, W - 1).expand(B, H, 2 * r + 1, W, 2 * r + 1)) * valid
    return out.permute(0, 2, 4, 1, 3).reshape(B, (2 * r + 1) ** 2, H, W) * (1.0 / C)


class _CorrelationLoop(torch.autograd.Function):
    """One shifted product per displacement, with a hand-written backward: memory stays at a few
    feature maps whatever the feature map size."""

    @staticmethod
    def forward(ctx, f1, f2, max_displacement, stride2):
        B, C, H, W = f1.shape
        P = max_displacement
        f2p = F.pad(f2, (P, P, P, P))
        off = _offsets(max_displacement, stride2, "cpu").tolist()
        out = f1.new_empty(B, len(off), H, W)
        for k, (dy, dx) in enumerate(off):
            out[:, k] = (f1 * f2p[:, :, P + dy : P + dy + H, P + dx : P + dx + W]).sum(1)
        out *= 1.0 / C
        ctx.save_for_backward(f1, f2)
        ctx.geometry = (max_displacement, stride2)
        return out

    @staticmethod
    def backward(ctx, grad):
        f1, f2 = ctx.saved_tensors
        P, stride2 = ctx.geometry
        B, C, H, W = f1.shape
        f2p = F.pad(f2, (P, P, P, P))
        g1 = torch.zeros_like(f1)
        g2p = torch.zeros_like(f2p)
        grad = grad * (1.0 / C)
        for k, (dy, dx) in enumerate(_offsets(P, stride2, "cpu").tolist()):
            gk = grad[:, k : k + 1]
            win = (slice(None), slice(None), slice(P + dy, P + dy + H), slice(P + dx, P + dx + W))
            g1 += gk * f2p[win]
            g2p[win] += gk * f1
        return g1, g2p[:, :, P : P + H, P : P + W], None, None


def correlation_loop(f1: torch.Tensor, f2: torch.Tensor, max_displacement: int = 20, stride2: int = 2) -> torch.Tensor:
    return _CorrelationLoop.apply(f1, f2, max_displacement, stride2)


def correlation(f1: torch.Tensor, f2: torch.Tensor, max_displacement: int = 20, stride2: int = 2, impl: str = "auto") -> torch.Tensor:
    """FlowNetC's correlation layer: (B, C, H, W) x 2 -> (B, (2 d / s + 1)^2, H, W).

    ``impl``: ``allpairs`` (fastest on small maps, memory (H W)^2), ``rows`` (memory H W^2),
    ``loop`` (leanest: a few feature maps, one product per displacement), or ``auto`` (all-pairs up
    to ``ALLPAIRS_MAX_POSITIONS`` positions, rows above; see benchmarks/bench_models.py).
    """
    impls = {"allpairs": correlation_allpairs, "rows": correlation_rows, "loop": correlation_loop}
    if impl == "auto":
        impl = "allpairs" if f1.shape[-2] * f1.shape[-1] <= ALLPAIRS_MAX_POSITIONS else "rows"
    if impl not in impls:
        raise ValueError(f"impl must be auto, {', '.join(impls)}, got {impl!r}")
    return impls[impl](f1, f2, max_displacement, stride2)


def warp(img: torch.Tensor, flow: torch.Tensor) -> torch.Tensor:
    """Backward warp, NVIDIA's Resample2d: out(x, y) = img(x + u, y + v), bilinear.

    The weights come from the unclamped position and the four neighbours are clamped to the
    image (border replication), summed top-left, top-right, bottom-left, bottom-right as the CUDA
    kernel does; equal to ``grid_sample(border, align_corners=True)`` up to float rounding.
    """
    B, C, H, W = img.shape
    ys = torch.arange(H, device=flow.device).view(1, H, 1)
    xs = torch.arange(W, device=flow.device).view(1, 1, W)
    # floor(x + u) = x + floor(u) for integer x: the weights come from the flow's own fraction, not
    # from x + u, whose float32 rounding (ulp(W) / 2, ~3e-5 px at W = 640) would reach the output.
    u0, v0 = torch.floor(flow[:, 0]), torch.floor(flow[:, 1])
    a, b = (flow[:, 0] - u0).unsqueeze(1), (flow[:, 1] - v0).unsqueeze(1)
    x0i, y0i = xs + u0.long(), ys + v0.long()
    x0 = x0i.clamp(0, W - 1)
    x1 = (x0i + 1).clamp(0, W - 1)
    y0 = y0i.clamp(0, H - 1)
    y1 = (y0i + 1).clamp(0, H - 1)
    flat = img.reshape(B, C, H * W)

    def tap(yy, xx):
        return torch.gather(flat, 2, (yy * W + xx).reshape(B, 1, H * W).expand(B, C, H * W)).view(B, C, H, W)

    out = (1 - a) * (1 - b) * tap(y0, x0)
    out = out + a * (1 - b) * tap(y0, x1)
    out = out + (1 - a) * b * tap(y1, x0)
    return out + a * b * tap(y1, x1)


def channel_norm(x: torch.Tensor) -> torch.Tensor:
    """Per-pixel L2 norm over channels, (B, C, H, W) -> (B, 1, H, W); finite gradient at 0."""
    sq = (x * x).sum(1, keepdim=True)
    s = torch.where(sq > 0, sq, torch.ones_like(sq))
    # s * rsqrt(s), not s.sqrt(): on CPU torch.sqrt goes through MKL VML, whose first float32 call
    # in a process was seen to return ~12-bit results on one thread's chunk (rel 3e-4)
    return s * torch.rsqrt(s) * (sq > 0).to(x.dtype)
