"""Shared fixtures of the Python tests (run by CTest as python_pytest, or by hand:
PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests from the source directory)."""
import contextlib
import copy
import json
import os
import signal
import subprocess
import threading
import time

import pytest

import tubecert

SOURCE_DIR = os.environ.get("TUBECERT_SOURCE_DIR", os.path.realpath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("TUBECERT_CLI", os.path.join(SOURCE_DIR, "build", "tubecert"))
REFERENCE = "examples/reference.yaml"  # relative: the envelope's problem_file is the path as given
THREE_STATE = "examples/three_state.yaml"          # n = 3: Z a zonotope, K_H implicit
FOUR_STATE = "examples/double_integrator4.yaml"    # n = 4: RMPC-L1's tube does not fit (a finding)


@contextlib.contextmanager
def sigint_every(period=0.01):
    """Send SIGINT to this process from another thread every `period` seconds until the block ends.

    The first signal becomes a KeyboardInterrupt wherever the main thread handles it (inside the
    library at its next check, or in Python); the later ones, and any still pending when the block
    ends, are swallowed, so no signal outlives the test (a stray KeyboardInterrupt would stop the
    whole pytest session). Sending until the block ends, instead of once after a delay, keeps the
    test independent of how long the call takes on a given machine. Use it inside
    `pytest.raises(KeyboardInterrupt)`, so that an interrupt raised as the block is left is caught
    there too."""
    state = {"armed": True, "raised": False}

    def handler(signum, frame):
        if state["armed"] and not state["raised"]:
            state["raised"] = True
            raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    stop = threading.Event()

    def send():
        while not stop.wait(period):
            os.kill(os.getpid(), signal.SIGINT)

    sender = threading.Thread(target=send, daemon=True)
    sender.start()
    interrupted = None
    try:
        yield state
    finally:
        # The first interrupt may be raised in here, once; the clean-up is then done again (the
        # handler is disarmed by then) and the interrupt raised after it.
        while True:
            try:
                state["armed"] = False
                stop.set()
                sender.join()
                time.sleep(0.05)  # a signal sent last may reach the process a moment after os.kill returns
                for _ in range(3):  # the main thread runs the handlers of signals still pending (swallowed)
                    pass
                signal.signal(signal.SIGINT, previous)
                break
            except KeyboardInterrupt as e:
                interrupted = e
        if interrupted is not None:
            raise interrupted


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
