"""Ray casting of a World: every pixel's ray against the ground, the ceiling, boxes and spheres;
the nearest hit wins. Boxes and spheres are tested only on the pixels of their projected
bounding rectangle (clipped at the near plane), so cost follows what is on screen.
"""

from dataclasses import dataclass

import numpy as np

from ..geometry.np_se3 import rot_y
from . import shading
from .camera import Camera
from .world import BLOB, CEILING, GROUND, SKY, World

NEAR = 0.05
MAX_DEPTH = 250.0
_CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)
_EDGES = np.array([(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1])


@dataclass
class Hits:
    """Per pixel (H, W): z-depth (inf where the ray meets nothing), material, object id, world point."""

    depth: np.ndarray
    material: np.ndarray
    obj: np.ndarray
    points: np.ndarray  # (H, W, 3) world coordinates of the hit (undefined for sky)
    dirs: np.ndarray  # (H, W, 3) world ray directions (camera z = 1)
    inv_norm: np.ndarray  # (H, W) 1 / |dirs|, the same for every pose


class Renderer:
    """Renders one world with one camera; ``cast`` finds the hits, ``shade`` colours them."""

    def __init__(self, world: World, camera: Camera, max_depth: float = MAX_DEPTH, cull_distance: float = 140.0):
        self.world, self.camera = world, camera
        self.H, self.W = camera.height, camera.width
        self.rays = camera.rays().reshape(self.H, self.W, 3).astype(np.float32)
        self.inv_norm = (1.0 / np.linalg.norm(self.rays, axis=-1)).astype(np.float32)
        self.max_depth = max_depth
        self.cull = cull_distance
        self.box_R = rot_y(world.box_yaw)
        local = _CUBE[None] * world.box_half[:, None, :]
        self.box_corners = world.box_center[:, None, :] + np.einsum("bij,bkj->bki", self.box_R, local)
        self.box_radius = np.linalg.norm(world.box_half, axis=1)

    # -- visibility -------------------------------------------------------------------------
    def _windows(self, corners_w: np.ndarray, T_wc: np.ndarray):
        """Pixel rectangles (v0, v1, u0, u1) of convex hulls given by 8 world corners each."""
        if len(corners_w) == 0:
            return np.zeros((0, 4), int), np.zeros(0, bool)
        R, o = T_wc[:3, :3], T_wc[:3, 3]
        pc = (corners_w - o) @ R
        z = pc[..., 2]
        a, b = pc[:, _EDGES[:, 0]], pc[:, _EDGES[:, 1]]
        za, zb = a[..., 2], b[..., 2]
        crosses = (za - NEAR) * (zb - NEAR) < 0
        w = np.where(crosses, (NEAR - za) / np.where(crosses, zb - za, 1.0), 0.0)
        clip = a + w[..., None] * (b - a)
        pts = np.concatenate([pc, clip], axis=1)
        ok = np.concatenate([z >= NEAR, crosses], axis=1)
        K = self.camera.K
        zz = np.where(ok, pts[..., 2], 1.0)
        u = K[0, 0] * pts[..., 0] / zz + K[0, 2]
        v = K[1, 1] * pts[..., 1] / zz + K[1, 2]
        big = 1e9
        u0 = np.where(ok, u, big).min(1)
        u1 = np.where(ok, u, -big).max(1)
        v0 = np.where(ok, v, big).min(1)
        v1 = np.where(ok, v, -big).max(1)
        u0 = np.clip(np.floor(u0), 0, self.W).astype(int)
        u1 = np.clip(np.ceil(u1) + 1, 0, self.W).astype(int)
        v0 = np.clip(np.floor(v0), 0, self.H).astype(int)
        v1 = np.clip(np.ceil(v1) + 1, 0, self.H).astype(int)
        visible = ok.any(1) & (u1 > u0) & (v1 > v0)
        return np.stack([v0, v1, u0, u1], 1), visible

    # -- intersections ----------------------------------------------------------------------
    def cast(self, T_wc: np.ndarray, occluder: np.ndarray | None = None) -> Hits:
        """Hits for camera pose T_wc. ``occluder``: (center (3,), radius) of a sphere fixed to the
        camera (the hand of a walking person), in camera coordinates."""
        world, H, W = self.world, self.H, self.W
        R = T_wc[:3, :3].astype(np.float32)
        o = T_wc[:3, 3].astype(np.float32)
        d = self.rays @ R.T
        depth = np.full((H, W), np.inf, np.float32)
        material = np.full((H, W), SKY, np.int8)
        obj = np.full((H, W), -1, np.int32)

        self._planes(d, o, depth, material)
        n_box = len(world.box_yaw)
        if n_box:
            near = np.linalg.norm(world.box_center[:, [0, 2]] - T_wc[[0, 2], 3], axis=1) < self.cull + self.box_radius
            idx = np.flatnonzero(near)
            win, vis = self._windows(self.box_corners[idx], T_wc)
            for b, (v0, v1, u0, u1) in zip(idx[vis], win[vis]):
                self._box(b, d[v0:v1, u0:u1], o, depth[v0:v1, u0:u1], obj[v0:v1, u0:u1], material[v0:v1, u0:u1])
        if len(world.sphere_radius):
            c, r = world.sphere_center, world.sphere_radius
            near = np.linalg.norm(c[:, [0, 2]] - T_wc[[0, 2], 3], axis=1) < self.cull + r
            idx = np.flatnonzero(near)
            win, vis = self._windows(c[idx, None, :] + _CUBE[None] * r[idx, None, None], T_wc)
            for k, (v0, v1, u0, u1) in zip(idx[vis], win[vis]):
                self._sphere(c[k] - o, r[k], d[v0:v1, u0:u1], depth[v0:v1, u0:u1], obj[v0:v1, u0:u1], material[v0:v1, u0:u1], n_box + k,
                             world.sphere_material[k])
        if occluder is not None:
            center_c, radius = occluder
            self._sphere(np.asarray(center_c, np.float32), radius, self.rays, depth, obj, material, -2, BLOB)
        with np.errstate(invalid="ignore"):  # rays that hit nothing: inf depth x 0 components, NaN points no shader reads
            points = o + depth[..., None] * d
        return Hits(depth, material, obj, points, d, self.inv_norm)

    def _planes(self, d, o, depth, material):
        """Ground (a height field that follows the path, flat where the path is) and ceiling."""
        world = self.world
        dy = d[..., 1]
        down = dy > 1e-6
        y0 = world.ground_height(np.array([o[0]]), np.array([o[2]]))[0]
        lam = np.where(down, (y0 - o[1]) / np.where(down, dy, 1.0), np.inf).astype(np.float32)
        if not world.flat:
            lam = self._sloping_ground(d, o, down, np.minimum(lam, np.float32(self.max_depth)))
        hit = down & (lam > NEAR) & (lam < self.max_depth)
        depth[hit] = lam[hit]
        material[hit] = GROUND
        if world.ceiling_y is not None:
            up = dy < -1e-6
            lam = np.where(up, (world.ceiling_y - o[1]) / np.where(up, dy, -1.0), np.inf)
            hit = up & (lam > NEAR) & (lam < np.minimum(depth, self.max_depth))
            depth[hit] = lam[hit]
            material[hit] = CEILING

    def _sloping_ground(self, d, o, down, lam, iters: int = 8, tol: float = 1e-3):
        """Where each downward ray meets a ground that follows the path's slopes: Newton's method on
        the ray's height above the ground, from ``lam`` (its hit on the level plane under the camera,
        clipped to the depth range), each ray until it is within ``tol`` metres. A ray that does not
        settle misses."""
        world = self.world
        out = np.full(lam.shape, np.inf, np.float32).ravel()
        idx = np.flatnonzero(down.ravel())
        at, dr = lam.ravel()[idx], d.reshape(-1, 3)[idx]
        for _ in range(iters):
            yg, gx, gz = world.ground_gradient(o[0] + at * dr[:, 0], o[2] + at * dr[:, 2])
            gap = o[1] + at * dr[:, 1] - yg  # metres the ray is above the ground (y down: negative)
            done = np.abs(gap) <= tol
            out[idx[done]] = at[done]
            rate = dr[:, 1] - gx * dr[:, 0] - gz * dr[:, 2]  # how fast the ray descends towards the ground
            go = ~done & (rate > 1e-6)  # the rest, and rays parallel to the slope or climbing away from it, miss
            idx, at, dr = idx[go], (at[go] - gap[go] / rate[go]).astype(np.float32), dr[go]
            if not len(idx):
                break
        return out.reshape(lam.shape)

    def _box(self, b, d, o, depth, obj, material):
        """Slab test in the box's frame; boxes only turn about the vertical axis."""
        world = self.world
        c, s = np.float32(np.cos(world.box_yaw[b])), np.float32(np.sin(world.box_yaw[b]))
        hx, hy, hz = (np.float32(v) for v in world.box_half[b])
        rel = o - world.box_center[b].astype(np.float32)
        ox, oy, oz = c * rel[0] - s * rel[2], rel[1], s * rel[0] + c * rel[2]
        dx = c * d[..., 0] - s * d[..., 2]
        dz = s * d[..., 0] + c * d[..., 2]
        dy = d[..., 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            ix, iy, iz = 1.0 / dx, 1.0 / dy, 1.0 / dz
            ax, bx = (-hx - ox) * ix, (hx - ox) * ix
            ay, by = (-hy - oy) * iy, (hy - oy) * iy
            az, bz = (-hz - oz) * iz, (hz - oz) * iz
        tmin = np.maximum(np.maximum(np.minimum(ax, bx), np.minimum(ay, by)), np.minimum(az, bz))
        tmax = np.minimum(np.minimum(np.maximum(ax, bx), np.maximum(ay, by)), np.maximum(az, bz))
        hit = (tmax >= tmin) & (tmin > NEAR) & (tmin < depth)
        if hit.any():
            depth[hit] = tmin[hit]
            obj[hit] = b
            material[hit] = world.box_material[b]

    def _sphere(self, c, r, d, depth, obj, material, obj_id, mat):
        """Ray o + t d against a sphere at ``c`` relative to the ray origin."""
        dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
        a = dx * dx + dy * dy + dz * dz
        bq = dx * c[0] + dy * c[1] + dz * c[2]
        disc = bq * bq - a * (float(c @ c) - r * r)
        ok = disc > 0
        t = (bq - np.sqrt(np.where(ok, disc, 0))) / a
        hit = ok & (t > NEAR) & (t < depth)
        if hit.any():
            depth[hit] = t[hit]
            obj[hit] = obj_id
            material[hit] = mat

    def shade(self, hits: Hits, T_wc: np.ndarray) -> np.ndarray:
        """(H, W, 3) linear RGB in [0, 1]."""
        return shading.shade(self.world, self.camera, hits, T_wc)

    def render(self, T_wc: np.ndarray, occluder=None) -> tuple[np.ndarray, Hits]:
        hits = self.cast(T_wc, occluder)
        return self.shade(hits, T_wc), hits
