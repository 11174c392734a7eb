"""EuRoC MAV ground truth (``state_groundtruth_estimate0/data.csv``).

Columns: timestamp [ns], p_RS_R x y z [m], q_RS w x y z, then velocities and biases (ignored).
"""

import numpy as np

from ._table import parse_table
from .trajectory import Trajectory
from .tum import _from_stamped_quats


def read_euroc_csv(path) -> Trajectory:
    values, lines = parse_table(path, (), delimiter=",", min_columns=8)
    stamps = values[:, 0] * 1e-9
    q_wxyz = values[:, 4:8]
    q_xyzw = np.column_stack([q_wxyz[:, 1:], q_wxyz[:, :1]])
    return _from_stamped_quats(path, stamps, values[:, 1:4], q_xyzw, lines)
