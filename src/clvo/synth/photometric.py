"""Camera effects per frame: white balance, defocus, vignetting, exposure and gamma that drift,
contrast, grey output and sensor noise.

The drifts are seeded per sequence and computed up front; the noise is seeded per frame, so a
frame's bytes do not depend on which worker renders it.
"""

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

LUT_SIZE = 4096
NOISE_POOL = 1 << 21
LUMA = np.array([0.2126, 0.7152, 0.0722], np.float32)  # Rec. 709, of linear RGB
MID_GREY = 0.45  # contrast pivots about this encoded level


@dataclass
class Photometric:
    exposure: np.ndarray  # (N,) gain
    gamma: np.ndarray  # (N,)
    noise_std: float  # in 8-bit grey levels
    vignetting: float  # 0 = none; intensity falls by this fraction at the image corners
    seed: int
    contrast: float = 1.0
    white_balance: tuple[float, float, float] = (1.0, 1.0, 1.0)
    grey: bool = False
    defocus_px: float = 0.0

    @staticmethod
    def drift(n: int, seed: int, exposure_std: float = 0.08, gamma_std: float = 0.04, noise_std: float = 1.5, vignetting: float = 0.0,
              look=None) -> "Photometric":
        """Exposure and gamma drifting smoothly over ``n`` frames; ``look`` (a
        :class:`~clvo.synth.look.Look`) sets the sensor's other effects."""
        rng = np.random.default_rng(seed)
        sigma = 12.0
        unit = np.sqrt(2 * np.sqrt(np.pi) * sigma)  # 1 / std of white noise smoothed by a Gaussian of sigma

        def smooth(std):
            return gaussian_filter1d(rng.normal(size=n + 80), sigma)[40 : 40 + n] * unit * std

        exposure = np.clip(1.0 + smooth(exposure_std), 0.6, 1.4)
        gamma = np.clip(1.0 + smooth(gamma_std), 0.8, 1.2)
        if look is None:
            return Photometric(exposure, gamma, noise_std, vignetting, seed)
        if look.exposure != 1.0:
            exposure = exposure * look.exposure
        return Photometric(exposure, gamma, look.noise_std, look.vignetting, seed, look.contrast, look.white_balance, look.grey, look.defocus_px)

    @staticmethod
    def none(n: int, grey: bool = False) -> "Photometric":
        return Photometric(np.ones(n), np.ones(n), 0.0, 0.0, 0, grey=grey)

    def lut(self, frame: int) -> np.ndarray:
        """Linear intensity (LUT_SIZE steps over [0, 1]) -> 8-bit level, as float32."""
        lin = np.linspace(0.0, 1.0, LUT_SIZE, dtype=np.float64)
        encoded = np.clip(lin * self.exposure[frame], 0, 1) ** (1.0 / (2.2 * self.gamma[frame]))
        if self.contrast != 1.0:
            encoded = np.clip(MID_GREY + self.contrast * (encoded - MID_GREY), 0, 1)
        return (encoded * 255.0 + 0.5).astype(np.float32)

    def apply(self, linear_rgb: np.ndarray, frame: int, vignette: np.ndarray | None = None) -> np.ndarray:
        """(H, W, 3) linear RGB in [0, 1] -> uint8 RGB (H, W, 3), or grey (H, W), of frame ``frame``.

        Exposure, gamma and contrast go through a 4096-entry table; the sensor noise is a window,
        at a per-frame seeded offset, into a pool of Gaussian samples drawn once per sequence.
        """
        img = linear_rgb
        if self.white_balance != (1.0, 1.0, 1.0):
            img = img * np.asarray(self.white_balance, np.float32)
        if self.defocus_px > 0:
            import cv2

            img = cv2.GaussianBlur(np.ascontiguousarray(img, np.float32), (0, 0), self.defocus_px, borderType=cv2.BORDER_REFLECT)
        if self.grey:
            img = img @ LUMA
        if vignette is not None and self.vignetting > 0:
            img = img * (vignette[..., None] if img.ndim == 3 else vignette)
        idx = np.clip(img * np.float32(LUT_SIZE - 1) + np.float32(0.5), 0, LUT_SIZE - 1).astype(np.int16)
        out = self.lut(frame)[idx]
        if self.noise_std > 0:
            pool = self._pool()
            start = int(np.random.default_rng([self.seed, frame]).integers(0, len(pool) - out.size))
            out += pool[start : start + out.size].reshape(out.shape)
        return np.clip(out, 0, 255).astype(np.uint8)

    def _pool(self) -> np.ndarray:
        pool = getattr(self, "_noise_pool", None)
        if pool is None:
            pool = np.random.default_rng([self.seed, 2**31]).standard_normal(NOISE_POOL, dtype=np.float32) * np.float32(self.noise_std)
            self._noise_pool = pool
        return pool


def vignette(height: int, width: int, strength: float) -> np.ndarray:
    v, u = np.mgrid[0:height, 0:width].astype(np.float32)
    r2 = ((u - (width - 1) / 2) / (width / 2)) ** 2 + ((v - (height - 1) / 2) / (width / 2)) ** 2
    return (1.0 - strength * r2 / r2.max()).astype(np.float32)
