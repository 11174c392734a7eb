"""What a sequence looks like and which camera films it: the plain look of every earlier preset,
or one drawn at random per sequence (``clvo synth --preset randomized``) wide enough to cover
real cameras: sun, sky and haze; asphalt tone, texture grain, shade and open country; focal
length, pixel aspect, mounting height and pitch, top speed; exposure, contrast, white balance,
grey output, sensor noise, defocus, motion blur and vignetting.

The ranges bracket common cameras and KITTI's recording (1.65 m high, grey and colour cameras,
square pixels, about 82 degrees across), and the appearance statistics of real driving frames
that ``benchmarks/appearance_gap.py`` sets beside renders (real frames have about twice the
contrast and three times the gradient of the plain look). They were set from those statistics,
camera data sheets and KITTI's recorded speeds; open country (empty plots, set-back buildings,
fewer parked cars) and top speeds above 15 m/s were added after a model trained without them
failed on a real highway clip (README says which).
"""

from dataclasses import dataclass, field, replace

import numpy as np

PLAIN_SUN = (-0.4, -0.8, 0.45)


def _unit(v) -> tuple[float, float, float]:
    v = np.asarray(v, float)
    return tuple(float(x) for x in v / np.linalg.norm(v))


@dataclass(frozen=True)
class Look:
    """One sequence's appearance (world), camera and sensor. The defaults are the plain look."""

    # world
    sun: tuple[float, float, float] = field(default_factory=lambda: _unit(PLAIN_SUN))  # towards the sun, y down
    ambient: float = 0.55  # light on a face turned away from the sun
    direct: float = 0.45  # ... and the sun's, added in proportion to the cosine
    sky_top: tuple[float, float, float] = (0.35, 0.55, 0.85)
    sky_horizon: tuple[float, float, float] = (0.85, 0.88, 0.92)
    haze_m: float = 400.0  # distance at which haze covers 63 % of a surface
    asphalt: float = 0.30  # mean reflectance of the road
    grain: float = 1.0  # gain of every surface's procedural noise
    shade: float = 0.0  # darkening inside the ground's shade mattes (tree and building shadows), 0 = none
    open_share: float = 0.0  # share of the building plots left empty (open country, a highway)
    setback_m: float = 0.0  # buildings this much further from the road
    parked: float = 0.55  # chance of a parked car at each kerb slot
    # camera
    focal_scale: float = 1.0  # focal length / KITTI's at the same width
    aspect: float = 1.0  # fy / fx (real KITTI frames resized to 3:1 are 1.10)
    height_m: float | None = None  # camera above the road; None = the motion's own (car 1.65 m)
    pitch_deg: float = 0.0  # mounting pitch, positive looks down
    max_speed_ms: float | None = None  # top speed of a car path; None = the motion's own (15 m/s)
    # sensor
    exposure: float = 1.0  # mean gain; the per-frame drift multiplies it
    contrast: float = 1.0  # gain about mid-grey after gamma
    white_balance: tuple[float, float, float] = (1.0, 1.0, 1.0)
    grey: bool = False  # one channel written, as KITTI's image_0
    noise_std: float = 1.5  # 8-bit grey levels
    vignetting: float = 0.0
    defocus_px: float = 0.0  # Gaussian blur sigma at the render size
    motion_blur: float = 0.0  # shutter open for this fraction of the frame interval

PLAIN = Look()
FOCAL_RANGE = (0.8, 1.25)  # the randomized look's focal lengths / KITTI's: 94.4-69.3 degrees across


def spread_focal(look: Look, focal_range: tuple[float, float]) -> Look:
    """``look`` with its focal length moved from the randomized look's range onto ``focal_range``
    (the same place in log focal length), every other draw as it was."""
    lo, hi = np.log(FOCAL_RANGE)
    t = (np.log(look.focal_scale) - lo) / (hi - lo)
    a, b = np.log(focal_range)
    return replace(look, focal_scale=float(np.exp(a + t * (b - a))))


def draw_look(rng: np.random.Generator, grey: float = 0.5, motion_blur: float = 0.4) -> Look:
    """A random look; ``grey`` and ``motion_blur`` are the chances of a grey sequence and of a
    blurred one."""
    elevation = np.radians(rng.uniform(15, 70))
    azimuth = rng.uniform(0, 2 * np.pi)
    sun = _unit([np.cos(elevation) * np.sin(azimuth), -np.sin(elevation), np.cos(elevation) * np.cos(azimuth)])
    overcast = rng.random() < 0.4
    if overcast:
        g = rng.uniform(0.6, 0.9)
        sky_top, sky_horizon = (g, g, g * rng.uniform(0.98, 1.05)), (g * 1.05, g * 1.05, g * 1.05)
    else:
        sky_top = (rng.uniform(0.25, 0.5), rng.uniform(0.45, 0.65), rng.uniform(0.75, 0.95))
        sky_horizon = tuple(float(x) for x in rng.uniform(0.8, 0.95, 3))
    wb = np.exp(rng.normal(0, 0.06, 3))
    ambient = float(rng.uniform(0.45, 0.7) if overcast else rng.uniform(0.2, 0.55))
    return Look(
        sun=sun,
        ambient=ambient,
        direct=1.0 - ambient,
        sky_top=tuple(float(x) for x in np.clip(sky_top, 0, 1)),
        sky_horizon=tuple(float(x) for x in np.clip(sky_horizon, 0, 1)),
        haze_m=float(rng.uniform(150, 700)),
        asphalt=float(rng.uniform(0.15, 0.42)),
        grain=float(rng.uniform(1.0, 2.8)),
        shade=0.0 if overcast or rng.random() < 0.3 else float(rng.uniform(0.3, 0.65)),
        open_share=float(rng.choice([0.0, rng.uniform(0.2, 0.6), rng.uniform(0.7, 0.95)])),
        setback_m=float(rng.choice([0.0, rng.uniform(0.0, 6.0), rng.uniform(6.0, 25.0)])),
        parked=float(rng.uniform(0.0, 0.7)),
        max_speed_ms=float(rng.choice([rng.uniform(8.0, 15.0), rng.uniform(15.0, 28.0)])),
        focal_scale=float(np.exp(rng.uniform(np.log(FOCAL_RANGE[0]), np.log(FOCAL_RANGE[1])))),
        aspect=float(rng.uniform(0.95, 1.15)),
        height_m=float(rng.uniform(1.45, 1.85)),
        pitch_deg=float(rng.uniform(-2.5, 2.5)),
        exposure=float(np.exp(rng.uniform(np.log(0.65), np.log(1.4)))),
        contrast=float(rng.uniform(1.0, 1.9)),
        white_balance=tuple(float(x) for x in wb / wb.mean()),
        grey=bool(rng.random() < grey),
        noise_std=float(rng.uniform(0.5, 4.0)),
        vignetting=float(rng.uniform(0.0, 0.45)),
        defocus_px=float(rng.uniform(0.0, 0.8)),
        motion_blur=float(rng.uniform(0.2, 0.6)) if rng.random() < motion_blur else 0.0,
    )


def with_overrides(look: Look, **changes) -> Look:
    """``look`` with the fields named in ``changes`` that are not None replaced."""
    return replace(look, **{k: v for k, v in changes.items() if v is not None})
