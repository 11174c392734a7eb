"""Classical dense optical flow from OpenCV, the anchors a learned flow prior is compared with:
DIS (Kroeger et al. 2016, the medium preset) and Farneback (2003, OpenCV's documented settings)."""

import numpy as np

FARNEBACK = dict(pyr_scale=0.5, levels=3, winsize=15, iterations=3, poly_n=5, poly_sigma=1.2, flags=0)


def _gray(rgb: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.cvtColor(np.ascontiguousarray(rgb, np.uint8), cv2.COLOR_RGB2GRAY)


def dis_flow(img1: np.ndarray, img2: np.ndarray) -> np.ndarray:
    """(H, W, 2) forward flow in pixels between two uint8 RGB images, DIS medium preset."""
    import cv2

    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    return dis.calc(_gray(img1), _gray(img2), None)


def farneback_flow(img1: np.ndarray, img2: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.calcOpticalFlowFarneback(_gray(img1), _gray(img2), None, **FARNEBACK)


CLASSICAL = {"DIS (medium)": dis_flow, "Farneback": farneback_flow}
