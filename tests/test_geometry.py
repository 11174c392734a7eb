"""SE(3) geometry: round trips, gimbal lock, small angles in float32, gradients, composition."""

import math

import pytest
import torch

from clvo.geometry import (
    axis_angle_to_matrix,
    compose_trajectory,
    euler_to_matrix,
    invert,
    matrix_to_axis_angle,
    matrix_to_euler,
    matrix_to_pose,
    pose_to_matrix,
    relative_poses,
    windowed_composite_poses,
    windowed_composition,
)

torch.manual_seed(0)


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return torch.tensor([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=torch.float64)


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return torch.tensor([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=torch.float64)


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return torch.tensor([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=torch.float64)


def random_poses(shape, dtype=torch.float64, t_scale=1.0, r_scale=0.5):
    t = torch.randn(*shape, 3, dtype=dtype) * t_scale
    r = (torch.rand(*shape, 3, dtype=dtype) * 2 - 1) * r_scale
    return torch.cat([t, r], -1)


def test_euler_convention_is_rz_ry_rx():
    for rx, ry, rz in [(0.3, -0.2, 1.1), (-2.0, 1.2, 0.4), (0.0, 0.0, -3.0)]:
        expected = rot_z(rz) @ rot_y(ry) @ rot_x(rx)
        got = euler_to_matrix(torch.tensor([rx, ry, rz], dtype=torch.float64))
        torch.testing.assert_close(got, expected, atol=1e-15, rtol=0)


def test_euler_round_trip_random():
    e = torch.empty(1000, 3, dtype=torch.float64)
    e[:, 0].uniform_(-math.pi + 1e-3, math.pi - 1e-3)
    e[:, 1].uniform_(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3)
    e[:, 2].uniform_(-math.pi + 1e-3, math.pi - 1e-3)
    torch.testing.assert_close(matrix_to_euler(euler_to_matrix(e)), e, atol=1e-12, rtol=0)


@pytest.mark.parametrize("ry", [math.pi / 2, -math.pi / 2, math.pi / 2 - 1e-9, -math.pi / 2 + 1e-7, math.pi / 2 - 1e-5])
def test_euler_near_gimbal_lock_reproduces_the_matrix(ry):
    e = torch.tensor([[0.4, ry, -0.7], [-1.3, ry, 2.1]], dtype=torch.float64)
    R = euler_to_matrix(e)
    R2 = euler_to_matrix(matrix_to_euler(R))
    torch.testing.assert_close(R2, R, atol=1e-7, rtol=0)
    assert torch.isfinite(matrix_to_euler(R)).all()


def test_euler_gradients_finite_at_gimbal_lock_and_identity():
    for e in ([0.2, math.pi / 2, 0.1], [0.0, 0.0, 0.0]):
        R = euler_to_matrix(torch.tensor(e, dtype=torch.float64)).requires_grad_(True)
        matrix_to_euler(R).sum().backward()
        assert torch.isfinite(R.grad).all()


def test_axis_angle_matches_closed_form_rotation_about_axis():
    axis = torch.tensor([1.0, 2.0, -0.5], dtype=torch.float64)
    axis = axis / axis.norm()
    for angle in [1e-8, 1e-3, 0.5, 2.0, math.pi - 1e-6]:
        R = axis_angle_to_matrix(axis * angle)
        c, s = math.cos(angle), math.sin(angle)
        K = torch.tensor([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]], dtype=torch.float64)
        expected = torch.eye(3, dtype=torch.float64) + s * K + (1 - c) * K @ K
        torch.testing.assert_close(R, expected, atol=1e-14, rtol=0)


def test_axis_angle_round_trip_all_branches():
    axes = torch.nn.functional.normalize(torch.randn(400, 3, dtype=torch.float64), dim=-1)
    f64 = dict(dtype=torch.float64)
    angles = torch.cat([
        torch.zeros(1, **f64), torch.logspace(-9, -2, 99, **f64), torch.rand(200, **f64) * 3.0,
        math.pi - torch.logspace(-8, -1, 100, **f64),
    ])
    v = axes * angles[:, None]
    torch.testing.assert_close(matrix_to_axis_angle(axis_angle_to_matrix(v)), v, atol=1e-9, rtol=0)


def test_axis_angle_at_exactly_pi_gives_a_valid_vector():
    for axis in torch.eye(3, dtype=torch.float64):
        R = axis_angle_to_matrix(axis * math.pi)
        v = matrix_to_axis_angle(R)
        assert abs(v.norm().item() - math.pi) < 1e-12
        torch.testing.assert_close(axis_angle_to_matrix(v), R, atol=1e-12, rtol=0)


@pytest.mark.parametrize("rotation", ["euler", "axis_angle"])
def test_float32_small_angles_agree_with_float64(rotation):
    """Per-frame KITTI rotations are 1e-4..1e-3 rad: float32 must keep its relative accuracy."""
    mag = torch.logspace(-4, -3, 200, dtype=torch.float64)
    d = torch.nn.functional.normalize(torch.randn(200, 3, dtype=torch.float64), dim=-1)
    r64 = d * mag[:, None]
    pose64 = torch.cat([torch.randn(200, 3, dtype=torch.float64), r64], -1)
    pose32 = pose64.float()
    T32 = pose_to_matrix(pose32, rotation)
    T64 = pose_to_matrix(pose32.double(), rotation)
    # The rotation's deviation from identity, not the identity itself, must be accurate.
    dev32 = (T32[:, :3, :3] - torch.eye(3)).double()
    dev64 = T64[:, :3, :3] - torch.eye(3, dtype=torch.float64)
    assert ((dev32 - dev64).abs().amax((-1, -2)) / dev64.abs().amax((-1, -2))).max() < 1e-3
    back32 = matrix_to_pose(T64.float(), rotation)[:, 3:].double()
    rel = (back32 - pose32[:, 3:].double()).norm(dim=-1) / mag
    assert rel.max() < 2e-3


@pytest.mark.parametrize("rotation", ["euler", "axis_angle"])
def test_zero_rotation_is_identity_with_finite_gradient(rotation):
    p = torch.zeros(2, 6, dtype=torch.float64, requires_grad=True)
    T = pose_to_matrix(p, rotation)
    torch.testing.assert_close(T, torch.eye(4, dtype=torch.float64).expand(2, 4, 4))
    back = matrix_to_pose(T, rotation)
    back.sum().backward()
    assert torch.isfinite(p.grad).all()
    # At zero rotation d(log(exp(r)))/dr is the identity.
    torch.testing.assert_close(p.grad, torch.ones_like(p))


@pytest.mark.parametrize("rotation", ["euler", "axis_angle"])
def test_pose_round_trip_batched_leading_dims(rotation):
    p = random_poses((4, 5, 3))
    torch.testing.assert_close(matrix_to_pose(pose_to_matrix(p, rotation), rotation), p, atol=1e-12, rtol=0)


def test_invert_and_relative_poses():
    T = pose_to_matrix(random_poses((3, 10)))
    eye = torch.eye(4, dtype=torch.float64).expand_as(T)
    torch.testing.assert_close(invert(T) @ T, eye, atol=1e-12, rtol=0)
    rel = relative_poses(T)
    torch.testing.assert_close(rel[:, 4], torch.linalg.inv(T[:, 4]) @ T[:, 5], atol=1e-12, rtol=0)


@pytest.mark.parametrize("T", [1, 2, 3, 7, 16, 33])
def test_compose_trajectory_equals_sequential_product(T):
    rel = pose_to_matrix(random_poses((2, T), r_scale=0.2))
    traj = compose_trajectory(rel)
    acc = torch.eye(4, dtype=torch.float64).expand(2, 4, 4)
    assert traj.shape == (2, T + 1, 4, 4)
    torch.testing.assert_close(traj[:, 0], acc)
    for k in range(T):
        acc = acc @ rel[:, k]
        torch.testing.assert_close(traj[:, k + 1], acc, atol=1e-12, rtol=0)
    # relative_poses inverts compose_trajectory.
    torch.testing.assert_close(relative_poses(traj), rel, atol=1e-12, rtol=0)


def test_windowed_composition_equals_loop_form():
    rel = pose_to_matrix(random_poses((3, 9)))
    for w in range(1, 10):
        out = windowed_composition(rel, w)
        assert out.shape == (3, 9 - w + 1, 4, 4)
        for j in range(9 - w + 1):
            ref = torch.eye(4, dtype=torch.float64).expand(3, 4, 4)
            for k in range(j, j + w):
                ref = ref @ rel[:, k]
            torch.testing.assert_close(out[:, j], ref, atol=1e-12, rtol=0)


def test_windowed_composites_equal_ground_truth_relative_poses_of_a_trajectory():
    """T_{t-w,t} from composing relatives equals inv(T_w,t-w) T_w,t of the trajectory (Eq. 6)."""
    traj = compose_trajectory(pose_to_matrix(random_poses((8,), r_scale=0.3)))
    w = 3
    comp = windowed_composition(relative_poses(traj), w)
    direct = invert(traj[:-w]) @ traj[w:]
    torch.testing.assert_close(comp, direct, atol=1e-12, rtol=0)


def test_windowed_composition_rejects_bad_window():
    rel = pose_to_matrix(random_poses((2, 4)))
    with pytest.raises(ValueError, match="window"):
        windowed_composition(rel, 5)
    with pytest.raises(ValueError, match="window"):
        windowed_composition(rel, 0)


@pytest.mark.parametrize("rotation", ["euler", "axis_angle"])
def test_gradcheck_windowed_composition_on_pose_vectors(rotation):
    p = random_poses((2, 5), r_scale=0.4).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: windowed_composite_poses(x, 3, rotation), (p,))


@pytest.mark.parametrize("rotation", ["euler", "axis_angle"])
def test_gradcheck_at_small_and_zero_angles(rotation):
    p = random_poses((1, 4), r_scale=1e-3)
    p[0, 1, 3:] = 0.0
    p.requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: windowed_composite_poses(x, 2, rotation), (p,))


def test_gradcheck_log_map_near_pi_and_in_bulk():
    axis = torch.nn.functional.normalize(torch.tensor([[0.3, -1.0, 0.5], [1.0, 0.2, 0.1]], dtype=torch.float64), dim=-1)
    v = (axis * torch.tensor([[3.0], [1.2]], dtype=torch.float64)).requires_grad_(True)
    assert torch.autograd.gradcheck(lambda x: matrix_to_axis_angle(axis_angle_to_matrix(x)), (v,))


def test_float32_works_and_keeps_dtype():
    p = random_poses((2, 6), dtype=torch.float32, r_scale=0.01)
    out = windowed_composite_poses(p, 2)
    assert out.dtype == torch.float32 and out.shape == (2, 5, 6)
    ref = windowed_composite_poses(p.double(), 2)
    torch.testing.assert_close(out.double(), ref, atol=1e-5, rtol=0)


def test_numpy_rotations_agree_with_the_torch_ones_and_unwrap_a_full_turn():
    """geometry.np_se3 (numpy, for readers, baselines, renderer and figures) against geometry.so3
    (torch, for the models), and the camera's yaw/pitch/roll read back from matrices built by hand."""
    import numpy as np

    from clvo.geometry import np_se3

    r = np.random.default_rng(0).normal(0.0, 1.0, (50, 3))
    R = np_se3.rotvec_to_matrix(r)
    assert np.allclose(R, axis_angle_to_matrix(torch.from_numpy(r)).numpy(), atol=1e-12)
    assert np.allclose(np_se3.rotvec_to_matrix(np_se3.matrix_to_rotvec(R)), R, atol=1e-12)
    v = np.array([0.3, -1.2, 2.0])
    assert np.allclose(np_se3.skew(v) @ np.array([1.0, 2.0, 3.0]), np.cross(v, [1.0, 2.0, 3.0]))

    yaw = np.linspace(0.0, 2.5 * np.pi, 200)  # past 180 and 360 degrees
    pitch, roll = 0.1 * np.sin(yaw), -0.05 * np.cos(yaw)
    built = np.stack([rot_y(a).numpy() @ rot_x(b).numpy() @ rot_z(c).numpy() for a, b, c in zip(yaw, pitch, roll)])
    assert np.allclose(np_se3.rot_y(yaw), np.stack([rot_y(a).numpy() for a in yaw]), atol=1e-12)
    assert np.allclose(np_se3.yaw_pitch_roll(built), np.stack([yaw, pitch, roll], 1), atol=1e-9)
    assert np.allclose(np_se3.euler_matrix("xz", np.stack([pitch, roll], 1)),
                       np.stack([rot_z(c).numpy() @ rot_x(b).numpy() for b, c in zip(pitch, roll)]), atol=1e-12)
