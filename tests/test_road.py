"""The dense road scale (baselines.road) on a textured road rendered exactly by ray casting, a plane or
one bending through a dip or over a crest: the step and the motion's pitch, known by construction."""

import numpy as np
import pytest

from clvo.baselines.road import highpass, motion_pitch, profile_depths, road_profile, road_region, road_step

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


def bent_road(z: np.ndarray, kappa: float) -> np.ndarray:
    """The height (y, down) of a road bending at ``kappa`` per metre (positive: a dip, the road rising ahead)."""
    return HEIGHT - 0.5 * kappa * z**2


def render_bent(R_wc: np.ndarray, c: np.ndarray, kappa: float) -> np.ndarray:
    """:func:`render` for the road of :func:`bent_road`: each ray meets it at the smaller positive root."""
    v, u = np.mgrid[0 : SHAPE[0], 0 : SHAPE[1]].astype(np.float64)
    d = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T @ R_wc
    a, b, c0 = 0.5 * kappa * d[..., 2] ** 2, d[..., 1] + kappa * c[2] * d[..., 2], c[1] - bent_road(c[2], kappa)
    disc = b**2 - 4 * a * c0
    with np.errstate(invalid="ignore", divide="ignore"):
        lam = (-b + np.sqrt(disc)) / (2 * a) if kappa else -c0 / b
    lam = np.where((disc >= 0) & (lam > 0), lam, np.nan)
    x, z = c[0] + lam * d[..., 0], c[2] + lam * d[..., 2]
    return np.where(np.isfinite(lam), texture(x, z), 0.8)


def car_on_bent_road(z: float, kappa: float, pitch: float) -> tuple[np.ndarray, np.ndarray]:
    """World-to-camera rotation and centre of a camera ``HEIGHT`` above the road at ``z``, pitched ``pitch``
    down over the road's tangent there (a car's camera follows its road)."""
    return pitch_down(pitch - np.arctan(kappa * z)), np.array([0.0, bent_road(z, kappa) - HEIGHT, z])


@pytest.mark.parametrize("kappa, step", [(0.002, 0.8), (-0.002, 1.5)])
def test_the_road_ahead_reads_the_step_where_the_road_bends(kappa, step):
    """Over a dip (the road 10 cm above the car's tangent plane 10 m ahead) the plane reads the step
    about 4 % long, over a crest 3 % short; the road along the path the car then drives reads it
    within 1 %."""
    pitch = np.radians(1.0)
    (R0, c0), (R1, c1) = car_on_bent_road(0.0, kappa, pitch), car_on_bent_road(step, kappa, pitch)
    I0, I1 = highpass(render_bent(R0, c0, kappa)), highpass(render_bent(R1, c1, kappa))
    R, t = R1 @ R0.T, -R1 @ c1 + R1 @ c0
    true, region, p = np.linalg.norm(c1 - c0), road_region(SHAPE, K), motion_pitch(R, t)
    plane = road_step(I0, I1, region, R, t, HEIGHT, p, max_step=4.0)
    ahead = []
    for z in np.arange(0.0, 30.0, 0.5):
        Rz, cz = car_on_bent_road(z, kappa, pitch)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R0 @ Rz.T, R0 @ (cz - c0)
        ahead.append(T)
    depths = profile_depths(region, road_profile(np.stack(ahead), HEIGHT, p))
    bent = road_step(I0, I1, region, R, t, HEIGHT, p, max_step=4.0, depths=depths)
    assert np.sign(kappa) * (plane.step / true - 1) > 0.02  # the plane's error: long in a dip, short on a crest
    assert abs(bent.step / true - 1) < 0.01


def test_the_road_ahead_of_a_straight_path_is_the_plane():
    img0, img1, R, t = pair(1.2, np.radians(0.7))
    p, region = motion_pitch(R, t), road_region(SHAPE, K)
    ahead = np.tile(np.eye(4), (40, 1, 1))
    ahead[:, :3, 3] = np.arange(40)[:, None] * (pitch_down(p) @ np.array([0.0, 0.0, 0.7]))
    depths = profile_depths(region, road_profile(ahead, HEIGHT, p))
    plane = road_step(highpass(img0), highpass(img1), region, R, t, HEIGHT, p, max_step=4.0)
    bent = road_step(highpass(img0), highpass(img1), region, R, t, HEIGHT, p, max_step=4.0, depths=depths)
    assert bent.step == pytest.approx(plane.step, rel=1e-4)
