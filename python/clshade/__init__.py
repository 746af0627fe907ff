"""clshade: deferred shading of G-buffers on OpenCL devices, from Python and numpy.

    import clshade
    ctx = clshade.Context()                                   # PoCL's CPU device, or CLSHADE_DEVICE
    scene = clshade.load_scene("examples/lecture/scene.json")
    r = clshade.Renderer(ctx, scene)
    img = r.shade(clshade.raycast(scene))                     # (H, W, 4) float32, linear RGBA

G-buffers are dicts of numpy arrays (position or depth, normal, uv0, optional uv1,
material); images are (H, W, 4) arrays. Errors are clshade.InputError, clshade.CLError and
clshade.BuildError (all clshade.Error), carrying the library's one-line message.
clshade.distributed shades frame sequences on Dask. docs/PYTHON.md has the whole API.
"""

from ._clshade import (  # noqa: F401  (the module's API)
    BuildError,
    CLError,
    Context,
    Error,
    InputError,
    Manifest,
    Renderer,
    Scene,
    SequenceRenderer,
    check_manifest,
    __version__,
    compare,
    devices,
    judge,
    load_scene,
    output_path,
    raycast,
    read_gbuffer,
    read_image,
    read_manifest,
    reference_shade,
    remove_temporaries,
    scene_gbuffer,
    shard_frames,
    write_image,
)

__all__ = [
    "BuildError", "CLError", "Context", "Error", "InputError", "Manifest", "Renderer", "Scene",
    "SequenceRenderer", "__version__",
    "check_manifest", "compare", "devices", "judge", "load_scene", "output_path", "raycast", "read_gbuffer", "read_image",
    "read_manifest", "reference_shade", "remove_temporaries",
    "scene_gbuffer", "shard_frames", "write_image",
]
