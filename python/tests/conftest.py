"""Shared fixtures of the Python tests (run by CTest as python_pytest, or by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests from the source directory)."""
import copy
import json
import os
import subprocess

import pytest

import tubecert

SOURCE_DIR = os.environ.get("TUBECERT_SOURCE_DIR", os.path.realpath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("TUBECERT_CLI", os.path.join(SOURCE_DIR, "build", "tubecert"))
REFERENCE = "examples/reference.yaml"  # relative: the envelope's problem_file is the path as given
THREE_STATE = "examples/three_state.yaml"          # n = 3: Z a zonotope, K_H implicit
FOUR_STATE = "examples/double_integrator4.yaml"    # n = 4: RMPC-L1's tube does not fit (a finding)


@pytest.fixture(autouse=True)
def _in_source_dir(monkeypatch):
    monkeypatch.chdir(SOURCE_DIR)


def run_cli(*args, expect=(0,)):
    """The CLI's JSON object for `tubecert ARGS --json` (run from the source directory)."""
    p = subprocess.run([CLI, *args, "--json"], cwd=SOURCE_DIR, capture_output=True, text=True, timeout=600)
    assert p.returncode in expect, f"tubecert {' '.join(args)}: exit {p.returncode}\n{p.stderr}"
    return json.loads(p.stdout)


@pytest.fixture(scope="session")
def reference():
    os.chdir(SOURCE_DIR)
    return tubecert.load(REFERENCE)


@pytest.fixture(scope="session")
def reference_design(reference):
    return tubecert.design(reference)


@pytest.fixture(scope="session")
def reference_sets(reference_design):
    return tubecert.tube_sets(reference_design)


_cache = {}


def cached(key, make):
    """make() once per session and key."""
    if key not in _cache:
        _cache[key] = make()
    return _cache[key]


@pytest.fixture(scope="session")
def cli_json():
    """cli_json(*args, expect=(0,)): run_cli's object, run once per session and arguments (a copy each call)."""
    def get(*args, expect=(0,)):
        return copy.deepcopy(cached(("cli",) + args, lambda: run_cli(*args, expect=expect)))
    return get


@pytest.fixture(scope="session")
def example_sets():
    """example_sets(path): the TubeSets of a shipped example, computed once per session."""
    def get(path):
        os.chdir(SOURCE_DIR)
        return cached(("sets", path), lambda: tubecert.tube_sets(tubecert.design(tubecert.load(path))))
    return get
