#!/usr/bin/python3
"""Error against run time for each precision mode: the report of docs/BENCHMARKS.md.

    python3 bench/report.py [--build build] [--out build/report] [--quick] [--docs]

For a fixed set of scenes (the lecture example and that geometry with 16 and 128 point lights
spread above it) it renders each mode with `clshade render --precision MODE --repeat N --json`,
renders the double reference once with `clshade reference`, and compares with
`clshade compare --json` (SPEC s.2's figures). A light-count sweep times each mode from 0 to 1024
lights, and the machine's ceilings (bench_frame's copy and FMA kernels) are measured in the same
run. A culled series times the same geometry with ranged point lights just above the ground, from
16 to 16,384 lights, with culling on and with `--culling off`. It writes, into --out:
  report.json        every figure
  report.md          the tables
  error_vs_time.png  max relative error against kernel time, one panel per scene, one point per
                     mode, the Pareto front joined
  heatmap.png        the per-pixel relative error of the least accurate mode on the 128-light scene
  time_vs_lights.png kernel time against light count per mode, the culled series and its
                     unculled run, with the bandwidth and arithmetic floors drawn from the
                     measured ceilings
With --docs, the plots are also copied to docs/report/ and the tables written into
docs/BENCHMARKS.md between its report markers. --quick: fewer repeats and light counts (CI).
Needs Debian's python3-matplotlib.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (name, clshade render options): each precision mode, the general variant (run-time power, the
# specialised kernel's integer power being the default's), and the light cutoff's budget.
MODES = [
    ("precise", ["--precision", "precise"]),
    ("precise-general", ["--precision", "precise", "--variant", "general"]),
    ("fast", ["--precision", "fast"]),
    ("poly-pow", ["--precision", "poly-pow"]),
    ("schlick-pow", ["--precision", "schlick-pow"]),
    ("half-gbuffer", ["--precision", "half-gbuffer"]),
    ("fp64", ["--precision", "fp64"]),
    ("cutoff-1e-4", ["--light-cutoff", "1e-4"]),
    ("cutoff-1e-3", ["--light-cutoff", "1e-3"]),
]
# Modes left out of the light-count sweep: the cutoffs (the sweep's lights have no reach to
# budget) and fp64, the scalar double kernel (some 100 ns per pixel-light on 2 cores: minutes
# at 1024 lights, and its time on the three scenes says as much).
NOT_SWEPT = ("cutoff-1e-4", "cutoff-1e-3", "fp64")

# What the kernel reads and writes per pixel (10 float planes, an int material, float4 out) and
# does per pixel-light (docs/BENCHMARKS.md: about 60 vector operations per packet-light in the
# specialised Phong loop, each one lane-operation per pixel).
BYTES_PER_PIXEL = 60
OPS_PER_PIXEL_LIGHT = 60


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit("report: %s failed (%d): %s" % (" ".join(cmd), r.returncode, r.stderr.strip()))
    return r.stdout


def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown CPU"


def lecture():
    with open(os.path.join(ROOT, "examples", "lecture", "scene.json")) as f:
        s = json.load(f)
    for t in s["textures"]:
        t["path"] = os.path.join(ROOT, "examples", "lecture", t["path"])
    return s


def scene_with_lights(n, seed=20261215):
    """The lecture geometry with n point lights above it: attenuated, no range, so that the
    light cutoff has something to cull; intensities near 1 / sqrt(n)."""
    s = lecture()
    rng = random.Random(seed)
    ip = 1.5 / max(1.0, n ** 0.5)
    s["lights"] = [{"type": "point",
                    "position": [rng.uniform(-4, 4), rng.uniform(0.2, 3.5), rng.uniform(-4, 4)],
                    "intensity": [ip, ip, ip], "attenuation": [1, 0.3, 0.3]} for _ in range(n)]
    return s


# The culled series' light counts (--culling off runs the same scenes; CULL_REPEAT: fewer timed
# frames where a frame with culling off takes seconds).
CULL_COUNTS = [16, 64, 256, 1024, 4096, 16384]
CULL_COUNTS_QUICK = [16, 256]


def cull_range(n):
    """The culled series' range: 1 up to 4,096 lights (the culled frame shades 1-2% of the
    lights per surface pixel), then shrinking with 1 / sqrt(n) as bench_frame's culling frames
    shrink theirs (half the range for four times the lights): 0.75 at 16,384 lights."""
    return min(1.0, 0.75 * (16384.0 / n) ** 0.5)


def scene_with_ranged_lights(n, seed=20261221):
    """The lecture geometry with n ranged point lights just above its ground (y = -1): x and z
    in [-5, 5], 0.05 to 1.2 above it, as bench_frame's culling frames place theirs; attenuation
    [1, 0.2, 0.05], intensities 1 / sqrt(n), range cull_range(n)."""
    s = lecture()
    rng = random.Random(seed)
    ip = 1.0 / max(1.0, n ** 0.5)
    r = cull_range(n)
    s["lights"] = [{"type": "point",
                    "position": [rng.uniform(-5, 5), rng.uniform(-0.95, 0.2), rng.uniform(-5, 5)],
                    "intensity": [ip, ip, ip], "attenuation": [1, 0.2, 0.05], "range": r} for _ in range(n)]
    return s


def write_scene(out, name, scene):
    path = os.path.join(out, "scenes", name + ".json")
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
    return path


def fp64_skipped(cli, scene, out):
    """Why the fp64 mode cannot run on the device (its one-line error: the device lacks
    cl_khr_fp64), or None where it can."""
    r = subprocess.run([cli, "render", scene, "-o", os.path.join(out, "images", "fp64-probe.exr"),
                        "--precision", "fp64"], capture_output=True, text=True)
    return None if r.returncode == 0 else r.stderr.strip()


def render(cli, scene, out_exr, options, repeat):
    j = json.loads(run([cli, "render", scene, "-o", out_exr, "--json", "--repeat", str(repeat)] + options))
    return j


def ceilings(build, out):
    exe = os.path.join(build, "bench", "bench_frame")
    if not os.path.exists(exe):
        return None
    path = os.path.join(out, "ceilings.json")
    run([exe, "--benchmark_filter=Ceiling", "--benchmark_out=" + path, "--benchmark_out_format=json"])
    with open(path) as f:
        j = json.load(f)
    c = {}
    for b in j["benchmarks"]:
        if "GB_per_s" in b:
            c["copy_GB_per_s"] = b["GB_per_s"]
        if "GFLOP_per_s" in b:
            c["fma_GFLOP_per_s"] = b["GFLOP_per_s"]
    return c


def floors(report):
    """(bandwidth floor in ms, arithmetic floor in ms per light) of the sweep's frame at the
    measured ceilings: BYTES_PER_PIXEL at the copy ceiling, OPS_PER_PIXEL_LIGHT at two
    operations per FMA slot (the FMA ceiling's flops as operations per second)."""
    c, px = report["ceilings"], report["sweep"][0]["pixels"]
    return (px * BYTES_PER_PIXEL / (c["copy_GB_per_s"] * 1e9) * 1e3,
            px * OPS_PER_PIXEL_LIGHT / (c["fma_GFLOP_per_s"] * 1e9) * 1e3)


def pareto(points):
    """The points no other point beats in both time and error, sorted by time."""
    front = []
    for p in sorted(points, key=lambda p: (p["kernel_ms"], p["max_rel"])):
        if not front or p["max_rel"] < front[-1]["max_rel"]:
            front.append(p)
    return front


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--docs", action="store_true")
    args = ap.parse_args()
    build = os.path.abspath(args.build)
    out = os.path.abspath(args.out or os.path.join(build, "report"))
    cli = os.path.join(build, "clshade")
    if not os.path.exists(cli):
        sys.exit("report: %s not found: build the project first (scripts/build.sh)" % cli)
    os.makedirs(os.path.join(out, "scenes"), exist_ok=True)
    os.makedirs(os.path.join(out, "images"), exist_ok=True)
    repeat = 3 if args.quick else 7
    counts = [0, 16, 256] if args.quick else [0, 1, 4, 16, 64, 256, 1024]
    scenes = [("lecture", lecture()), ("lights-16", scene_with_lights(16)), ("lights-128", scene_with_lights(128))]
    if args.quick:
        scenes = scenes[:2]

    report = {"cpu": cpu_model(), "date": time.strftime("%Y-%m-%d"), "repeat": repeat, "scenes": [],
              "sweep": [], "culled": [], "ceilings": None, "load_before": os.getloadavg()}
    t0 = time.time()
    modes = MODES
    skipped = fp64_skipped(cli, write_scene(out, scenes[0][0], scenes[0][1]), out)
    if skipped:
        print("report: fp64 skipped: %s" % skipped, file=sys.stderr)
        modes = [m for m in MODES if m[0] != "fp64"]
    for name, scene in scenes:
        path = write_scene(out, name, scene)
        ref = os.path.join(out, "images", name + "-reference.exr")
        start = time.time()
        run([cli, "reference", path, "-o", ref])
        ref_ms = (time.time() - start) * 1e3
        entry = {"scene": name, "lights": len(scene["lights"]), "reference_ms": ref_ms, "modes": []}
        for mode, options in modes:
            print("report: %-10s %-16s (%.0f s)" % (name, mode, time.time() - t0), file=sys.stderr, flush=True)
            img = os.path.join(out, "images", "%s-%s.exr" % (name, mode))
            r = render(cli, path, img, options, repeat)
            heat = os.path.join(out, "images", "%s-%s-error.png" % (name, mode))
            e = json.loads(run([cli, "compare", ref, img, "--json", "--error-map", heat]))
            t, cull = r["times"], r["stats"]["frame"]["cull"]
            entry["modes"].append({"mode": mode, "kernel_ms": t["device_ms"], "kernel_ms_min": t["device_ms_min"],
                                   "kernel_ms_max": t["device_ms_max"], "culled": cull["culled"],
                                   "culled_share": cull["culled_share"], "error_map": os.path.basename(heat),
                                   **{k: e[k] for k in e}})
        report["scenes"].append(entry)

    for n in counts:
        path = write_scene(out, "sweep-%d" % n, scene_with_lights(n))
        for mode, options in modes:
            if mode in NOT_SWEPT:
                continue
            print("report: sweep %5d lights %-16s (%.0f s)" % (n, mode, time.time() - t0), file=sys.stderr, flush=True)
            r = render(cli, path, os.path.join(out, "images", "sweep.exr"), options, repeat)
            report["sweep"].append({"lights": n, "mode": mode, "kernel_ms": r["times"]["device_ms"],
                                    "pixels": r["stats"]["frame"]["pixels"]})
    for n in CULL_COUNTS_QUICK if args.quick else CULL_COUNTS:
        path = write_scene(out, "culled-%d" % n, scene_with_ranged_lights(n))
        for culling in ("on", "off"):
            # With culling off a frame at 4,096 lights and more takes seconds: 3 timed frames.
            rep = repeat if culling == "on" or n < 4096 else 3
            print("report: culled %5d lights, culling %-3s (%.0f s)" % (n, culling, time.time() - t0),
                  file=sys.stderr, flush=True)
            r = render(cli, path, os.path.join(out, "images", "culled.exr"), ["--culling", culling], rep)
            cull = r["stats"]["frame"]["cull"]
            report["culled"].append({"lights": n, "range": cull_range(n), "culling": culling, "repeat": rep,
                                     "kernel_ms": r["times"]["device_ms"], "cull_ms": r["times"].get("cull_ms", 0),
                                     "pixels": r["stats"]["frame"]["pixels"], "pixel_lights": cull["pixel_lights"],
                                     "pixel_lights_mean": cull["pixel_lights_mean"], "culled": cull["culled"]})
    report["ceilings"] = ceilings(build, out)
    report["load_after"] = os.getloadavg()

    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f, indent=1)
    md = tables(report)
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write(md)
    plots(report, out)
    if args.docs:
        docs = os.path.join(ROOT, "docs", "report")
        os.makedirs(docs, exist_ok=True)
        for p in ("error_vs_time.png", "heatmap.png", "time_vs_lights.png"):
            shutil.copy(os.path.join(out, p), os.path.join(docs, p))
        bench = os.path.join(ROOT, "docs", "BENCHMARKS.md")
        with open(bench) as f:
            text = f.read()
        a, b = "<!-- report:begin -->", "<!-- report:end -->"
        if a in text and b in text:
            text = text[:text.index(a) + len(a)] + "\n" + md + text[text.index(b):]
            with open(bench, "w") as f:
                f.write(text)
    print(md)
    print("report: %s (%.0f s)" % (out, time.time() - t0), file=sys.stderr)
    # The default mode must hold on every scene: max relative error under 2e-5 where
    # the reference is above 1e-3, and no 8-bit sRGB pixel off by 2 or more.
    bad = [s["scene"] for s in report["scenes"] for m in s["modes"] if m["mode"] == "precise" and
           (m["max_rel"] >= 2e-5 or sum(m["srgb8_steps_hist"][1:]) > 0)]
    if bad:
        sys.exit("report: the precise mode misses its figures on " + ", ".join(bad))


def tables(report):
    lines = ["Machine: %s; %s; each time the median of %d kernel runs (`clshade render --repeat`), "
             "640x480.\n" % (report["cpu"], report["date"], report["repeat"])]
    c = report["ceilings"]
    if c:
        lines.append("Ceilings, same run: copy %.1f GB/s, FMA %.0f GFLOP/s (bench_frame's `Ceiling/*`).\n"
                     % (c.get("copy_GB_per_s", 0), c.get("fma_GFLOP_per_s", 0)))
    for s in report["scenes"]:
        lines.append("\n**%s** (%d lights; the double reference, one thread: %.0f ms)\n" %
                     (s["scene"], s["lights"], s["reference_ms"]))
        lines.append("| mode | ms | max abs | max rel | RMSE | PSNR dB | 8-bit off by 1 | off by 2+ |")
        lines.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        for m in s["modes"]:
            h = m["srgb8_steps_hist"] if "srgb8_steps_hist" in m else [0, 0, 0, 0]
            psnr = m.get("psnr")
            lines.append("| %s | %.2f | %.2g | %.2g | %.2g | %s | %.2g%% | %.2g%% |" % (
                m["mode"], m["kernel_ms"], m["max_abs"], m["max_rel"], m["rmse"],
                "inf" if psnr is None else "%.1f" % psnr, 100.0 * h[0] / m["pixels"],
                100.0 * sum(h[1:]) / m["pixels"]))
    if report["sweep"]:
        counts = sorted({r["lights"] for r in report["sweep"]})
        modes = [m for m, _ in MODES if m not in NOT_SWEPT]
        lines.append("\n**Kernel ms against light count** (640x480, lights as in the lights-N scenes)\n")
        lines.append("| mode | " + " | ".join(str(n) for n in counts) + " |")
        lines.append("| --- |" + " ---: |" * len(counts))
        for m in modes:
            row = {r["lights"]: r["kernel_ms"] for r in report["sweep"] if r["mode"] == m}
            lines.append("| %s | " % m + " | ".join("%.2f" % row[n] if n in row else "" for n in counts) + " |")
        if c:
            floor_bytes, per_light = floors(report)
            lines.append("| floor: bytes, operations | " + " | ".join(
                "%.2f" % max(floor_bytes, per_light * n) for n in counts) + " |")
            lines.append("\nThe floor row is the larger of the bandwidth floor (%d bytes per pixel at the copy "
                         "ceiling) and the arithmetic floor (%d lane-operations per pixel-light, two per FMA slot: "
                         "the FMA ceiling's flops in operations per second; the cores issue adds, logic and "
                         "selects beside the FMAs)." % (BYTES_PER_PIXEL, OPS_PER_PIXEL_LIGHT))
    if report.get("culled"):
        on = {r["lights"]: r for r in report["culled"] if r["culling"] == "on"}
        off = {r["lights"]: r for r in report["culled"] if r["culling"] == "off"}
        lines.append("\n**Culled against culling off** (640x480, the lecture geometry with ranged point lights "
                     "0.05 to 1.2 above its ground, x and z in [-5, 5]; range 1 up to 4,096 lights, then "
                     "0.75 * sqrt(16384 / n); `clshade render --culling on|off`, the median of %d frames, of 3 "
                     "with culling off from 4,096 lights; culled ms includes the list kernels)\n" % report["repeat"])
        lines.append("| lights | range | shaded per pixel | culled ms | cull ms | culling off ms | speed-up "
                     "| floor of the shaded lights |")
        lines.append("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        for n in sorted(on):
            a, b = on[n], off.get(n)
            fl = culled_floor(report, a)
            lines.append("| %d | %.2f | %.1f (%.1f%%) | %.2f | %.2f | %s | %s | %s |" % (
                n, a["range"], a["pixel_lights_mean"], 100.0 * a["pixel_lights_mean"] / n, a["kernel_ms"],
                a["cull_ms"], "%.1f" % b["kernel_ms"] if b else "", "%.1fx" % (b["kernel_ms"] / a["kernel_ms"])
                if b else "", "%.2f" % fl if fl is not None else ""))
        lines.append("\nShaded per pixel: the lights a surface pixel's tile list gives it (`pixel_lights_mean`). The "
                     "floor of the shaded lights is the larger of the bandwidth floor and the arithmetic floor of "
                     "the pixel-lights the culled frame shades.")
    if report.get("load_before"):
        lines.append("\nLoad average (1, 5, 15 min) before the run: %s, after: %s (2 cores shared with other work)."
                     % (" ".join("%.1f" % x for x in report["load_before"]),
                        " ".join("%.1f" % x for x in report.get("load_after", []))))
    return "\n".join(lines) + "\n"


def culled_floor(report, r):
    """The floor of a culled frame: the bandwidth floor or the arithmetic floor of the
    pixel-lights it shades (CullStats::pixel_lights), whichever is larger; None without ceilings."""
    if not report["ceilings"] or not report["sweep"]:
        return None
    floor_bytes, per_light = floors(report)
    return max(floor_bytes, per_light * r["pixel_lights"] / report["sweep"][0]["pixels"])


def plots(report, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = report["scenes"]
    fig, axes = plt.subplots(1, len(scenes), figsize=(5 * len(scenes), 4.2), squeeze=False)
    for ax, s in zip(axes[0], scenes):
        pts = [m for m in s["modes"] if m["max_rel"] > 0]
        for m in pts:
            ax.scatter(m["kernel_ms"], m["max_rel"], s=30)
            ax.annotate(m["mode"], (m["kernel_ms"], m["max_rel"]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
        front = pareto(pts)
        ax.plot([p["kernel_ms"] for p in front], [p["max_rel"] for p in front], "k--", lw=0.8,
                label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("kernel ms")
        ax.set_ylabel("max relative error")
        ax.set_title("%s (%d lights)" % (s["scene"], s["lights"]))
        ax.legend(fontsize=7)
        ax.grid(True, which="both", lw=0.3)
    fig.suptitle(report["cpu"], fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "error_vs_time.png"), dpi=110)
    plt.close(fig)

    # The least accurate mode's per-pixel error on the scene with the most lights.
    s = max(scenes, key=lambda s: s["lights"])
    worst = max(s["modes"], key=lambda m: m["max_rel"])
    img = plt.imread(os.path.join(out, "images", worst["error_map"]))
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    im = ax.imshow(img)
    ax.set_axis_off()
    ax.set_title("%s, %s: relative error per pixel\nblue 1e-8 .. green 1e-5 .. red >= 1e-2; grey background"
                 % (s["scene"], worst["mode"]), fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "heatmap.png"), dpi=100)
    plt.close(fig)

    if report["sweep"]:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        counts = sorted({r["lights"] for r in report["sweep"]})
        for mode in sorted({r["mode"] for r in report["sweep"]}):
            rows = sorted((r["lights"], r["kernel_ms"]) for r in report["sweep"] if r["mode"] == mode)
            ax.plot([max(n, 0.5) for n, _ in rows], [t for _, t in rows], "o-", ms=3, label=mode)
        culled = report.get("culled", [])
        for culling, style, colour, label in (("on", "s-", "black", "precise, culled (ranged lights)"),
                                              ("off", "s--", "grey", "precise, --culling off (ranged lights)")):
            rows = sorted((r["lights"], r["kernel_ms"]) for r in culled if r["culling"] == culling)
            if rows:
                ax.plot([n for n, _ in rows], [t for _, t in rows], style, color=colour, ms=4, lw=1.4, label=label)
        counts = sorted(set(counts) | {r["lights"] for r in culled})
        c = report["ceilings"]
        if c:
            rows = sorted((r["lights"], culled_floor(report, r)) for r in culled if r["culling"] == "on")
            if rows:
                ax.plot([n for n, _ in rows], [f for _, f in rows], "k-.",
                        label="floor of the culled frame's shaded lights")
            floor_bytes, per_light = floors(report)
            xs = [max(n, 0.5) for n in counts]
            ax.plot(xs, [floor_bytes] * len(xs), "k:", label="bandwidth floor (%.0f GB/s)" % c["copy_GB_per_s"])
            ax.plot(xs, [per_light * max(n, 0.5) for n in counts], "k--",
                    label="arithmetic floor (%.0f GFLOP/s)" % c["fma_GFLOP_per_s"])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("lights (0 drawn at 0.5)")
        ax.set_ylabel("kernel ms, 640x480")
        ax.set_title(report["cpu"], fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(True, which="both", lw=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "time_vs_lights.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
