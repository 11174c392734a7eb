"""Seeded worlds of textured primitives around a camera path.

``street`` (car and replay paths): a road along the path with lane markings, kerbs and
pavements, building blocks with windows and doors at varying set-backs and heights, parked cars,
poles and trees. ``corridor`` (walk paths): a tiled floor, a ceiling, and walls with doors and
posters, wider in places like a room. Nothing is placed where any part of the path runs.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import distance_transform_edt

from .look import PLAIN, Look
from .motion import CameraPath, horizontal_arc_length
from .textures import fbm, make_tiles, photo_tiles

# Materials.
SKY, GROUND, FACADE, CAR, POLE, TRUNK, FOLIAGE, CEILING, WALL, BLOB = range(10)
GRID_CELL = 1.0


@dataclass
class World:
    style: str
    centre: np.ndarray  # (M, 3) centreline on the ground
    tangent: np.ndarray  # (M, 3)
    normal: np.ndarray  # (M, 3) horizontal, pointing right of the direction of travel
    s: np.ndarray  # (M,) arc length of each centreline sample
    grid_origin: np.ndarray  # (2,) world (x, z) of cell (0, 0)
    nearest: np.ndarray  # (Gz, Gx) int32: nearest centreline sample of each 1 m cell
    half_width: float  # road half width (street) or corridor half width
    pavement: float
    box_center: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    box_yaw: np.ndarray = field(default_factory=lambda: np.zeros(0))
    box_half: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    box_material: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    box_color: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    box_param: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    sphere_center: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    sphere_radius: np.ndarray = field(default_factory=lambda: np.zeros(0))
    sphere_material: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    sphere_color: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    ceiling_y: float | None = None
    tiles: np.ndarray = field(default_factory=lambda: np.zeros((0, 1, 1), np.float32))
    sky_top: np.ndarray = field(default_factory=lambda: np.array([0.35, 0.55, 0.85]))
    sky_horizon: np.ndarray = field(default_factory=lambda: np.array([0.85, 0.88, 0.92]))
    # light and materials (look.Look's world part; these defaults are the plain look)
    sun: np.ndarray = field(default_factory=lambda: np.asarray(PLAIN.sun))
    ambient: float = PLAIN.ambient
    direct: float = PLAIN.direct
    haze_m: float = PLAIN.haze_m
    asphalt: float = PLAIN.asphalt
    grain: float = PLAIN.grain
    shade: float = PLAIN.shade
    open_share: float = PLAIN.open_share
    setback_m: float = PLAIN.setback_m
    parked: float = PLAIN.parked

    def __post_init__(self):
        self.flat = bool(np.ptp(self.centre[:, 1]) == 0)
        self._c32 = self.centre.astype(np.float32)
        self._t32 = self.tangent.astype(np.float32)
        self._n32 = self.normal.astype(np.float32)
        self._s32 = self.s.astype(np.float32)
        self._grade = np.gradient(self.centre[:, 1], self.s).astype(np.float32) if len(self.s) > 1 and not self.flat else None

    def box_table(self) -> np.ndarray:
        """(15, N boxes) float32, one row per field, gathered once per shaded pixel: cos and sin of
        the yaw, centre (3), half sizes (3), colour (3), parameters (4). Cached; rebuilt if boxes
        change."""
        table = getattr(self, "_box_table", None)
        if table is None or table.shape[1] != len(self.box_yaw):
            table = np.ascontiguousarray(np.column_stack([np.cos(self.box_yaw), np.sin(self.box_yaw), self.box_center, self.box_half,
                                                          self.box_color, self.box_param]).astype(np.float32).reshape(-1, 15).T)
            self._box_table = table
        return table

    def noise(self, u: np.ndarray, v: np.ndarray, fp: np.ndarray, **octaves) -> np.ndarray:
        """The surfaces' multi-octave noise (textures.fbm) times the look's grain."""
        n = fbm(self.tiles, u, v, fp, **octaves)
        return n * self.grain if self.grain != 1.0 else n

    def nearest_sample(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Index of the nearest centreline sample for world points (x, z), from the 1 m grid."""
        gx = np.clip(((x - self.grid_origin[0]) * (1 / GRID_CELL)).astype(np.int32), 0, self.nearest.shape[1] - 1)
        gz = np.clip(((z - self.grid_origin[1]) * (1 / GRID_CELL)).astype(np.int32), 0, self.nearest.shape[0] - 1)
        return np.take(self.nearest.reshape(-1), gz * self.nearest.shape[1] + gx)

    def path_coords(self, x: np.ndarray, z: np.ndarray):
        """(sample index, along-path s, signed lateral offset d) of world points; exact near the path."""
        i = self.nearest_sample(x, z)
        c, t = np.take(self._c32, i, axis=0), np.take(self._t32, i, axis=0)
        dx, dz = x - c[:, 0], z - c[:, 2]
        s = np.take(self._s32, i) + dx * t[:, 0] + dz * t[:, 2]
        d = dx * t[:, 2] - dz * t[:, 0]
        return i, s, d

    def clearance(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Horizontal distance from world points to the nearest centreline sample."""
        i = self.nearest_sample(x, z)
        return np.hypot(x - self.centre[i, 0], z - self.centre[i, 2])

    def ground_height(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The ground's height (y, down) under world points (x, z): the centreline's, linear in the
        points' arc length, so that a sloping road is one smooth surface (the nearest sample's height
        made 1 m terraces of it, steps of 8 cm on an 8 % grade, which no homography of a road plane
        could follow)."""
        return self.ground_gradient(x, z)[0]

    def ground_gradient(self, x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ground's height under world points (x, z) and its horizontal gradient (dy/dx, dy/dz):
        the path's grade along its tangent at each point's nearest sample (zero on a flat world)."""
        if self.flat:
            zero = np.zeros(np.shape(x), np.float32)
            return np.full(np.shape(x), self.centre[0, 1]), zero, zero
        shape = np.shape(x)
        i, s, _ = self.path_coords(np.ravel(x), np.ravel(z))
        inside = (s > self._s32[0]) & (s < self._s32[-1])  # beyond the path's ends the ground is level
        grade, tan = np.where(inside, np.take(self._grade, i), np.float32(0.0)), np.take(self._t32, i, axis=0)
        y = np.interp(s, self._s32, self._c32[:, 1]).astype(np.float32)
        return y.reshape(shape), (grade * tan[:, 0]).reshape(shape), (grade * tan[:, 2]).reshape(shape)


def _grid(centre: np.ndarray, margin: float):
    lo = centre[:, [0, 2]].min(0) - margin
    hi = centre[:, [0, 2]].max(0) + margin
    shape = tuple(np.ceil((hi - lo) / GRID_CELL).astype(int)[::-1] + 1)
    seed_mask = np.ones(shape, bool)
    gx = ((centre[:, 0] - lo[0]) / GRID_CELL).astype(int)
    gz = ((centre[:, 2] - lo[1]) / GRID_CELL).astype(int)
    seed_mask[gz, gx] = False
    owner = -np.ones(shape, np.int64)
    owner[gz, gx] = np.arange(len(centre))
    _, (iz, ix) = distance_transform_edt(seed_mask, return_indices=True)
    return lo, owner[iz, ix].astype(np.int32)


class _Boxes:
    def __init__(self):
        self.rows = []

    def add(self, center, yaw, half, material, color, param=(0, 0, 0, 0)):
        self.rows.append((np.asarray(center, float), float(yaw), np.asarray(half, float), int(material), np.asarray(color, float), np.asarray(param, float)))

    def arrays(self):
        if not self.rows:
            return np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros(0, np.int32), np.zeros((0, 3)), np.zeros((0, 4))
        c, y, h, m, col, p = zip(*self.rows)
        return np.stack(c), np.array(y), np.stack(h), np.array(m, np.int32), np.stack(col), np.stack(p)


def _footprint(center, yaw, half):
    """Corner, edge-midpoint and centre (x, z) of a yawed rectangle, for clearance checks."""
    t = np.array([np.sin(yaw), np.cos(yaw)])
    n = np.array([np.cos(yaw), -np.sin(yaw)])
    pts = [center[[0, 2]] + a * half[0] * n + b * half[2] * t for a in (-1, 0, 1) for b in (-1, 0, 1)]
    return np.stack(pts)


def _place(world: World, boxes: _Boxes, center, yaw, half, material, color, param, min_clear) -> bool:
    fp = _footprint(np.asarray(center), yaw, np.asarray(half))
    if np.any(world.clearance(fp[:, 0], fp[:, 1]) < min_clear):
        return False
    boxes.add(center, yaw, half, material, color, param)
    return True


def _heading(t):
    return float(np.arctan2(t[0], t[2]))


def _sample_at(world: World, s: float) -> int | None:
    """Index of the centreline sample at arc length ``s``; None past the path's end."""
    i = int(np.searchsorted(world.s, s))
    return i if i < len(world.s) else None


def _street(world: World, rng: np.random.Generator):
    boxes = _Boxes()
    spheres = []
    hw, pv = world.half_width, world.pavement
    total = world.s[-1]
    for side in (-1.0, 1.0):
        s = rng.uniform(0, 8)
        while s < total:  # building blocks
            width = rng.uniform(8, 24)
            i = _sample_at(world, s + width / 2)
            if i is None:
                break
            depth = rng.uniform(8, 16)
            height = rng.uniform(6, 22)
            setback = hw + pv + rng.choice([0.0, 0.0, rng.uniform(0.5, 6.0)]) + world.setback_m
            base = world.centre[i] + side * world.normal[i] * (setback + depth / 2)
            center = base - np.array([0, height / 2, 0])
            color = rng.uniform(0.35, 0.85, 3) * rng.uniform(0.7, 1.0)
            kind = rng.integers(0, 3)  # 0 brick, 1 plaster, 2 siding
            param = (rng.uniform(2.2, 3.8), rng.uniform(2.8, 3.4), kind, rng.uniform(0, 100))
            if not (world.open_share and rng.random() < world.open_share):
                _place(world, boxes, center, _heading(world.tangent[i]), (depth / 2, height / 2, width / 2), FACADE, color, param, hw + pv - 0.2)
            s += width + rng.choice([rng.uniform(0, 1.5), rng.uniform(4, 12)])
        s = rng.uniform(0, 10)
        while s < total:  # parked cars
            i = _sample_at(world, s)
            if i is None:
                break
            if rng.random() < world.parked:
                half = np.array([0.9, 0.45, 2.1])
                foot = world.centre[i] + side * world.normal[i] * (hw - 1.3)
                color = rng.uniform(0.1, 0.9, 3)
                yaw = _heading(world.tangent[i]) + rng.normal(0, 0.03)
                if _place(world, boxes, foot - np.array([0, 0.2 + half[1], 0]), yaw, half, CAR, color, (0, 0, 0, 0), hw - 2.3):
                    cabin = np.array([0.8, 0.32, 1.15])
                    back = rng.uniform(-0.3, 0.1) * np.array([np.sin(yaw), 0, np.cos(yaw)])
                    boxes.add(foot - np.array([0, 0.2 + 2 * half[1] + cabin[1], 0]) + back, yaw, cabin, CAR, color, (1, 0, 0, 0))
            s += rng.uniform(5.5, 25)
        s = rng.uniform(0, 20)
        while s < total:  # poles
            i = _sample_at(world, s)
            if i is None:
                break
            h = rng.uniform(4, 7)
            center = world.centre[i] + side * world.normal[i] * (hw + 0.6) - np.array([0, h / 2, 0])
            _place(world, boxes, center, _heading(world.tangent[i]), (0.07, h / 2, 0.07), POLE, (0.45, 0.45, 0.48), (0, 0, 0, 0), hw + 0.3)
            s += rng.uniform(18, 40)
        s = rng.uniform(0, 15)
        while s < total:  # trees
            i = _sample_at(world, s)
            if i is None:
                break
            if rng.random() < 0.6:
                trunk_h, r = rng.uniform(2.0, 3.0), rng.uniform(1.0, 1.9)
                foot = world.centre[i] + side * world.normal[i] * (hw + pv - 0.7)
                if _place(world, boxes, foot - np.array([0, trunk_h / 2, 0]), 0.0, (0.13, trunk_h / 2, 0.13), TRUNK, (0.35, 0.25, 0.16), (0, 0, 0, 0),
                          hw + 0.5):
                    crown = foot - np.array([0, trunk_h + 0.7 * r, 0])
                    if world.clearance(np.array([crown[0]]), np.array([crown[2]]))[0] > r + 2.0:
                        spheres.append((crown, r, FOLIAGE, rng.uniform([0.15, 0.3, 0.08], [0.3, 0.55, 0.2])))
            s += rng.uniform(8, 22)
    return boxes, spheres


def _corridor(world: World, rng: np.random.Generator):
    boxes = _Boxes()
    height = world.centre[0, 1] - world.ceiling_y
    total = world.s[-1]
    for layer, extra in ((0, 0.0), (1, 3.0), (2, 8.0)):
        for side in (-1.0, 1.0):
            s = rng.uniform(0, 1)
            while s < total:
                length = rng.uniform(1.5, 4.0)
                i = _sample_at(world, s + length / 2)
                if i is None:
                    break
                wide = layer == 0 and rng.random() < 0.15  # an opening onto a room
                setback = world.half_width + extra + (rng.uniform(2.5, 4.5) if wide else 0.0)
                base = world.centre[i] + side * world.normal[i] * (setback + 0.15)
                center = base - np.array([0, height / 2, 0])
                color = rng.uniform(0.45, 0.9, 3)
                param = (rng.uniform(0.8, 1.2), rng.integers(0, 3), rng.uniform(0, 100), layer)
                _place(world, boxes, center, _heading(world.tangent[i]), (0.15, height / 2, length / 2), WALL, color, param, world.half_width - 0.1 + extra)
                s += length
    return boxes, []


def build_world(path: CameraPath, seed: int = 0, style: str | None = None, look: Look = PLAIN, textures: list | None = None) -> World:
    """The world around ``path``: ``street`` for car and replay paths, ``corridor`` for walks, lit
    and coloured as ``look`` says; ``textures`` (image files) replace the noise tiles by patches
    of the user's photos. The layout depends on ``seed`` only."""
    style = style or ("corridor" if path.kind.startswith("walk") else "street")
    rng = np.random.default_rng(seed)
    centre, tangent = path.centre, path.tangent
    normal = np.stack([tangent[:, 2], np.zeros(len(tangent)), -tangent[:, 0]], 1)
    s = horizontal_arc_length(centre)
    origin, nearest = _grid(centre, margin=120.0 if style == "street" else 30.0)
    if style == "street":
        world = World(style, centre, tangent, normal, s, origin, nearest, half_width=rng.uniform(5.5, 7.0), pavement=rng.uniform(2.5, 4.0))
        builder = _street
    else:
        world = World(style, centre, tangent, normal, s, origin, nearest, half_width=rng.uniform(1.3, 1.7), pavement=0.0,
                      ceiling_y=float(centre[0, 1] - rng.uniform(2.6, 3.0)))
        builder = _corridor
    world.tiles = make_tiles(rng)
    if textures:
        world.tiles = photo_tiles(textures, np.random.default_rng([seed, 7]), len(world.tiles))
    world.sun, world.ambient, world.direct = np.asarray(look.sun), look.ambient, look.direct
    world.sky_top, world.sky_horizon = np.asarray(look.sky_top), np.asarray(look.sky_horizon)
    world.haze_m, world.asphalt, world.grain, world.shade = look.haze_m, look.asphalt, look.grain, look.shade
    world.open_share, world.setback_m, world.parked = look.open_share, look.setback_m, look.parked
    boxes, spheres = builder(world, rng)
    (world.box_center, world.box_yaw, world.box_half, world.box_material, world.box_color, world.box_param) = boxes.arrays()
    if spheres:
        c, r, m, col = zip(*spheres)
        world.sphere_center, world.sphere_radius = np.stack(c), np.array(r)
        world.sphere_material, world.sphere_color = np.array(m, np.int32), np.stack(col)
    return world
