"""Pinhole camera with KITTI's intrinsics scaled to the output size, and its projection matrices."""

from dataclasses import dataclass

import numpy as np

# KITTI odometry sequence 00, P2 (left colour camera): 1241 x 376 pixels.
KITTI_SIZE = (376, 1241)
KITTI_K = np.array([[718.856, 0.0, 607.1928], [0.0, 718.856, 185.2157], [0.0, 0.0, 1.0]])
KITTI_BASELINE_M = 0.54


@dataclass(frozen=True)
class Camera:
    height: int
    width: int
    K: np.ndarray
    baseline: float = KITTI_BASELINE_M

    def rays(self) -> np.ndarray:
        """(H*W, 3) camera-frame ray directions through pixel centres, scaled so that z = 1.

        A ray parameter along such a direction is the z-depth of the point it reaches.
        """
        v, u = np.mgrid[0 : self.height, 0 : self.width].astype(np.float64)
        x = (u.ravel() - self.K[0, 2]) / self.K[0, 0]
        y = (v.ravel() - self.K[1, 2]) / self.K[1, 1]
        return np.stack([x, y, np.ones_like(x)], axis=1)

    def projection_matrices(self) -> dict[str, np.ndarray]:
        """KITTI ``calib.txt`` P0..P3: P0 = P2 = K [I | 0] (left), P1 = P3 = K [I | (-b, 0, 0)] (right)."""
        left = self.K @ np.hstack([np.eye(3), np.zeros((3, 1))])
        right = self.K @ np.hstack([np.eye(3), np.array([[-self.baseline], [0.0], [0.0]])])
        return {"P0": left, "P1": right, "P2": left, "P3": right}


def kitti_camera(height: int, width: int, focal_scale: float = 1.0, aspect: float = 1.0) -> Camera:
    """KITTI's left colour camera scaled to ``width`` pixels across, square pixels kept (or the
    focal length times ``focal_scale`` and fy = ``aspect`` fx, for cameras unlike KITTI's).

    Focal length and principal point scale by width / 1241; where the aspect ratio differs from
    KITTI's, the field of view grows or shrinks vertically about the same optical centre.
    Pixel centres sit at integer coordinates, so scaling is about the corner (-0.5, -0.5).
    """
    s = width / KITTI_SIZE[1]
    K = KITTI_K.copy()
    K[0, 0] = K[1, 1] = KITTI_K[0, 0] * s * focal_scale
    K[1, 1] *= aspect
    K[0, 2] = (KITTI_K[0, 2] + 0.5) * s - 0.5
    K[1, 2] = (KITTI_K[1, 2] + 0.5) * s - 0.5 + (height - KITTI_SIZE[0] * s) / 2
    return Camera(height, width, K)
