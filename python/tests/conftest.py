"""Shared by the Python tests: the source tree's folders, the CLI, one context, the run's seed."""

import os
import random
import subprocess

import pytest

import clshade

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GOLDEN_DIR = os.path.join(SOURCE_DIR, "tests", "data", "golden")
GOLDEN_CASES = ["lecture", "many7"]


def cli():
    """The clshade command of this build (ctest sets CLSHADE_CLI)."""
    path = os.environ.get("CLSHADE_CLI") or os.path.join(SOURCE_DIR, "build", "clshade")
    if not os.path.exists(path):
        pytest.skip("no clshade command at " + path + " (set CLSHADE_CLI)")
    return path


def run_cli(*args, check=True):
    return subprocess.run([cli(), *map(str, args)], check=check, capture_output=True, text=True)


_SEED = None


def seed():
    """One seed per run, fresh unless CLSHADE_TEST_SEED is set; printed so a failure can be repeated."""
    global _SEED
    if _SEED is None:
        env = os.environ.get("CLSHADE_TEST_SEED")
        _SEED = int(env) if env else random.SystemRandom().randrange(2**63)
        print(f"[ seed     ] CLSHADE_TEST_SEED={_SEED}")
    return _SEED


@pytest.fixture(scope="session")
def context():
    return clshade.Context()


def golden(case):
    d = os.path.join(GOLDEN_DIR, case)
    return clshade.load_scene(os.path.join(d, "scene.json")), os.path.join(d, "gbuffer.exr")
