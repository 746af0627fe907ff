"""What a Dask worker runs for clshade.distributed: one frame of a sequence manifest, shaded by the
SequenceRenderer this worker process keeps between its tasks (the library's, which `clshade
render-seq` runs too: the same steps and bytes frame for frame), written whole to its output.
"""

import os
import threading

# The process's sequence renderer, keyed by what it was made for; one at a time (a new sequence
# or new options replace it). Dask may run a worker's tasks on several threads: the lock keeps
# them from using the renderer at once.
_lock = threading.Lock()
_cache = {}

# PoCL 3.1's CPU (pthread) device reads its thread count from this variable once, when the
# process first initialises OpenCL.
POCL_THREADS = "POCL_MAX_PTHREAD_COUNT"


def _sequence(key, manifest_path, options, pocl_threads):
    import clshade

    seq = _cache.get("sequence")
    if seq is not None and _cache.get("key") == key:
        return seq
    if "context" not in _cache or _cache["device"] != options["device"]:
        if pocl_threads and POCL_THREADS not in os.environ and "context" not in _cache:
            os.environ[POCL_THREADS] = str(pocl_threads)
        _cache["context"] = clshade.Context(options["device"])
        _cache["device"] = options["device"]
    _cache.pop("sequence", None)
    opts = {k: v for k, v in options.items() if k != "device"}
    seq = clshade.SequenceRenderer(_cache["context"], manifest_path, **opts)
    _cache["sequence"], _cache["key"] = seq, key
    return seq


def render_frame(manifest_path, k, output, options, pocl_threads=None):
    """Shades frame k of the manifest into `output` (written whole); returns its statistics."""
    import clshade

    key = (manifest_path, os.stat(manifest_path).st_mtime_ns, tuple(sorted(options.items())))
    with _lock:
        try:
            seq = _sequence(key, manifest_path, options, pocl_threads)
            stats = seq.render(k, output)
        except clshade.Error as e:
            # As render-seq names it: the manifest and the frame.
            raise type(e)(f"{manifest_path}: frames[{k}]: {e}") from None
        context = _cache["context"]
    return {
        "frame": k,
        "output": output,
        "pid": os.getpid(),
        "pocl_threads": os.environ.get(POCL_THREADS),
        "compute_units": context.device["compute_units"],
        "stats": stats,
    }
