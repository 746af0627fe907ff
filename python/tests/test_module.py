"""The Python module against the library's reference and its command line.

Kernel variants built here: the golden cases' two scenes (their lights may move: the variant
does not depend on light positions or intensities), so the suite pays no new PoCL compiles
where the C++ tests ran first.
"""

import json
import os

import numpy as np
import pytest

import clshade
from conftest import GOLDEN_CASES, SOURCE_DIR, golden, run_cli, seed


def poisoned(g, pixel_format="float"):
    dtype = {"float": np.float32, "half": np.float16, "srgb8": np.uint8}[pixel_format]
    h, w = g["material"].shape
    out = np.empty((h, w, 4), dtype)
    out[...] = 77 if dtype == np.uint8 else np.nan  # every pixel must be written
    return out


def allowed_skips(scene, pixels):
    # As the C++ tests (tests/common.hpp): each light puts a pixel near one of its
    # discontinuities with a probability of about 1e-4, a lecture spot's cone edge up to about
    # 5e-3; twice those per light, 0.2% and 3 pixels.
    share = 0.002
    for light in scene.to_dict()["lights"]:
        cone = light["type"] == "spot" and light.get("falloff", "lecture") == "lecture" and light.get("cutoff_deg", 180) != 180
        share += 1e-2 if cone else 2e-4
    return share * pixels + 3


def expect_within_bound(scene, g, img, what):
    j = clshade.judge(scene, g, img)
    print(f"[ agree    ] {what}: max abs {j['max_abs']:.3g}, max rel {j['max_rel']:.3g}, "
          f"worst error / bound {j['worst_ratio']:.3g}, {j['skipped']} of {j['pixels']} pixels skipped")
    assert j["pass"], what + ": " + j["describe"]
    assert j["nonfinite"] == 0 and j["alpha_wrong"] == 0, what
    assert j["skipped"] <= allowed_skips(scene, j["pixels"]), what + ": too many pixels near discontinuities"
    return j


@pytest.mark.parametrize("case", GOLDEN_CASES)
def test_golden_within_bound_and_expected(context, case):
    scene, gpath = golden(case)
    g = clshade.read_gbuffer(gpath)
    assert g["position"].shape[0] == 3 and g["position"].flags.c_contiguous
    with clshade.Renderer(context, scene) as r:
        img = r.shade(g, out=poisoned(g))
        stats = r.stats
    assert img.dtype == np.float32 and img.shape == g["material"].shape + (4,)
    expect_within_bound(scene, g, img, case + " against the reference")
    # The independent implementation's image, under the same bound's figures (judge.hpp): the
    # absolute floor taken as the image's largest value, as test_kernel's golden case does.
    expected = clshade.read_image(os.path.join(os.path.dirname(gpath), "expected.exr"))
    floor = max(1.0, float(np.max(np.abs(expected[..., :3]))))
    err = np.abs(img[..., :3].astype(np.float64) - expected[..., :3])
    assert np.all(err <= 2e-5 * np.abs(expected[..., :3]) + 1e-6 * floor), case
    assert np.array_equal(img[..., 3], expected[..., 3]), case
    background = int(np.sum(np.all(g["normal"] == 0, axis=0)))
    assert stats["frame"]["background_pixels"] == background


def random_gbuffer(rng, h, w, materials):
    p = rng.uniform(-2, 2, (3, h, w)).astype(np.float32)
    n = rng.normal(size=(3, h, w))
    n /= np.linalg.norm(n, axis=0)
    n[:, rng.random((h, w)) < 0.1] = 0  # background pixels
    uv = rng.uniform(-2, 2, (2, h, w)).astype(np.float32)
    m = rng.integers(0, materials, (h, w)).astype(np.int32)
    return {"position": p, "normal": n.astype(np.float32), "uv0": uv, "material": m}


def moved_lights(rng, scene):
    lights = scene.to_dict()["lights"]
    for light in lights:
        if "position" in light:
            light["position"] = rng.uniform(-3, 3, 3).tolist()
        if light["type"] == "directional":
            light["direction"] = rng.normal(size=3).tolist()
        light["intensity"] = rng.uniform(0.1, 2, 3).tolist()
    return lights


def test_random_arrays_within_bound(context):
    rng = np.random.default_rng(seed())
    scene, _ = golden("lecture")
    r = clshade.Renderer(context, scene)
    for k in range(3):
        g = random_gbuffer(rng, 40 + 3 * k, 56 - 5 * k, scene.material_count)
        r.set_lights(moved_lights(rng, scene))
        r.set_eye(rng.uniform(-4, 4, 3).tolist())
        img = r.shade(g, out=poisoned(g))
        assert r.stats["lifetime"]["rebuilds"] == 0
        expect_within_bound(r.scene, g, img, f"random frame {k}")


def interleaved(g):
    return {k: (np.ascontiguousarray(np.moveaxis(v, 0, -1)) if v.ndim == 3 else v) for k, v in g.items()}


def test_interleaved_and_copied_same_bits_as_planar(context):
    scene, gpath = golden("many7")
    g = clshade.read_gbuffer(gpath)
    r = clshade.Renderer(context, scene)
    planar = r.shade(g, out=poisoned(g))
    inter = r.shade(interleaved(g), out=poisoned(g))
    assert np.array_equal(planar.view(np.uint32), inter.view(np.uint32))
    # uv1 absent means uv1 = uv0 (SPEC s.5): the same bits as uv0's planes given as uv1.
    no_uv1 = {k: v for k, v in g.items() if k != "uv1"}
    same = dict(no_uv1, uv1=g["uv0"].copy())
    a = r.shade(no_uv1, out=poisoned(g))
    assert np.array_equal(a.view(np.uint32), r.shade(same, out=poisoned(g)).view(np.uint32))
    assert not np.array_equal(a, planar)  # this case's uv1 differs from its uv0


def test_tangent_for_normal_and_bump_maps(context):
    # examples/roles: a normal-mapped box, a bump-mapped sphere, a light-mapped floor; the
    # ray-caster gives the tangent (SPEC s.4), as the fourth plane the bitangent's sign.
    scene = clshade.load_scene(os.path.join(SOURCE_DIR, "examples", "roles", "scene.json"))
    g = clshade.raycast(scene)
    h, w = g["material"].shape
    assert g["tangent"].shape == (4, h, w) and g["tangent"].dtype == np.float32
    r = clshade.Renderer(context, scene)
    planar = r.shade(g, out=poisoned(g))
    expect_within_bound(scene, g, planar, "roles example from the ray-caster's arrays")
    inter = r.shade(interleaved(g), out=poisoned(g))
    assert np.array_equal(planar.view(np.uint32), inter.view(np.uint32))
    # Three channels mean w = +1 (a file without T.W): the bits of four with w = +1.
    xyz = np.ascontiguousarray(g["tangent"][:3])
    plus = dict(g, tangent=np.concatenate([xyz, np.ones((1, h, w), np.float32)]))
    a = r.shade(dict(g, tangent=xyz), out=poisoned(g))
    assert np.array_equal(a.view(np.uint32), r.shade(plus, out=poisoned(g)).view(np.uint32))
    # The bitangent's sign matters: -1 everywhere mirrors the normal map's y.
    minus = dict(g, tangent=np.concatenate([xyz, -np.ones((1, h, w), np.float32)]))
    assert not np.array_equal(a, r.shade(minus, out=poisoned(g)))
    no_tangent = {k: v for k, v in g.items() if k != "tangent"}
    with pytest.raises(clshade.InputError, match=r"gbuffer\.tangent.*materials\[0\].*normal_map"):
        r.shade(no_tangent)
    with pytest.raises(clshade.InputError, match=r"gbuffer\.tangent.*shape \(2, "):
        r.shade(dict(g, tangent=np.zeros((2, h, w), np.float32)))


def test_custom_model_as_the_builtin(context):
    # examples/models/blinn_phong: Blinn-Phong as a user's model (docs/CUSTOM-MODELS.md) and the
    # same scene with the built-in model. A custom model has no double reference here (its
    # reference is its fp64 build), but this one computes the built-in's S, so its image holds
    # the stated bound against the built-in scene's reference.
    d = os.path.join(SOURCE_DIR, "examples", "models", "blinn_phong")
    custom = clshade.load_scene(os.path.join(d, "scene.json"))
    builtin = clshade.load_scene(os.path.join(d, "builtin.json"))
    g = clshade.raycast(builtin)
    with clshade.Renderer(context, custom) as r:
        img = r.shade(g, out=poisoned(g))
        assert "custom:blinn_phong" in r.config["describe"]
    expect_within_bound(builtin, g, img, "custom Blinn-Phong against the built-in's reference")
    with clshade.Renderer(context, builtin) as r:
        assert not np.array_equal(img, r.shade(g))  # a custom model's own arithmetic, not the built-in's


@pytest.mark.parametrize("pixel_format,ext", [("float", "exr"), ("half", "exr"), ("srgb8", "png")])
def test_same_bits_as_cli(context, tmp_path, pixel_format, ext):
    scene, gpath = golden("lecture")
    out = tmp_path / f"cli.{ext}"
    run_cli("render", scene.source, "-o", out, "--pixel-format", pixel_format)
    r = clshade.Renderer(context, scene)
    g = clshade.read_gbuffer(gpath)
    img = r.shade(g, pixel_format=pixel_format, out=poisoned(g, pixel_format))
    cli_img = clshade.read_image(str(out))
    if pixel_format == "srgb8":
        assert img.dtype == np.uint8
        assert np.array_equal(np.rint(cli_img * 255).astype(np.uint8), img)
    else:
        assert img.dtype == (np.float16 if pixel_format == "half" else np.float32)
        assert np.array_equal(cli_img, img.astype(np.float64))
        # And the module's writer gives the CLI's file byte for byte.
        mine = tmp_path / f"py.{ext}"
        clshade.write_image(img, str(mine))
        assert mine.read_bytes() == out.read_bytes()


def key_paths(d, prefix=""):
    keys = set()
    for k, v in d.items():
        keys.add(prefix + k)
        if isinstance(v, dict):
            keys |= key_paths(v, prefix + k + ".")
    return keys


def test_stats_keys_as_render_json(context, tmp_path):
    scene, gpath = golden("lecture")
    done = run_cli("render", scene.source, "-o", tmp_path / "a.exr", "--json")
    cli_stats = json.loads(done.stdout)["stats"]
    r = clshade.Renderer(context, scene)
    r.shade(clshade.read_gbuffer(gpath))
    assert key_paths(r.stats) == key_paths(cli_stats)
    assert r.stats["frame"]["pixels"] == cli_stats["frame"]["pixels"]
    assert r.stats["frame"]["device_ms"] > 0


def test_scene_dict_round_trip_and_changes(context):
    scene, gpath = golden("lecture")
    d = scene.to_dict()
    again = clshade.Scene.from_dict(d, base_dir=os.path.dirname(scene.source))
    assert again.to_dict() == d
    g = clshade.read_gbuffer(gpath)
    r = clshade.Renderer(context, again)
    a = r.shade(g)
    # A change of the ambient and background, then back: the first image again, bit for bit.
    r.change({"ambient": [0.3, 0.2, 0.1], "background": [1, 0, 0]})
    b = r.shade(g)
    assert not np.array_equal(a, b)
    assert np.all(b[g["material"] >= 0][..., 3] >= 0)
    r.change({"ambient": d["ambient"], "background": d["background"]})
    assert np.array_equal(a.view(np.uint32), r.shade(g).view(np.uint32))
    # Materials as the scene file's list.
    mats = d["materials"]
    mats[0]["kd"] = [0.1, 0.9, 0.1]
    r.change({"materials": mats})
    expect_within_bound(r.scene, g, r.shade(g, out=poisoned(g)), "changed materials")


def test_raycast_and_reference(context):
    scene = clshade.load_scene(os.path.join(os.path.dirname(__file__), "..", "..", "examples", "lecture", "scene.json"))
    g = clshade.raycast(scene)
    assert g["normal"].shape[0] == 3 and g["material"].dtype == np.int32
    ref = clshade.reference_shade(scene, g)
    assert ref.dtype == np.float64 and ref.shape == g["material"].shape + (4,)
    f = clshade.compare(ref, ref.astype(np.float32))
    assert f["pixels"] == g["material"].size and f["max_abs"] < 1e-6


def test_devices_and_context():
    devs = clshade.devices()
    assert devs and all({"platform", "name", "type"} <= set(d) for d in devs)
    c = clshade.Context()
    assert c.device["name"]
    with pytest.raises(clshade.Error) as e:
        clshade.Context("no-such-platform:no-such-device")
    assert "\n" not in str(e.value).strip() or "no-such" in str(e.value)


def test_docstrings():
    assert "pixel_format" in clshade.Renderer.__doc__
    assert "shade" in clshade.Renderer.shade.__doc__
