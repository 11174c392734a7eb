"""The dense road scale (baselines.road) on a textured plane rendered exactly by ray casting: the
homography's step and the motion's pitch, known by construction."""

import numpy as np
import pytest

from clvo.baselines.road import highpass, motion_pitch, road_region, road_step

K = np.array([[707.0, 0.0, 601.0], [0.0, 707.0, 183.0], [0.0, 0.0, 1.0]])
SHAPE = (370, 1226)
HEIGHT = 1.65


def pitch_down(p: float) -> np.ndarray:
    """World-to-camera rotation of a camera pitched ``p`` radians down (both frames y down, z ahead)."""
    c, s = np.cos(p), np.sin(p)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def texture(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Asphalt-like grain: sinusoids of random directions at wavelengths of 5-60 cm."""
    rng = np.random.default_rng(3)
    out = np.zeros_like(x)
    for _ in range(40):
        k = 2 * np.pi / rng.uniform(0.05, 0.6)
        a = rng.uniform(0, 2 * np.pi)
        out += np.sin(k * (np.cos(a) * x + np.sin(a) * z) + rng.uniform(0, 2 * np.pi))
    return 0.4 + 0.03 * out


def render(R_wc: np.ndarray, c: np.ndarray, flat: bool = False) -> np.ndarray:
    """The road y = HEIGHT (world, y down) seen by a camera at ``c`` with world-to-camera rotation ``R_wc``;
    sky above the horizon."""
    v, u = np.mgrid[0 : SHAPE[0], 0 : SHAPE[1]].astype(np.float64)
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T @ R_wc  # world directions
    down = rays[..., 1]
    lam = np.where(down > 1e-6, (HEIGHT - c[1]) / np.maximum(down, 1e-6), np.nan)
    x, z = c[0] + lam * rays[..., 0], c[2] + lam * rays[..., 2]
    img = np.full(SHAPE, 0.4) if flat else texture(x, z)
    return np.where(np.isfinite(lam), img, 0.8)


def pair(step: float, pitch: float, yaw: float = 0.0, flat: bool = False):
    """Two frames of a camera pitched ``pitch`` down, 1.65 m above the road, the second ``step`` metres further
    along a level road (turned by ``yaw``), and the motion X1 = R X0 + t between them."""
    R0 = pitch_down(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    Ry = np.array([[cy, 0.0, -sy], [0.0, 1.0, 0.0], [sy, 0.0, cy]])
    R1 = R0 @ Ry
    c0, c1 = np.zeros(3), np.array([step * np.sin(yaw / 2), 0.0, step * np.cos(yaw / 2)])
    R = R1 @ R0.T
    t = -R1 @ c1 + R @ (R0 @ c0)
    return render(R0, c0, flat), render(R1, c1, flat), R, t


@pytest.mark.parametrize("step, pitch_deg, yaw_deg", [(1.0, 0.0, 0.0), (0.6, 1.0, 0.0), (1.5, -0.8, 2.0)])
def test_road_step_reads_the_step_of_a_rendered_road(step, pitch_deg, yaw_deg):
    img0, img1, R, t = pair(step, np.radians(pitch_deg), np.radians(yaw_deg))
    pitch = motion_pitch(R, t)
    assert pitch == pytest.approx(np.radians(pitch_deg), abs=1e-6)  # the motion runs along the road
    region = road_region(SHAPE, K)
    fit = road_step(highpass(img0), highpass(img1), region, R, t, HEIGHT, pitch, max_step=4.0)
    assert fit is not None and fit.step == pytest.approx(step, rel=0.02)
    assert fit.contrast > 0.3
    wrong = road_step(highpass(img0), highpass(img1), region, R, t, HEIGHT, pitch + np.radians(1.0), max_step=4.0)
    assert abs(wrong.step / step - 1) > 0.05  # a degree of pitch is worth several per cent of scale: it must be right


def test_motion_pitch_is_the_same_forwards_and_backwards():
    R = np.eye(3)
    forward = np.array([0.0, 0.0, -1.0])
    tilt = pitch_down(np.radians(1.3)) @ forward
    assert motion_pitch(R, tilt) == pytest.approx(np.radians(1.3))
    assert motion_pitch(R, -tilt) == pytest.approx(np.radians(1.3))


def test_road_step_says_nothing_on_a_road_without_texture():
    img0, img1, R, t = pair(1.0, 0.0, flat=True)
    fit = road_step(highpass(img0), highpass(img1), road_region(SHAPE, K), R, t, HEIGHT, 0.0, max_step=4.0)
    assert fit is None or fit.contrast < 0.02
