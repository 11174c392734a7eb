"""Shape and dtype checks at the public entry points: the message gives the expected shape."""

import pytest
import torch

from clvo.geometry import compose_trajectory, invert, matrix_to_pose, pose_to_matrix, relative_poses, windowed_composite_poses
from clvo.losses.bounded import bounded_pose_loss
from clvo.models import build_model, model_config
from clvo.models.flownet import FlowNet2CSS


@pytest.mark.parametrize("call,expected", [
    (lambda: pose_to_matrix(torch.zeros(4, 7)), r"pose must have shape \(\.\.\., 6\), got \(4, 7\)"),
    (lambda: pose_to_matrix(torch.zeros(4, 6, dtype=torch.int64)), r"floating-point"),
    (lambda: matrix_to_pose(torch.zeros(4, 4, 3)), r"T must have shape \(\.\.\., 3\|4, 4\), got \(4, 4, 3\)"),
    (lambda: invert(torch.zeros(3, 4)), r"T must have shape \(\.\.\., 4, 4\)"),
    (lambda: relative_poses(torch.zeros(5, 3, 4)), r"T_wc must have shape \(\.\.\., \*, 4, 4\)"),
    (lambda: compose_trajectory(torch.zeros(4, 4)), r"rel must have shape \(\.\.\., \*, 4, 4\), got \(4, 4\)"),
    (lambda: windowed_composite_poses(torch.zeros(2, 5), 2), r"pose must have shape"),
    (lambda: bounded_pose_loss(torch.zeros(5, 6), torch.zeros(5, 6), 0.5, 2), r"pred must have shape \(B, \*, 6\), got \(5, 6\)"),
    (lambda: bounded_pose_loss(torch.zeros(1, 5, 6), torch.zeros(1, 4, 6), 0.5, 2), r"one shape"),
    ("not a tensor", r"must be a tensor"),
])
def test_geometry_and_loss_entry_points(call, expected):
    if call == "not a tensor":
        call = lambda: pose_to_matrix([[0, 0, 0, 0, 0, 0]])  # noqa: E731
    with pytest.raises(ValueError, match=expected):
        call()


def test_model_entry_points_name_the_expected_shape():
    model = build_model(model_config("deepvo", "tiny"))
    with pytest.raises(ValueError, match=r"images must be \(B, T\+1, 3, H, W\) with T >= 1, got \(1, 1, 3, 64, 192\)"):
        model(torch.zeros(1, 1, 3, 64, 192))
    with pytest.raises(ValueError, match=r"floating-point"):
        model(torch.zeros(1, 3, 3, 64, 192, dtype=torch.uint8))
    with pytest.raises(ValueError, match=r"frame must have shape \(B, 3, 64, 192\), got \(3, 64, 192\)"):
        model.step(torch.zeros(3, 64, 192))
    net = FlowNet2CSS(width=0.25, max_displacement=4)
    with pytest.raises(ValueError, match=r"inputs must have shape \(B, 3, 2, \*, \*\), got \(1, 6, 64, 64\)"):
        net(torch.zeros(1, 6, 64, 64))
    with pytest.raises(ValueError, match=r"multiples of 64"):
        net(torch.zeros(1, 3, 2, 64, 100))
