"""Sequences: render-seq, render-seq --shard over 3 shards and Dask with 2 workers give the same
bytes in every frame; a Dask worker killed while frames are in flight leaves every frame once,
whole and the same. One LocalCluster serves both tests (its start is most of their time)."""

import glob
import json
import os
import signal

import numpy as np
import pytest

import clshade
from conftest import golden, run_cli

distributed = pytest.importorskip("distributed")
import clshade.distributed as cd  # noqa: E402

FRAMES = 30


def write_manifest(folder):
    """FRAMES frames of the golden lecture case: the eye and the lights move every frame, the
    ambient changes every fifth (a full update), a material every seventh."""
    scene, gpath = golden("lecture")
    d = scene.to_dict()
    rng = np.random.default_rng(12345)
    frames = []
    for k in range(FRAMES):
        f = {"eye": [3.2 + 0.05 * k, 2.4, 4.5 - 0.03 * k]}
        lights = json.loads(json.dumps(d["lights"]))
        lights[0]["position"] = rng.uniform(-3, 3, 3).tolist()
        f["lights"] = lights
        if k % 5 == 0:
            f["ambient"] = [0.05 + 0.01 * k] * 3
        if k % 7 == 3:
            mats = json.loads(json.dumps(d["materials"]))
            mats[1]["kd"] = [0.2, 0.3 + 0.01 * k, 0.4]
            f["materials"] = mats
        if k % 2:
            f["gbuffer"] = gpath
        frames.append(f)
    path = os.path.join(folder, "seq.json")
    with open(path, "w") as out:
        json.dump({"scene": scene.source, "frames": frames}, out)
    return path


def frames_of(folder):
    return {os.path.basename(p): open(p, "rb").read() for p in sorted(glob.glob(os.path.join(folder, "*")))}


@pytest.fixture(scope="module")
def sequence(tmp_path_factory):
    if run_cli("render-seq", "--help", check=False).returncode != 0:
        pytest.skip("this build's clshade has no render-seq")
    root = tmp_path_factory.mktemp("seq")
    manifest = write_manifest(str(root))
    one = root / "one"
    one.mkdir()
    run_cli("render-seq", manifest, "-o", one / "f_%04d.exr")
    shards = root / "shards"
    shards.mkdir()
    for i in range(3):
        run_cli("render-seq", manifest, "-o", shards / "f_%04d.exr", "--shard", f"{i}/3")
    expected = frames_of(str(one))
    assert len(expected) == FRAMES
    assert frames_of(str(shards)) == expected
    return root, manifest, expected


@pytest.fixture(scope="module")
def client():
    c = cd.local_client(2)
    yield c
    cluster = c.cluster
    c.close()
    cluster.close()


def test_dask_same_bytes_as_render_seq_and_shards(sequence, client):
    root, manifest, expected = sequence
    out = root / "dask"
    out.mkdir()
    results = cd.render_sequence(manifest, str(out / "f_%04d.exr"), client=client)
    assert [r["frame"] for r in results] == list(range(FRAMES))
    assert frames_of(str(out)) == expected
    # Both workers shaded, each with PoCL on one thread (its share of the 2 cores), and each
    # kept its renderer between its tasks: the frames count up within a process.
    pids = {r["pid"] for r in results}
    assert len(pids) == 2
    assert all(r["pocl_threads"] == "1" and r["compute_units"] == 1 for r in results)
    for pid in pids:
        counts = [r["stats"]["lifetime"]["frames"] for r in results if r["pid"] == pid]
        assert sorted(counts) == list(range(1, len(counts) + 1))
    assert all(r["stats"]["frame"]["pixels"] == 48 * 32 for r in results)


def test_dask_worker_killed_in_flight(sequence, client):
    root, manifest, expected = sequence
    out = root / "killed"
    out.mkdir()
    pids = client.run(os.getpid)
    killed = []

    def kill_one(done, total):
        if not killed:  # after the first frame: the others are queued or running on the workers
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append((pid, len(list(out.glob("f_*.exr")))))

    results = cd.render_sequence(manifest, str(out / "f_%04d.exr"), client=client, progress=kill_one)
    assert killed and killed[0][1] < FRAMES  # frames were still to be written when it died
    assert sorted(r["frame"] for r in results) == list(range(FRAMES))
    got = frames_of(str(out))
    assert sorted(got) == sorted(expected)  # every frame once, no temporary left beside them
    assert got == expected


def test_bad_pattern_and_manifest(sequence, client, tmp_path):
    _, manifest, _ = sequence
    for pattern in ("f.exr", "f_%d_%d.exr", "f_%s.exr"):
        with pytest.raises(clshade.InputError, match="output pattern"):
            cd.render_sequence(manifest, str(tmp_path / pattern), client=client)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"scene": golden("lecture")[0].source, "frames": [{"eye": [0, 1]}]}))
    with pytest.raises(clshade.InputError, match=r"frames\[0\]\.eye"):
        cd.render_sequence(str(bad), str(tmp_path / "f_%d.exr"), client=client)
    assert not list(tmp_path.glob("f_*"))
