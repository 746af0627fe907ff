#!/usr/bin/python3
"""Throughput of a sequence: `clshade render-seq` (one process, PoCL on every core) against
clshade.distributed.render_sequence on a LocalCluster of one worker per core (PoCL one thread
each), on the same manifest, alternated.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_sequence.py [--frames 48] [--size 960x540]
        [--lights 32] [--runs 3] [--cli build/clshade]

The manifest's frames share one G-buffer file (bench/scenes/directional.json's geometry, written
by `clshade gbuffer`) and move the eye and the lights every frame. The cluster is started before
the timed runs (its start is printed apart); each timed run includes reading the manifest, every
frame's G-buffer file, shading and writing the EXRs whole.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def make_manifest(folder, cli, frames, size, lights):
    w, h = map(int, size.split("x"))
    with open(os.path.join(HERE, "scenes", "directional.json")) as f:
        d = json.load(f)
    d["geometry"]["width"], d["geometry"]["height"] = w, h
    geo_scene = os.path.join(folder, "geometry.json")
    with open(geo_scene, "w") as f:
        json.dump(d, f)
    subprocess.run([cli, "gbuffer", geo_scene, "-o", os.path.join(folder, "g.exr")], check=True)
    del d["geometry"]
    d["gbuffer"] = "g.exr"
    d["camera"] = None
    del d["camera"]
    side = 6
    base = [{"type": "point", "position": [-4 + 8 * (i % side) / side, 3, -4 + 8 * (i // side) / side],
             "intensity": [0.1, 0.1, 0.1], "attenuation": [1, 0.1, 0.05]} for i in range(lights)]
    with open(os.path.join(folder, "scene.json"), "w") as f:
        json.dump(dict(d, lights=base), f)
    fr = []
    for k in range(frames):
        ls = json.loads(json.dumps(base))
        for i, light in enumerate(ls):
            light["position"][1] = 2 + 0.02 * ((k + i) % 50)
        fr.append({"eye": [0.01 * k, 2.2, 9], "lights": ls})
    path = os.path.join(folder, "seq.json")
    with open(path, "w") as f:
        json.dump({"scene": "scene.json", "frames": fr}, f)
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--size", default="960x540")
    ap.add_argument("--lights", type=int, default=32)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--cli", default=os.path.join(HERE, "..", "build", "clshade"))
    a = ap.parse_args()

    import clshade.distributed as cd

    work = tempfile.mkdtemp(prefix="clshade-bench-seq-")
    try:
        manifest = make_manifest(work, a.cli, a.frames, a.size, a.lights)
        out = os.path.join(work, "out")
        t0 = time.perf_counter()
        client = cd.local_client(a.workers)
        print(f"LocalCluster of {a.workers} workers started in {time.perf_counter() - t0:.2f} s")
        seq, dask = [], []
        for _ in range(a.runs):
            for name, times in (("render-seq", seq), ("dask", dask)):
                shutil.rmtree(out, ignore_errors=True)
                os.mkdir(out)
                pattern = os.path.join(out, "f_%04d.exr")
                t0 = time.perf_counter()
                if name == "render-seq":
                    subprocess.run([a.cli, "render-seq", manifest, "-o", pattern], check=True)
                else:
                    cd.render_sequence(manifest, pattern, client=client)
                times.append(time.perf_counter() - t0)
                print(f"{name:10s} {a.frames} frames {a.size}, {a.lights} lights: {times[-1]:.2f} s, "
                      f"{a.frames / times[-1]:.2f} frames/s")
        ms, md = statistics.median(seq), statistics.median(dask)
        print(f"median: render-seq {a.frames / ms:.2f} frames/s, dask {a.frames / md:.2f} frames/s: "
              f"dask at {ms / md:.3f} of render-seq's throughput")
        client.close()
        client.cluster.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
