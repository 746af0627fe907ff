"""Frame sequences on Dask: clshade.distributed.render_sequence(manifest, output_pattern, client=None).

Each frame of a sequence manifest (the file `clshade render-seq` reads) is a Dask task
(pure=False, with retries) that a worker shades with the renderer its process keeps between
tasks and writes whole (a temporary name, then a rename) to the output pattern's file for the
frame's index. The workers read the manifest, the scene, the G-buffers and write the outputs by
their paths: on a cluster these must be on a file system every worker sees, at the same paths.

With no client, a LocalCluster on this machine: one worker process per core, one thread each,
and PoCL one thread per worker. With a client (Client("tcp://scheduler:8786")), its cluster as
it is; PoCL's thread count in each worker process is its share of its host's cores.
docs/DISTRIBUTED.md has the setup.
"""

import os
import time

from . import _seq_worker


def _pocl_threads(client):
    """Each worker's share of its host's cores (at least 1), by address: cores times its Dask
    threads over the Dask threads of every worker on that host."""
    workers = client.scheduler_info()["workers"]
    cores = client.run(os.cpu_count)
    per_host = {}
    for info in workers.values():
        per_host[info["host"]] = per_host.get(info["host"], 0) + info["nthreads"]
    return {addr: max(1, (cores.get(addr) or 1) * info["nthreads"] // per_host[info["host"]])
            for addr, info in workers.items()}


def local_client(n_workers=None):
    """A Client over a LocalCluster on this machine: n_workers processes (default: one per
    core), one thread each, and PoCL one thread per worker (POCL_MAX_PTHREAD_COUNT in the
    workers' environment)."""
    from distributed import Client, LocalCluster

    n = n_workers or os.cpu_count() or 1
    threads = max(1, (os.cpu_count() or 1) // n)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           env={_seq_worker.POCL_THREADS: str(threads)})
    return Client(cluster)


def render_sequence(manifest, output_pattern, client=None, *, device="", layer="", pixel_format="float",
                    encode="srgb", variant="specialised", precision="precise", culling=True, light_cutoff=0.0,
                    opaque_background=False, shard=None, resume=False, retries=3, progress=None):
    """Shades every frame of `manifest` on Dask into `output_pattern % k` (as render-seq -o).

    Returns each frame's result, in frame order: a dict with frame, output, stats (as
    Renderer.stats), pid, pocl_threads and compute_units of the worker that shaded it.
    Everything the manifest says is checked here first (clshade.InputError, nothing shaded).
    shard=(i, n) takes the frames k with k % n == i; resume=True skips frames whose output
    exists. A frame that fails on every try raises its error (the frames done stay written).
    progress: a callable taking (done, total) after each frame.
    """
    import clshade
    from distributed import as_completed

    manifest = os.path.abspath(os.fspath(manifest))
    output_pattern = os.path.abspath(os.fspath(output_pattern))
    first = clshade.output_path(output_pattern, 0)  # InputError for a pattern render-seq refuses
    m = clshade.read_manifest(manifest)
    clshade.check_manifest(m, clshade.load_scene(m.scene))
    folder = os.path.dirname(first)
    if folder and not os.path.isdir(folder):
        raise clshade.Error(f"cannot write {output_pattern}: the folder {folder} does not exist")
    frames = range(m.frames)
    if shard is not None:
        i, n = shard
        frames = clshade.shard_frames(m.frames, i, n)
    todo = [k for k in frames if not (resume and os.path.isfile(clshade.output_path(output_pattern, k)))]

    own = client is None
    if own:
        client = local_client()
    try:
        threads = _pocl_threads(client)
        options = {"device": device, "layer": layer, "pixel_format": pixel_format, "encode": encode,
                   "variant": variant, "precision": precision, "culling": bool(culling),
                   "light_cutoff": float(light_cutoff), "opaque_background": bool(opaque_background)}
        # Every task may land on any worker: it reads its own share from the worker it runs on.
        stamp = time.time_ns()
        futures = [client.submit(_run, manifest, k, clshade.output_path(output_pattern, k), options, threads, pure=False,
                                 retries=retries, key=f"clshade-frame-{k}-{stamp}")
                   for k in todo]
        results = {}
        for done, f in enumerate(as_completed(futures), 1):
            r = f.result()
            results[r["frame"]] = r
            if progress:
                progress(done, len(futures))
        # A worker killed while writing leaves its temporary file; the frame itself was
        # written again, whole, by the task's retry.
        clshade.remove_temporaries(output_pattern, todo)
        return [results[k] for k in todo]
    finally:
        if own:
            cluster = client.cluster
            client.close()
            cluster.close()


def _run(manifest, k, output, options, threads):
    from distributed import get_worker

    try:
        share = threads.get(get_worker().address)
    except ValueError:  # not on a worker (a client that runs tasks locally)
        share = None
    return _seq_worker.render_frame(manifest, k, output, options, share)
