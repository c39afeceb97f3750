"""Shared fixtures of the Python tests (run by CTest as python_pytest, or by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests from the source directory)."""
import json
import os
import subprocess

import pytest

import tubecert

SOURCE_DIR = os.environ.get("TUBECERT_SOURCE_DIR", os.path.realpath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("TUBECERT_CLI", os.path.join(SOURCE_DIR, "build", "tubecert"))
REFERENCE = "examples/reference.yaml"  # relative: the envelope's problem_file is the path as given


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


@pytest.fixture(scope="session")
def cli_sets():
    return run_cli("sets", REFERENCE)


@pytest.fixture(scope="session")
def cli_simulate():
    return run_cli("simulate", REFERENCE)
