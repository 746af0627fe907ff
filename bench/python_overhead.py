#!/usr/bin/python3
"""What Python adds to a frame: Renderer.shade's wall time against the frame's device time
(r.stats, the profiling events of its culling and shading kernels), on a 1080p frame with 128
point lights (bench/scenes/directional.json's geometry, lights on a grid above it).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--frames N] [--lights L]

Prints, per input form (planar arrays read in place; interleaved ones copied) and output (a new
array each frame; one kept and passed as out=), the median wall and device times and the
overhead (wall - device) / device. Frames alternate between the forms, so drift in the machine's
speed falls on all alike.
"""

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np

import clshade

HERE = os.path.dirname(os.path.abspath(__file__))


def scene_dict(lights):
    with open(os.path.join(HERE, "scenes", "directional.json")) as f:
        d = json.load(f)
    side = int(np.ceil(np.sqrt(lights)))
    d["lights"] = [{"type": "point", "position": [-4 + 8 * (i % side) / side, 3, -4 + 8 * (i // side) / side],
                    "intensity": [0.05, 0.05, 0.05], "attenuation": [1, 0.1, 0.05]} for i in range(lights)]
    return d


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--lights", type=int, default=128)
    a = ap.parse_args()
    scene = clshade.Scene.from_dict(scene_dict(a.lights))
    g = clshade.raycast(scene)
    inter = {k: (np.ascontiguousarray(np.moveaxis(v, 0, -1)) if v.ndim == 3 else v) for k, v in g.items()}
    ctx = clshade.Context()
    r = clshade.Renderer(ctx, scene)
    h, w = g["material"].shape
    print(f"cpu: {cpu_model()}, {os.cpu_count()} cores; device: {ctx.device['name']}; {w}x{h}, {a.lights} lights")
    kept = np.empty((h, w, 4), np.float32)
    forms = {"planar, new array": (g, None), "planar, out=": (g, kept),
             "interleaved, new array": (inter, None), "interleaved, out=": (inter, kept)}
    for gb, out in forms.values():  # warm-up: the kernel's first launch, the page faults
        r.shade(gb, out=out)
    times = {k: ([], []) for k in forms}
    for _ in range(a.frames):
        for name, (gb, out) in forms.items():
            t0 = time.perf_counter()
            r.shade(gb, out=out)
            wall = (time.perf_counter() - t0) * 1e3
            times[name][0].append(wall)
            times[name][1].append(r.stats["frame"]["device_ms"])
    for name, (wall, dev) in times.items():
        mw, md = statistics.median(wall), statistics.median(dev)
        over = statistics.median([(x - y) / y for x, y in zip(wall, dev)])
        print(f"{name:24s} wall {mw:8.2f} ms  device {md:8.2f} ms  overhead {100 * over:6.2f}% (median of {a.frames})")


if __name__ == "__main__":
    main()
