"""The camera's rotation between two frames from tracks alone, for frames whose translation shows
no parallax: a handheld camera turning on the spot, a car or a walker starting from rest. There the
essential matrix is degenerate (every track fits it) and ``recoverPose`` finds the triangulated
points beyond its distance threshold or behind a camera, so the five-point pipeline reports too few
inliers although the rotation is plain to see: the tracks' bearings are turned by one rotation
(``x1 ~ K R K^-1 x0``, the infinite homography)."""

import numpy as np


def bearings(p: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Unit viewing rays, (N, 3), of pixel positions ``p`` (N, 2)."""
    x = np.linalg.solve(K, np.vstack([p.T, np.ones(len(p))])).T
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def kabsch(b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """Rotations ``R`` with ``b1 ~ R b0`` in least squares, batched: (..., N, 3) pairs to (..., 3, 3)."""
    H = np.swapaxes(b0, -1, -2) @ b1
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(np.swapaxes(Vt, -1, -2) @ np.swapaxes(U, -1, -2)))
    D = np.broadcast_to(np.eye(3), H.shape).copy()
    D[..., 2, 2] = d
    return np.swapaxes(Vt, -1, -2) @ D @ np.swapaxes(U, -1, -2)


def reprojection_px(R: np.ndarray, b0: np.ndarray, p1: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Pixel distance between ``p1`` and ``b0`` turned by ``R`` (..., 3, 3) and projected: (..., N)."""
    q = b0 @ np.swapaxes(R, -1, -2) @ K.T
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = q[..., :2] / q[..., 2:3]
    err = np.linalg.norm(uv - p1, axis=-1)
    return np.where(q[..., 2] > 0, err, np.inf)


def rotation_only(p0: np.ndarray, p1: np.ndarray, K: np.ndarray, threshold_px: float, rng: np.random.Generator,
                  samples: int = 128) -> tuple[np.ndarray, np.ndarray]:
    """The rotation (x1 = R x0 for points at infinity) that turns most tracks ``p0`` onto ``p1``
    within ``threshold_px``, and which tracks it explains: RANSAC over pairs of tracks (two bearings
    fix a rotation), all samples scored at once, then refitted on its inliers."""
    b0 = bearings(np.asarray(p0, np.float64), K)
    p1 = np.asarray(p1, np.float64)
    b1 = bearings(p1, K)
    if len(b0) < 2:
        return np.eye(3), np.zeros(len(b0), bool)
    pick = np.stack([rng.choice(len(b0), 2, replace=False) for _ in range(samples)])
    Rs = kabsch(b0[pick], b1[pick])
    counts = (reprojection_px(Rs, b0[None], p1[None], K) < threshold_px).sum(1)
    R = Rs[int(np.argmax(counts))]
    for _ in range(2):
        inl = reprojection_px(R, b0, p1, K) < threshold_px
        if inl.sum() < 2:
            break
        R = kabsch(b0[inl], b1[inl])
    return R, reprojection_px(R, b0, p1, K) < threshold_px
