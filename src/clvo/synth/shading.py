"""Surface colours of ray hits: procedural materials, a sun, sky and haze.

Texture contrast at scales finer than the pixel footprint is faded to the mean (a cheap stand-in
for mip-mapping), so distant surfaces do not alias into flicker between frames.
"""

import numpy as np

from . import textures as tx
from .world import BLOB, CAR, CEILING, FACADE, FOLIAGE, GROUND, POLE, SKY, TRUNK, WALL


def _mix(a, b, t):
    return a + (b - a) * t[..., None]


def _blend(col, b, t):
    """In place: col <- col + (b - col) t."""
    col += (b - col) * t[:, None]
    return col


def _lambert(world, normal: np.ndarray) -> np.ndarray:
    return (world.ambient + world.direct * np.clip(normal @ world.sun.astype(np.float32), 0, None)).astype(np.float32)


def _shade_matte(world, X, fp):
    """Shadows cast on the ground by trees and buildings, as blobs of a few metres fixed in the
    world (a cheap stand-in for shadow rays): 1 in the light, ``1 - world.shade`` in shade."""
    m = tx.sample(world.tiles[3], X[:, 0] * (1 / 3.0) + 71.0, X[:, 2] * (1 / 3.0) + 23.0)
    return 1.0 - world.shade * tx.step(m - 0.35, np.maximum(fp * (1 / 3.0), 0.03))


def _ground_street(world, X, fp):
    _, s, d = world.path_coords(X[:, 0], X[:, 2])
    s, d = s.astype(np.float32), d.astype(np.float32)
    ad = np.abs(d)
    hw, pv = world.half_width, world.pavement
    n = world.noise(X[:, 0], X[:, 2], fp)
    asphalt = world.asphalt + 0.08 * n
    col = np.repeat(asphalt[:, None], 3, 1)
    lane = tx.step(0.07 - np.abs(ad - hw / 2), fp) * tx.stripes(s, 9.0, 0.4, fp)
    edge = tx.step(0.08 - np.abs(ad - (hw - 0.35)), fp)
    paint = np.maximum(lane, edge) * tx.fade(fp, 0.3)
    col = _mix(col, np.array([0.85, 0.85, 0.8], np.float32), paint)
    kerb = (ad >= hw) & (ad < hw + 0.25)
    pav = (ad >= hw + 0.25) & (ad < hw + pv)
    grass = ad >= hw + pv
    col[kerb] = (0.62 + 0.08 * n[kerb])[:, None]
    if pav.any():
        t = tx.tiles_pattern(s[pav], d[pav], 0.5, 0.02, fp[pav])
        t = 1 - (1 - t) * tx.fade(fp[pav], 0.1)
        col[pav] = ((0.50 + 0.07 * n[pav]) * (0.75 + 0.25 * t))[:, None] * np.array([1.0, 0.97, 0.93], np.float32)
    if grass.any():
        col[grass] = np.array([0.26, 0.34, 0.16], np.float32) * (0.8 + 0.35 * n[grass])[:, None]
    if world.shade > 0:
        col *= _shade_matte(world, X, fp)[:, None]
    return col


def _ground_floor(world, X, fp):
    n = world.noise(X[:, 0], X[:, 2], fp)
    t = tx.tiles_pattern(X[:, 0], X[:, 2], 0.6, 0.015, fp)
    t = 1 - (1 - t) * tx.fade(fp, 0.12)
    return np.array([0.55, 0.5, 0.44], np.float32) * ((0.85 + 0.12 * n) * (0.7 + 0.3 * t))[:, None]


def _ceiling(world, X, fp):
    t = tx.tiles_pattern(X[:, 0], X[:, 2], 0.6, 0.02, fp)
    t = 1 - (1 - t) * tx.fade(fp, 0.12)
    panel = tx.tiles_pattern(X[:, 0] + 0.3, X[:, 2] + 0.3, 2.4, 1.8, fp)
    v = (0.72 + 0.05 * world.noise(X[:, 0], X[:, 2], fp)) * (0.8 + 0.2 * t) + 0.2 * panel
    return np.repeat(v[:, None], 3, 1)


def _box_local(world, row, X, view):
    """Face coordinates of box hits (``row``: the box table gathered per pixel, one row per
    field): u along the face, v height above the box's bottom, the face axis, its Lambert term
    and |cos| to the view ray (``view``, unit directions). Boxes turn about the vertical only, so
    a face normal is a signed box axis and its dot products come from the vectors rotated into
    the box frame."""
    c, s = row[0], row[1]
    rx, ry, rz = X[:, 0] - row[2], X[:, 1] - row[3], X[:, 2] - row[4]
    hx, hy, hz = row[5], row[6], row[7]
    px = c * rx - s * rz
    pz = s * rx + c * rz
    ax, ay, az = np.abs(px) / hx, np.abs(ry) / hy, np.abs(pz) / hz
    on_x = (ax >= ay) & (ax >= az)
    axis = np.where(on_x, 0, np.where(ay >= az, 1, 2)).astype(np.int8)
    sign = np.sign(np.choose(axis, (px, ry, pz)))
    sun = world.sun.astype(np.float32)
    sun_box = np.choose(axis, (c * sun[0] - s * sun[2], sun[1], s * sun[0] + c * sun[2]))
    lam = world.ambient + world.direct * np.clip(sign * sun_box, 0, None)
    v0, v2 = view[:, 0], view[:, 2]
    cos = np.abs(np.choose(axis, (c * v0 - s * v2, view[:, 1], s * v0 + c * v2)))
    u = np.where(on_x, pz + hz, px + hx)
    v = hy - ry
    return u, v, axis, lam.astype(np.float32), cos


def _facade(world, row, u, v, axis, fp):
    base = row[8:11].T
    spacing, floor_h, kind, off = row[11], row[12], row[13], row[14]
    uo = u + off
    n = world.noise(uo, v, fp, scales=(0.06, 0.6), weights=(0.55, 0.45))
    tone = np.ones_like(u)
    b = np.flatnonzero(kind == 0)  # brick: only where a facade is brick
    if len(b):
        ub, vb, fb = uo[b], v[b], fp[b]
        brick = 1 - (1 - tx.bricks(ub, vb, fb)) * tx.fade(fb, 0.07)
        brick_tone = 0.85 + 0.15 * tx.sample(world.tiles[2], np.floor(ub * (1 / 0.24)) * 3.1, np.floor(vb * (1 / 0.075)) * 1.7)
        tone[b] = brick * brick_tone * 0.9 + (1 - brick) * 1.15
    sd = np.flatnonzero(kind == 2)  # siding
    if len(sd):
        tone[sd] = 1 - 0.25 * tx.stripes(v[sd], 0.18, 0.15, fp[sd]) * tx.fade(fp[sd], 0.12)
    col = base * (tone * (0.88 + 0.14 * n))[:, None]
    glass, frame = tx.window_grid(u, v, spacing, floor_h, 1.3, 1.5, 0.9, fp)
    slot = np.floor(u / spacing)
    ds = np.flatnonzero(((slot.astype(np.int32) & 3) == 1) & (v < floor_h))  # ground-floor door bays
    door = np.zeros_like(u)
    du = (u[ds] - slot[ds] * spacing[ds]) - 0.5 * spacing[ds]
    door[ds] = tx.box_coverage(du, -0.6, 0.6, fp[ds]) * tx.step(2.3 - v[ds], fp[ds])
    glass[ds] = 0
    frame[ds] = 0
    res = tx.fade(fp, 0.8)
    f, g, dr = frame * res, glass * res, door * res  # disjoint regions: one blend for all three
    refl = 0.13 + 0.06 * n
    wood = 0.85 + 0.15 * n
    col *= (1 - f - g - dr)[:, None]
    col[:, 0] += f * 0.86 + g * refl + dr * (0.28 * wood)
    col[:, 1] += f * 0.86 + g * (refl * 1.1) + dr * (0.17 * wood)
    col[:, 2] += f * 0.84 + g * (refl * 1.3) + dr * (0.1 * wood)
    roof = axis == 1
    col[roof] = (0.35 + 0.05 * n[roof])[:, None]
    return col


def _car(world, row, u, v, fp):
    """Body (param 0 = 0: wheels and sills below 0.35 m) or cabin (param 0 = 1: side windows)."""
    base = row[8:11].T
    cabin = row[11] > 0.5
    n = world.noise(u, v, fp)
    col = base * (0.9 + 0.08 * n)[:, None]
    window = cabin * tx.box_coverage(v, 0.08, 0.55, fp) * tx.box_coverage(tx._frac(u / 1.1) * 1.1, 0.09, 1.1, fp)
    wheel = ~cabin * tx.step(0.35 - v, fp)
    col = _mix(col, np.full(3, 0.1, np.float32), window * 0.9)
    col = _mix(col, np.full(3, 0.06, np.float32), wheel)
    return col


def _wall(world, row, u, v, fp):
    base = row[8:11].T
    kind, off = row[12], row[13]
    n = world.noise(u + off, v, fp)
    col = base * (0.88 + 0.12 * n)[:, None]
    skirt = tx.step(0.12 - v, fp)
    _blend(col, (0.22 + 0.05 * n)[:, None], skirt)
    door = (kind == 1) * tx.box_coverage(u, 0.3, 1.2, fp) * tx.step(2.1 - v, fp)
    grain = 0.8 + 0.2 * tx.sample(world.tiles[2], u * 40, v * 2)
    col = _mix(col, np.array([0.45, 0.3, 0.18], np.float32) * grain[:, None], door)
    poster = (kind == 2) * tx.box_coverage(u, 0.4, 1.1, fp) * tx.box_coverage(v, 1.2, 1.9, fp)
    pc = np.stack([0.5 + 0.4 * np.sin(off), 0.5 + 0.4 * np.sin(off * 1.7), 0.5 + 0.4 * np.sin(off * 2.3)], 1).astype(np.float32)
    pcol = pc * (0.6 + 0.4 * tx.stripes(v * 3 + u, 0.25, 0.5, fp * 3))[:, None] * (0.9 + 0.2 * n)[:, None]
    col = _mix(col, pcol, poster)
    return col


_BOX_SHADERS = {CAR: _car, WALL: _wall}


def _box_segment(world, code, obj, X, view, depth, f):
    """Colours of the hits on boxes of one material (``obj``: their box ids)."""
    row = np.take(world.box_table(), obj, axis=1)
    u, v, axis, lam, cos = _box_local(world, row, X, view)
    fp = depth / f / np.maximum(cos, 0.08)
    if code == FACADE:
        col = _facade(world, row, u, v, axis, fp)
    elif code in _BOX_SHADERS:
        col = _BOX_SHADERS[code](world, row, u, v, fp)
    else:  # poles and trunks
        col = row[8:11].T * (0.8 + 0.2 * world.noise(u * 3, v, fp))[:, None]
    return col * lam[:, None]


def shade(world, camera, hits, T_wc) -> np.ndarray:
    """Pixels are sorted by material once, so every material shades one contiguous slice without
    gathers of its own, and one permutation puts the colours back."""
    H, W = hits.depth.shape
    mat = hits.material.ravel()
    order = np.argsort(mat, kind="stable")
    bounds = np.concatenate([[0], np.cumsum(np.bincount(mat, minlength=BLOB + 1))])
    depth = np.take(hits.depth.ravel(), order)
    X = np.take(hits.points.reshape(-1, 3), order, axis=0)
    d = np.take(hits.dirs.reshape(-1, 3), order, axis=0)
    inv_norm = np.take(hits.inv_norm.ravel(), order)
    obj = np.take(hits.obj.ravel(), order)
    col = np.empty((H * W, 3), np.float32)
    f = float(camera.K[0, 0])
    sky_top, sky_hor = world.sky_top.astype(np.float32), world.sky_horizon.astype(np.float32)

    def segment(m):
        return slice(bounds[m], bounds[m + 1])

    s = segment(SKY)
    if s.stop > s.start:
        e = np.clip(-d[s, 1] * inv_norm[s] * 3.0, 0, 1)
        col[s] = _mix(np.broadcast_to(sky_hor, (len(e), 3)), sky_top, e)

    for m in (GROUND, CEILING):
        s = segment(m)
        if s.stop == s.start:
            continue
        fp = depth[s] / f / np.maximum(np.abs(d[s, 1] * inv_norm[s]), 0.08)
        if m == CEILING:
            col[s] = _ceiling(world, X[s], fp) * 0.9
        else:
            ground = _ground_street if world.style == "street" else _ground_floor
            col[s] = ground(world, X[s], fp) * _lambert(world, np.array([[0.0, -1.0, 0.0]], np.float32))[0]

    for m in (FACADE, CAR, POLE, TRUNK, WALL):
        s = segment(m)
        if s.stop > s.start:
            col[s] = _box_segment(world, m, obj[s], X[s], d[s] * inv_norm[s, None], depth[s], f)

    s = segment(FOLIAGE)
    if s.stop > s.start:
        k = obj[s] - len(world.box_yaw)
        Xs = X[s]
        n = world.noise(Xs[:, 0] + 0.7 * Xs[:, 2], Xs[:, 1], depth[s] / f, scales=(0.05, 0.18, 0.6), weights=(0.6, 0.5, 0.3))
        normal = (Xs - np.take(world.sphere_center, k, axis=0)) / np.take(world.sphere_radius, k)[:, None]
        base = np.take(world.sphere_color, k, axis=0).astype(np.float32)
        col[s] = base * np.clip(0.55 + 0.5 * n, 0.15, 1.4)[:, None] * _lambert(world, normal.astype(np.float32))[:, None]

    s = segment(BLOB)
    if s.stop > s.start:
        vv, uu = np.divmod(order[s], W)
        n = world.noise(uu.astype(np.float32) * 0.004, vv.astype(np.float32) * 0.004, np.zeros(len(vv), np.float32))
        col[s] = np.array([0.78, 0.58, 0.48], np.float32) * (0.85 + 0.12 * n)[:, None]

    lit = slice(bounds[GROUND], bounds[BLOB])  # every surface but sky and the hand takes haze
    _blend(col[lit], sky_hor, 1.0 - np.exp(depth[lit] * np.float32(-1 / world.haze_m)))
    inverse = np.empty_like(order)
    inverse[order] = np.arange(len(order), dtype=order.dtype)
    return np.take(col, inverse, axis=0).reshape(H, W, 3)
