"""Rotations in torch: Z-Y-X Euler angles and axis-angle, both ways.

Conventions (docs/design.md): R = Rz(rz) @ Ry(ry) @ Rx(rx). The inverse maps are written so that
their gradients stay finite everywhere, including zero rotation, gimbal lock and 180 degrees,
and so that float32 keeps full relative accuracy at the 1e-4..1e-3 rad angles of per-frame motion
(series expansions below 1e-2 rad, half-angle forms above: no ``1 - cos`` cancellation).
"""

import torch

_SMALL_ANGLE_SQ = 1e-4  # series branch for theta < 1e-2 rad; truncation error < theta^8 / 9!


def skew(v: torch.Tensor) -> torch.Tensor:
    """(..., 3) -> (..., 3, 3) cross-product matrix [v]_x."""
    x, y, z = v.unbind(-1)
    o = torch.zeros_like(x)
    return torch.stack([o, -z, y, z, o, -x, -y, x, o], dim=-1).unflatten(-1, (3, 3))


def _vee(m: torch.Tensor) -> torch.Tensor:
    """Inverse of ``skew`` applied to the antisymmetric part (M - M^T) / 2."""
    return 0.5 * torch.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], dim=-1
    )


def euler_to_matrix(euler: torch.Tensor) -> torch.Tensor:
    """(..., 3) angles [rx, ry, rz] in radians -> (..., 3, 3) R = Rz @ Ry @ Rx."""
    cx, cy, cz = torch.cos(euler).unbind(-1)
    sx, sy, sz = torch.sin(euler).unbind(-1)
    rows = [
        cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
        sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
        -sy, cy * sx, cy * cx,
    ]
    return torch.stack(rows, dim=-1).unflatten(-1, (3, 3))


def matrix_to_euler(R: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 3) [rx, ry, rz] with ry in [-pi/2, pi/2].

    At gimbal lock (cos ry = 0) only rx -/+ rz is defined; rz is set to 0 there.
    """
    eps = torch.finfo(R.dtype).eps
    r00, r10, r20 = R[..., 0, 0], R[..., 1, 0], R[..., 2, 0]
    cy_sq = r00 * r00 + r10 * r10
    regular = cy_sq > (16 * eps) ** 2
    cy = torch.sqrt(torch.where(regular, cy_sq, torch.ones_like(cy_sq)))
    cy = torch.where(regular, cy, torch.zeros_like(cy))
    ry = torch.atan2(-r20, cy)
    one, zero = torch.ones_like(r00), torch.zeros_like(r00)
    rx_reg = torch.atan2(torch.where(regular, R[..., 2, 1], zero), torch.where(regular, R[..., 2, 2], one))
    rz_reg = torch.atan2(torch.where(regular, r10, zero), torch.where(regular, r00, one))
    rx_lock = torch.atan2(torch.where(regular, zero, -R[..., 1, 2]), torch.where(regular, one, R[..., 1, 1]))
    rx = torch.where(regular, rx_reg, rx_lock)
    rz = torch.where(regular, rz_reg, zero)
    return torch.stack([rx, ry, rz], dim=-1)


def axis_angle_to_matrix(rotvec: torch.Tensor) -> torch.Tensor:
    """Rodrigues' formula (exp map): (..., 3) rotation vector -> (..., 3, 3)."""
    theta_sq = (rotvec * rotvec).sum(-1)
    small = theta_sq < _SMALL_ANGLE_SQ
    safe_sq = torch.where(small, torch.ones_like(theta_sq), theta_sq)
    theta = torch.sqrt(safe_sq)
    half_sinc = torch.sin(0.5 * theta) / (0.5 * theta)
    a_closed = torch.sin(theta) / theta
    b_closed = 0.5 * half_sinc * half_sinc
    t2 = theta_sq
    a_series = 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42))
    b_series = 0.5 - t2 / 24 * (1 - t2 / 30 * (1 - t2 / 56))
    a = torch.where(small, a_series, a_closed)[..., None, None]
    b = torch.where(small, b_series, b_closed)[..., None, None]
    K = skew(rotvec)
    eye = torch.eye(3, dtype=rotvec.dtype, device=rotvec.device).expand(K.shape)
    return eye + a * K + b * (K @ K)


def matrix_to_axis_angle(R: torch.Tensor) -> torch.Tensor:
    """Log map: (..., 3, 3) -> (..., 3) rotation vector, angle in [0, pi].

    Three branches: a series in sin^2 near 0, theta/sin(theta) in the bulk, and the axis from
    the symmetric part (R + R^T)/2 - cI = (1 - c) a a^T near pi, where the skew part vanishes.
    """
    c = ((R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1) * 0.5).clamp(-1.0, 1.0)
    v = _vee(R)
    s_sq = (v * v).sum(-1)
    small = (s_sq < _SMALL_ANGLE_SQ) & (c > 0)
    near_pi = c < -0.7
    bulk = ~(small | near_pi)

    tiny = torch.finfo(R.dtype).tiny
    s = torch.sqrt(torch.where(small, torch.ones_like(s_sq), s_sq + tiny))
    theta = torch.atan2(s, c)
    series = 1 + s_sq / 6 + 3 * s_sq * s_sq / 40 + 5 * s_sq * s_sq * s_sq / 112
    factor = torch.where(small, series, theta / torch.where(bulk, s, torch.ones_like(s)))
    rot_bulk = factor[..., None] * v

    eye = torch.eye(3, dtype=R.dtype, device=R.device)
    sym = 0.5 * (R + R.transpose(-1, -2)) - c[..., None, None] * eye
    diag = torch.diagonal(sym, dim1=-2, dim2=-1)
    k = diag.argmax(-1, keepdim=True)
    col = torch.gather(sym, -1, k[..., None].expand(*sym.shape[:-1], 1)).squeeze(-1)
    col_sq = torch.where(near_pi, (col * col).sum(-1), torch.ones_like(c))
    axis = col / torch.sqrt(col_sq.clamp_min(tiny))[..., None]
    sign = torch.where((axis * v).sum(-1) < 0, -torch.ones_like(c), torch.ones_like(c))
    rot_pi = (sign * theta)[..., None] * axis
    return torch.where(near_pi[..., None], rot_pi, rot_bulk)
