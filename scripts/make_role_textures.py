#!/usr/bin/python3
"""Generates the texture-roles example's textures (examples/roles/textures/), procedurally, so
that the project owns them:

  tiles-normal-256px.png   256x256 8-bit RGB tangent-space normal map ("+y", OpenGL's
                           convention) of bevelled square tiles with a little surface noise;
                           raw values (the scene says "color_space": "raw"); tiles seamlessly.
  dimples-height-128px.png 128x128 8-bit grey height field: a hexagonal pattern of round dimples
                           (1 the surface, lower in the dimples); tiles seamlessly.
  lightmap-64px.exr        64x64 float RGB light map (linear, HDR): the baked light of a warm
                           lamp above the floor, soft shadows of the sphere and of the box, and
                           a cool sky fill; values up to about 4.

Run with Debian's Python and its packages python3-numpy and python3-openimageio:
  /usr/bin/python3 scripts/make_role_textures.py
The output is deterministic (fixed seeds).
"""
import os
import sys

import numpy as np
import OpenImageIO as oiio


def write(path, pixels, fmt):
    h, w, c = pixels.shape
    out = oiio.ImageOutput.create(path)
    if out is None:
        sys.exit("cannot create " + path + ": " + oiio.geterror())
    spec = oiio.ImageSpec(w, h, c, fmt)
    if path.endswith(".exr"):
        spec.attribute("compression", "zip")
    if not out.open(path, spec) or not out.write_image(pixels.astype(np.float32)):
        sys.exit("cannot write " + path + ": " + out.geterror())
    out.close()


def tile_heights(size=256, tiles=4, seed=3):
    rng = np.random.default_rng(seed)
    ys, xs = np.mgrid[0:size, 0:size].astype(float) + 0.5
    period = size / tiles
    fx = (xs % period) / period
    fy = (ys % period) / period
    # Distance to the tile's edge, 0 at the grout line; a bevel of 12% of the tile.
    edge = np.minimum(np.minimum(fx, 1 - fx), np.minimum(fy, 1 - fy))
    h = np.clip(edge / 0.12, 0, 1)
    h = h * h * (3 - 2 * h)
    # A little tileable noise on the tiles' faces.
    lattice = rng.random((16, 16))
    t = np.arange(size) * 16 / size
    i0 = np.floor(t).astype(int)
    f = t - i0
    i1 = (i0 + 1) % 16
    fyy, fxx = np.meshgrid(f, f, indexing="ij")
    noise = (lattice[np.ix_(i0, i0)] * (1 - fxx) + lattice[np.ix_(i0, i1)] * fxx) * (1 - fyy) + (
        lattice[np.ix_(i1, i0)] * (1 - fxx) + lattice[np.ix_(i1, i1)] * fxx) * fyy
    return h + 0.04 * noise


def normal_map(h, strength=6.0):
    # Central differences with wrap-around; image rows run downwards, v upwards (flip_y), so
    # the v derivative is the negated row derivative.
    dx = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / 2
    dv = -(np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) / 2
    n = np.stack([-strength * dx, -strength * dv, np.ones_like(h)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return 0.5 * n + 0.5


def dimples(size=128, radius=0.2):
    ys, xs = np.mgrid[0:size, 0:size].astype(float) + 0.5
    u = xs / size
    v = ys / size
    h = np.ones((size, size))
    # Centres on a lattice that tiles the unit square: 4 columns, 4 rows, odd rows shifted.
    for j in range(-1, 5):
        for i in range(-1, 5):
            cx = (i + 0.5 * (j % 2) + 0.25) / 4
            cy = (j + 0.5) / 4
            d = np.hypot(u - cx, v - cy) / (radius / 2)
            h = np.minimum(h, np.where(d < 1, 1 - 0.6 * (1 - d * d), 1))
    return h


def light_map(size=64):
    ys, xs = np.mgrid[0:size, 0:size].astype(float) + 0.5
    # The floor (examples/roles/scene.json): the plane y = 0 through (-0.5, 0, 0.5) with u_axis
    # [1, 0, 0], so u = x + 0.5 and v = 0.5 - z (B = n x T = (0, 0, -1)); under flip_y the image's
    # row r (from the top) is v = 1 - (r + 0.5) / size.
    x = xs / size - 0.5
    z = ys / size - 0.5
    lamp = np.array([0.15, 0.9, 0.35])
    d2 = (x - lamp[0]) ** 2 + lamp[1] ** 2 + (z - lamp[2]) ** 2
    cosine = lamp[1] / np.sqrt(d2)
    warm = 3.2 * cosine / d2

    # Soft shadows cast from the lamp by the sphere (centre (-0.2, 0.15, 0.05), r 0.15) and the
    # box ([0.05, 0.35] x [0, 0.3] x [-0.25, 0.05]): each blocker's centre projected onto the
    # floor along the lamp's rays, a soft disc there.
    def shadow(c, r):
        t = lamp[1] / (lamp[1] - c[1])
        px = lamp[0] + t * (c[0] - lamp[0])
        pz = lamp[2] + t * (c[2] - lamp[2])
        return np.clip((np.hypot(x - px, z - pz) - 0.7 * r * t) / (0.6 * r * t), 0, 1)

    occl = shadow((-0.2, 0.15, 0.05), 0.15) * shadow((0.2, 0.15, -0.1), 0.17)
    sky = np.array([0.12, 0.16, 0.26])
    return np.stack([warm * 1.0, warm * 0.78, warm * 0.5], axis=-1) * occl[..., None] + sky


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "roles", "textures")
    os.makedirs(root, exist_ok=True)
    write(os.path.join(root, "tiles-normal-256px.png"), normal_map(tile_heights()), oiio.UINT8)
    write(os.path.join(root, "dimples-height-128px.png"), dimples()[..., None], oiio.UINT8)
    write(os.path.join(root, "lightmap-64px.exr"), light_map(), oiio.FLOAT)


if __name__ == "__main__":
    main()
