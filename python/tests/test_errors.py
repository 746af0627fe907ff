"""Bad input from Python raises clshade's exceptions with the library's one-line message; nothing
crashes and the renderer stays usable."""

import os

import numpy as np
import pytest

import clshade
from conftest import golden


@pytest.fixture(scope="module")
def setup():
    scene, gpath = golden("lecture")
    ctx = clshade.Context()
    return ctx, scene, clshade.Renderer(ctx, scene), clshade.read_gbuffer(gpath)


def one_line(e):
    text = str(e.value)
    assert text and "\n" not in text, text
    return text


def bad(g, **changes):
    d = dict(g)
    for k, v in changes.items():
        if v is None:
            d.pop(k)
        else:
            d[k] = v
    return d


CASES = {
    "wrong dtype": (lambda g: bad(g, normal=g["normal"].astype(np.float64)), "gbuffer.normal", "float64"),
    "material dtype": (lambda g: bad(g, material=g["material"].astype(np.int64)), "gbuffer.material", "int64"),
    "wrong shape": (lambda g: bad(g, uv0=g["normal"]), "gbuffer.uv0", "shape"),
    "non-contiguous": (lambda g: bad(g, position=g["position"][:, ::-1, :]), "gbuffer.position", "C-contiguous"),
    "transposed": (lambda g: bad(g, normal=np.moveaxis(g["normal"], 0, -1)), "gbuffer.normal", "C-contiguous"),
    "mismatched sizes": (lambda g: bad(g, uv0=np.zeros((2, 5, 7), np.float32)), "gbuffer.uv0", "shape"),
    "depth size": (lambda g: bad(g, position=None, depth=np.zeros((3, 3), np.float32)), "gbuffer.depth", "shape"),
    "missing normal": (lambda g: bad(g, normal=None), "gbuffer.normal", "missing"),
    "missing position": (lambda g: bad(g, position=None), "gbuffer.position", "missing"),
    "unknown key": (lambda g: bad(g, normals=g["normal"]), "gbuffer.normals", "unknown"),
    "not an array": (lambda g: bad(g, uv0=g["uv0"].tolist()), "gbuffer.uv0", "numpy array"),
    "empty": (lambda g: bad(g, material=np.zeros((0, 4), np.int32)), "gbuffer.material", "at least 1"),
    "material out of range": (lambda g: bad(g, material=np.full_like(g["material"], 9)), "mat", "material"),
    "depth without a camera": (lambda g: bad(g, position=None, depth=np.ones(g["material"].shape, np.float32)),
                               "camera", ""),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bad_gbuffer_raises(setup, name):
    _, _, r, g = setup
    make, key, word = CASES[name]
    with pytest.raises(clshade.InputError) as e:
        r.shade(make(g))
    text = one_line(e)
    assert e.value.key == key and word in text, text
    # Still usable: the next good frame shades.
    assert r.shade(g).shape == g["material"].shape + (4,)


def test_bad_out_and_format(setup):
    _, _, r, g = setup
    h, w = g["material"].shape
    for out, word in [(np.zeros((h, w, 4), np.float64), "float64"), (np.zeros((h, w, 3), np.float32), "shape"),
                      (np.zeros((h, w, 4, 2), np.float32)[..., 0], "C-contiguous")]:
        with pytest.raises(clshade.InputError) as e:
            r.shade(g, out=out)
        assert word in one_line(e)
    ro = np.zeros((h, w, 4), np.float32)
    ro.flags.writeable = False
    with pytest.raises(clshade.InputError, match="read-only"):
        r.shade(g, out=ro)
    with pytest.raises(clshade.InputError, match="pixel_format"):
        r.shade(g, pixel_format="rgb9")
    with pytest.raises(clshade.InputError):
        r.shade(g, pixel_format="half", out=np.zeros((h, w, 4), np.float32))


def test_closed_renderer_raises(setup):
    ctx, scene, _, g = setup
    r = clshade.Renderer(ctx, scene)
    r.close()
    assert r.closed
    for call in (lambda: r.shade(g), lambda: r.stats, lambda: r.set_eye([0, 0, 1]), lambda: r.update(scene)):
        with pytest.raises(clshade.InputError, match="closed"):
            call()
    r.close()  # twice is fine
    with clshade.Renderer(ctx, scene) as r2:
        r2.shade(g)
    with pytest.raises(clshade.InputError, match="closed"):
        r2.shade(g)


def test_bad_scene_and_changes(setup, tmp_path):
    ctx, scene, r, g = setup
    with pytest.raises(clshade.InputError) as e:
        clshade.load_scene(str(tmp_path / "none.json"))
    assert "none.json" in one_line(e)
    d = scene.to_dict()
    d["lights"][0]["intensity"] = [1, 1]
    with pytest.raises(clshade.InputError) as e:
        clshade.Scene.from_dict(d, base_dir=os.path.dirname(scene.source))
    assert "lights[0].intensity" in one_line(e)
    d = scene.to_dict()
    d["lightz"] = []
    with pytest.raises(clshade.InputError, match="lightz"):
        clshade.Scene.from_dict(d, base_dir=os.path.dirname(scene.source))
    with pytest.raises(clshade.InputError, match="lights"):
        r.set_lights([{"type": "point", "intensity": [1, 1, "x"]}])
    with pytest.raises(clshade.InputError, match="gbuffer"):
        r.change({"gbuffer": "x.exr"})
    with pytest.raises(clshade.InputError, match="eye"):
        r.set_eye([0, float("nan"), 1])
    with pytest.raises(clshade.InputError):
        clshade.Renderer(ctx, scene, variant="fastest")
    with pytest.raises(clshade.InputError):
        clshade.read_gbuffer(str(tmp_path / "none.exr"))
    with pytest.raises(clshade.Error):
        clshade.compare(np.zeros((2, 2, 4)), np.zeros((2, 3, 4)))
    # The renderer kept its scene through the refused changes.
    assert r.scene.to_dict() == scene.to_dict()
    r.shade(g)


def test_exception_hierarchy():
    assert issubclass(clshade.InputError, clshade.Error)
    assert issubclass(clshade.BuildError, clshade.CLError)
    assert issubclass(clshade.CLError, clshade.Error)
    assert issubclass(clshade.Error, RuntimeError)
