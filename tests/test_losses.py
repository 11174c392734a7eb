"""The bounded pose regression loss against a slow loop over Eq. 3-6, and the mask of Eq. 5."""

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from clvo.losses import bounded_pose_loss, bounded_pose_loss_terms


def euler_zyx_to_matrix(v):
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("ZYX", [v[5], v[4], v[3]]).as_matrix()  # R = Rz Ry Rx
    T[:3, 3] = v[:3]
    return T


def matrix_to_vec(T):
    rz, ry, rx = Rotation.from_matrix(T[:3, :3]).as_euler("ZYX")
    return np.array([*T[:3, 3], rx, ry, rz])


def slow_loss(pred, target, alpha, w, delta, zeta):
    """Eq. 3-6 written as loops, with scipy's rotations (independent of clvo.geometry)."""
    L = lambda a, b: delta * np.sum((a[:3] - b[:3]) ** 2) + zeta * np.sum((a[3:] - b[3:]) ** 2)
    totals = []
    for p, g in zip(pred, target):
        T = len(p)
        total, prev = 0.0, None
        for t in range(1, T + 1):
            l_rel = L(p[t - 1], g[t - 1])
            l_com = 0.0
            if t >= w:
                Pc, Gc = np.eye(4), np.eye(4)
                for k in range(t - w, t):
                    Pc, Gc = Pc @ euler_zyx_to_matrix(p[k]), Gc @ euler_zyx_to_matrix(g[k])
                cur = L(matrix_to_vec(Pc), matrix_to_vec(Gc))
                if prev is None or cur > prev:
                    l_com = cur
                prev = cur
            total += alpha * l_rel + (1 - alpha) * l_com
        totals.append(total)
    return float(np.mean(totals))


@pytest.mark.parametrize("alpha, w, delta, zeta", [(1.0, 2, 1.0, 100.0), (0.5, 2, 1.0, 100.0), (0.1, 3, 1.0, 100.0), (0.5, 2, 1.0, 0.001), (0.0, 4, 2.0, 10.0)])
def test_equals_slow_loop_reference(alpha, w, delta, zeta):
    g = torch.Generator().manual_seed(int(alpha * 10) + w)
    target = torch.cat([torch.randn(3, 9, 3, generator=g, dtype=torch.float64), torch.randn(3, 9, 3, generator=g, dtype=torch.float64) * 0.05], -1)
    pred = target + torch.randn(3, 9, 6, generator=g, dtype=torch.float64) * 0.1
    ours = bounded_pose_loss(pred, target, alpha, w, delta, zeta).item()
    assert ours == pytest.approx(slow_loss(pred.numpy(), target.numpy(), alpha, w, delta, zeta), rel=1e-9)


def test_mask_counts_only_growing_composites_and_always_the_first():
    target = torch.zeros(1, 5, 6)
    pred = torch.zeros(1, 5, 6)
    # Composite errors over w = 1 are the relative errors: make them 3, 1, 2, 2, 5.
    pred[0, :, 0] = torch.sqrt(torch.tensor([3.0, 1.0, 2.0, 2.0, 5.0]))
    terms = bounded_pose_loss_terms(pred, target, alpha=0.5, window=1, delta=1.0, zeta=1.0)
    assert terms.com_mask.tolist() == [[True, False, True, False, True]]
    assert terms.com.item() == pytest.approx(3 + 2 + 5)
    assert terms.rel.item() == pytest.approx(13.0)
    assert terms.total.item() == pytest.approx(0.5 * 13 + 0.5 * 10)


def test_mask_has_no_gradient_and_gradients_flow_through_counted_terms():
    pred = (torch.randn(2, 6, 6, dtype=torch.float64) * 0.1).requires_grad_(True)
    target = torch.randn(2, 6, 6, dtype=torch.float64) * 0.1
    assert torch.autograd.gradcheck(lambda p: bounded_pose_loss(p, target, 0.3, 2), (pred,))
    terms = bounded_pose_loss_terms(pred, target, 0.3, 2)
    assert not terms.com_mask.requires_grad


def test_alpha_one_is_the_relative_loss_and_perfect_prediction_is_zero():
    target = torch.randn(4, 7, 6) * 0.1
    pred = target + 0.05
    rel = 1.0 * (0.05**2) * 3 * 7 + 100.0 * (0.05**2) * 3 * 7
    assert bounded_pose_loss(pred, target, 1.0, 2).item() == pytest.approx(rel, rel=1e-4)
    assert bounded_pose_loss(target, target, 0.1, 3).item() == pytest.approx(0.0, abs=1e-10)


def test_shape_errors():
    with pytest.raises(ValueError, match=r"\(B, T, 6\)"):
        bounded_pose_loss(torch.zeros(2, 5, 6), torch.zeros(2, 4, 6), 0.5, 2)
