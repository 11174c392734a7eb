"""The road under the camera, read from the frames: its motion between two frames as one homography
aligned on the road's own pixels, and the camera's pitch over it from the direction of travel.

Dense flow under-reads the road: on rendered replays of KITTI's motion, OpenCV DIS gives 0.82-0.98
of the road's true flow (0.92 on average), its coarse-to-fine smoothing pulling the near rows'
large displacements towards the far rows' small ones, and a scale read off it is as short. A plane
moves by a homography, so the road's flow has eight parameters: fitted to the flow of the road
region (RANSAC), then refined by maximising the enhanced correlation coefficient of the two frames'
road pixels (OpenCV's ``findTransformECC``, Evangelidis and Psarakis 2008), which reads the
pixels, not the flow: 0.96-1.07 of the true flow on the same replays (1.00 on average).

A car moves parallel to the road it is on, so a camera's pitch over the road is the elevation of
its direction of travel, which the essential matrix of each pair gives without any pose: on the
same replays, whose renders mount the camera within +-2.5 degrees of level, the median over a
clip is within 0.4 degrees of the true elevation.
"""

import numpy as np

ECC_ITERATIONS = 100
ECC_EPS = 1e-5
BLUR_SIGMA = 1.0  # px at the frames' size: smooths the correlation surface without moving its peak


def road_homography(a: np.ndarray, b: np.ndarray, p1: np.ndarray, p2: np.ndarray, road: np.ndarray) -> np.ndarray | None:
    """The homography (3, 3) that takes road pixels of grey frame ``a`` (H, W) uint8 to frame ``b``:
    RANSAC on the flow's correspondences ``p1`` -> ``p2`` (M, 2) of the road, then ECC on the pixels
    where ``road`` (H, W) bool holds. None where either does not converge (too little texture)."""
    import cv2

    if len(p1) < 8:
        return None
    H0, _ = cv2.findHomography(p1.astype(np.float32), p2.astype(np.float32), cv2.RANSAC, 1.0)
    if H0 is None:
        return None
    blur = lambda img: cv2.GaussianBlur(img, (0, 0), BLUR_SIGMA).astype(np.float32)
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, ECC_ITERATIONS, ECC_EPS)
    try:
        _, H = cv2.findTransformECC(blur(a), blur(b), H0.astype(np.float32), cv2.MOTION_HOMOGRAPHY, criteria, road.astype(np.uint8) * 255, 1)
    except cv2.error:
        return None
    H = H.astype(np.float64)
    return H if np.all(np.isfinite(H)) else None


def travel_pitch(p1: np.ndarray, p2: np.ndarray, w: np.ndarray, K: np.ndarray, min_flow_px: float = 0.5) -> float | None:
    """The camera's pitch over the road (radians, positive looks down, as
    :func:`clvo.adaptation.geometry.road_normal` takes it): minus the median elevation of the
    camera's direction of travel over the pairs (P, M, 2) of correspondences ``p1`` -> ``p2``
    with weights ``w`` (P, M) (0 = padding), each pair's from its essential matrix (RANSAC).
    Pairs whose median flow is under ``min_flow_px`` (a stop: no direction) are left out; None
    if no pair is left."""
    import cv2

    elevation = []
    for a, b, keep in zip(p1, p2, w > 0):
        a, b = a[keep].astype(np.float64), b[keep].astype(np.float64)
        if len(a) < 16 or np.median(np.linalg.norm(b - a, axis=1)) < min_flow_px:
            continue
        E, inl = cv2.findEssentialMat(a, b, K, cv2.RANSAC, 0.999, 0.5)
        if E is None or E.shape != (3, 3):
            continue
        _, R, t, _ = cv2.recoverPose(E, a, b, K, mask=inl)
        c = -R.T @ t.ravel()  # X2 = R X1 + t: the camera moves along -R^T t
        if c[2] > 0:
            elevation.append(np.arctan2(c[1], c[2]))
    return -float(np.median(elevation)) if elevation else None
