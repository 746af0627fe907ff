#!/usr/bin/python3
"""Generates the lecture example's textures (examples/lecture/textures/), procedurally, so that
the project owns them:

  stone-128px.png      128x128 8-bit RGB: grey-brown stones (Voronoi cells with dark mortar
                       between them) roughened by value noise; tiles seamlessly (repeat wrap).
  webgl-logo-512px.png 512x512 8-bit RGBA: a logo-like emblem (a red ring, a blue disc and
                       three coloured wedges, no letters) on a transparent white background
                       (RGB 1, alpha 0), antialiased edges.

Run with Debian's Python (numpy and the OpenImageIO bindings): /usr/bin/python3 scripts/make_textures.py
The output is deterministic (fixed seeds).
"""
import os
import sys

import numpy as np
import OpenImageIO as oiio


def value_noise(size, cells, rng):
    """Tileable value noise: a random lattice of cells x cells, smoothly interpolated."""
    lattice = rng.random((cells, cells))
    t = np.arange(size) * cells / size
    i0 = np.floor(t).astype(int)
    f = t - i0
    f = f * f * (3 - 2 * f)  # smoothstep
    i1 = (i0 + 1) % cells
    fy, fx = np.meshgrid(f, f, indexing="ij")
    a = lattice[np.ix_(i0, i0)]
    b = lattice[np.ix_(i0, i1)]
    c = lattice[np.ix_(i1, i0)]
    d = lattice[np.ix_(i1, i1)]
    return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy


def stone(size=128, seed=7):
    rng = np.random.default_rng(seed)
    # Voronoi cells on a torus (so the texture repeats without a seam).
    n = 14
    sites = rng.random((n, 2)) * size
    shade = 0.55 + 0.35 * rng.random(n)
    tint = rng.random(n)
    ys, xs = np.mgrid[0:size, 0:size].astype(float) + 0.5
    d = np.empty((n, size, size))
    for k, (sx, sy) in enumerate(sites):
        dx = np.abs(xs - sx)
        dy = np.abs(ys - sy)
        dx = np.minimum(dx, size - dx)
        dy = np.minimum(dy, size - dy)
        d[k] = np.hypot(dx, dy)
    order = np.argsort(d, axis=0)
    nearest = order[0]
    d_sorted = np.take_along_axis(d, order[:2], axis=0)
    edge = d_sorted[1] - d_sorted[0]  # distance to the cell border (roughly)
    mortar = np.clip(edge / 3.0, 0, 1)
    noise = 0.5 * value_noise(size, 8, rng) + 0.3 * value_noise(size, 16, rng) + 0.2 * value_noise(size, 32, rng)
    base = shade[nearest] * (0.75 + 0.5 * noise)
    base = base * (0.35 + 0.65 * mortar)
    warm = tint[nearest]
    rgb = np.stack([base * (1.0 + 0.10 * warm), base * (0.95 + 0.05 * warm), base * (0.85 - 0.05 * warm)], axis=-1)
    return np.clip(rgb, 0, 1)


def logo(size=512):
    ys, xs = np.mgrid[0:size, 0:size].astype(float) + 0.5
    c = size / 2
    x = (xs - c) / c
    y = (c - ys) / c
    r = np.hypot(x, y)
    ang = np.arctan2(y, x)
    rgba = np.zeros((size, size, 4))
    rgba[..., :3] = 1.0  # transparent white: straight-alpha colour where nothing is painted

    def paint(mask, colour):
        # 4x4 supersampling would be nicer; a soft edge from the signed distance is enough here.
        a = np.clip(mask, 0, 1)[..., None]
        col = np.array(colour, float)
        rgba[...] = rgba * (1 - a) + np.concatenate([col[:3], [1.0]]) * a

    px = 1.0 / c  # one pixel in these units, for anti-aliased edges
    ring = np.minimum((r - 0.72) / px, (0.92 - r) / px)
    paint(ring, (0.87, 0.13, 0.16))
    disc = (0.55 - r) / px
    paint(disc, (0.10, 0.30, 0.75))
    colours = [(0.98, 0.80, 0.10), (0.20, 0.70, 0.30), (0.95, 0.95, 0.95)]
    for k, col in enumerate(colours):
        centre = np.pi / 2 + k * 2 * np.pi / 3
        da = np.angle(np.exp(1j * (ang - centre)))
        wedge = np.minimum((0.35 - np.abs(da)) * r / px, (0.48 - r) / px)
        wedge = np.minimum(wedge, (r - 0.12) / px)
        paint(wedge, col)
    return np.clip(rgba, 0, 1)


def write_png(path, pixels):
    h, w, ch = pixels.shape
    spec = oiio.ImageSpec(w, h, ch, "uint8")
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, spec):
        sys.exit("cannot write " + path + ": " + oiio.geterror())
    data = np.round(pixels * 255).astype(np.uint8)
    if not out.write_image(data):
        sys.exit("cannot write " + path + ": " + out.geterror())
    out.close()


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "examples", "lecture", "textures")
    os.makedirs(root, exist_ok=True)
    write_png(os.path.join(root, "stone-128px.png"), stone())
    write_png(os.path.join(root, "webgl-logo-512px.png"), logo())
    for name in ("stone-128px.png", "webgl-logo-512px.png"):
        p = os.path.join(root, name)
        print(os.path.normpath(p), os.path.getsize(p), "bytes")


if __name__ == "__main__":
    main()
