"""The kitti-odom-eval protocol against the numbers that tool publishes for its example 0."""

import numpy as np
import pytest

from clvo.evaluation.kitti_odom_eval import evaluate
from clvo.io import read_kitti_poses

from .conftest import shared

# Published by kitti-odom-eval for results/kitti_odom_eval_example_0 with --align 7dof
# (table in ../shared/data/README.md): t_err %, r_err deg/100m, ATE m, RPE m, RPE deg.
PUBLISHED = {
    "09": (2.884112511407129, 0.24905618674615418, 8.38661922878607, 0.34341307706920193, 0.0633886066529585),
    "10": (3.297839536933298, 0.3045899519453301, 6.630158107185018, 0.04735256371856307, 0.06626406473816236),
}


@pytest.mark.parametrize("seq", ["09", "10"])
def test_reproduces_published_numbers_to_1e9(seq):
    gt = read_kitti_poses(shared("kitti_poses", f"{seq}.txt"))
    est = read_kitti_poses(shared("results", "kitti_odom_eval_example_0", f"{seq}.txt"))
    assert est.frame_ids[0] > 0  # the example skips the first frames: rebasing on it matters
    r = evaluate(gt.poses, est.poses, est.frame_ids, alignment="7dof")
    got = (r.t_err_pct, r.r_err_deg_per_100m, r.ate_m, r.rpe_m, r.rpe_deg)
    for g, p in zip(got, PUBLISHED[seq]):
        assert g == pytest.approx(p, rel=1e-9, abs=0)


def test_alignment_modes_order_errors_sensibly():
    gt = read_kitti_poses(shared("kitti_poses", "10.txt"))
    est = read_kitti_poses(shared("results", "kitti_odom_eval_example_0", "10.txt"))
    ate = {m: evaluate(gt.poses, est.poses, est.frame_ids, m).ate_m for m in ("none", "scale", "scale_7dof", "6dof", "7dof")}
    # The example is up to scale: any scale alignment helps, and Sim(3) is the least-squares optimum.
    assert ate["7dof"] <= min(ate.values()) + 1e-12
    assert ate["scale"] < ate["none"]


def test_frames_beyond_the_ground_truth_are_an_error():
    gt = read_kitti_poses(shared("kitti_poses", "04.txt"))
    with pytest.raises(ValueError, match="ground truth has only 271 poses"):
        evaluate(gt.poses, gt.poses[:3], np.array([10, 11, 400]))
