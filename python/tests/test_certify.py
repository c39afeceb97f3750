"""tubecert.certify: the verdict, line for line the CLI's `certify --json`, on a passing, a strict,
a failing and a 3-state problem; its products against the CLI's other commands; progress, the
GIL and Ctrl-C."""
import json
import os
import signal
import threading
import time

import pytest

import tubecert
from conftest import FOUR_STATE, REFERENCE, THREE_STATE, run_cli, sigint_every

LINE_KEYS = ("name", "holds", "finding_only", "detail")


def assert_report_is_the_cli(r, j):
    """passed, strict and every check line equal; the same stages timed (times differ)."""
    assert r.passed is j["passed"] and r.strict is j["strict"]
    assert [c.to_dict() for c in r.checks] == j["checks"]
    assert [{k: getattr(c, k) for k in LINE_KEYS} for c in r.checks] == j["checks"]
    assert sorted(r.timings) == sorted(j["timings"])
    assert all(isinstance(s, float) and s >= 0 for s in r.timings.values())
    mine = r.to_dict()
    assert set(mine) == {"strict", "passed", "checks", "timings"}
    assert {k: mine[k] for k in ("strict", "passed", "checks")} == {k: j[k] for k in ("strict", "passed", "checks")}


@pytest.fixture(scope="module")
def reference_report(reference):
    return tubecert.certify(reference)


def test_certify_equals_the_cli_json(reference_report):
    j = run_cli("certify", REFERENCE)
    r = reference_report
    assert_report_is_the_cli(r, j)
    assert r.passed and r.n_failed == 0 and r.n_findings == 2  # E_u against the random and adversarial estimates
    assert list(r.timings) == ["bounds", "design", "sets", "disturbance", "proofs-check", "controllers", "sweep",
                               "metrics"]
    assert isinstance(r.checks[0], tubecert.Check) and r.checks[0].status == "PASS"
    assert {c.status for c in r.checks} == {"PASS", "FINDING"}
    assert repr(r) == "<tubecert.CertifyReport 'reference': PASSED, 77 checks, 0 failed, 2 findings>"


def _without_seconds(o):
    if isinstance(o, dict):
        return {k: _without_seconds(v) for k, v in o.items() if "seconds" not in k}
    if isinstance(o, list):
        return [_without_seconds(v) for v in o]
    return o


def test_the_products_of_certify_equal_the_cli(reference, reference_report, reference_sets, cli_json):
    r = reference_report
    assert r.problem is reference and r.design.problem is reference and r.sets.design is r.design
    assert r.unavailable == {}
    # The stages' products: what `bounds`, `sets`, `disturbance`, `proofs-check` and `sweep` print.
    assert r.bounds.to_dict() == cli_json("bounds", REFERENCE)
    mine, cli = json.loads(r.sets.to_json()), cli_json("sets", REFERENCE)
    assert _without_seconds(mine) == _without_seconds(cli)
    assert r.sets.rmpc_l1.K_H.exact() == reference_sets.rmpc_l1.K_H.exact()
    assert r.sets.seconds == r.timings["sets"]
    assert _without_seconds(r.disturbance.to_dict()) == _without_seconds(cli_json("disturbance", REFERENCE))
    assert r.proofs_check.to_dict() == cli_json("proofs-check", REFERENCE)
    # certify sweeps the tube controllers on the problem's grid.
    j = cli_json("sweep", REFERENCE, "--controllers", "RMPC,RMPC-L1")
    s = r.sweep
    assert list(s.runs) == ["RMPC", "RMPC-L1"]
    assert s.n_grid == j["n_grid"] == s.points.shape[0] and s.qp_count == j["qp_count"]
    m = r.metrics.to_dict()
    for key, value in j.items():
        if key in m and key != "controllers":
            assert _plain(m[key]) == value, key
    for name, cli in j["controllers"].items():
        for key, value in cli.items():
            assert m["controllers"][name][key] == value, f"{name}.{key}"


def _plain(o):
    """A metrics value without its Set objects (the approximations, which the JSON omits)."""
    if isinstance(o, dict):
        return {k: _plain(v) for k, v in o.items() if k != "approximation"}
    return o


def test_strict_findings_fail_with_a_given_grid_step(reference):
    j = run_cli("certify", REFERENCE, "--strict", "--no-adversarial", "--grid-step", "0.5", expect=(1,))
    r = tubecert.certify(reference, grid_step="0.5", adversarial=False, strict=True)
    assert_report_is_the_cli(r, j)
    assert not r.passed and r.strict and r.n_failed == 0 and r.n_findings == 1
    (finding,) = [c for c in r.checks if not c.holds]
    assert finding.finding_only and finding.status == "FINDING" and finding.name.startswith("E_u contains")
    assert r.sweep.n_grid == tubecert.sweep(r.sets, grid_step="0.5", controllers=["RMPC"]).n_grid
    # The same run without strict passes: a finding fails the verdict only when strict.
    assert tubecert.certify(reference, grid_step="0.5", adversarial=False, sweep=False).passed


@pytest.mark.parametrize("example,args,kwargs", [
    # RMPC-L1's tube does not fit (a failing line; its controller does not run), and the given W
    # misses the (M21a) box (a finding).
    (FOUR_STATE, ["--no-sweep", "--no-adversarial"], dict(sweep=False, adversarial=False)),
    # RMPC-L1's plant-input tube does not fit; RMPC's sweep still runs.
    ("examples/pendulum.yaml", ["--no-adversarial"], dict(adversarial=False)),
])
def test_a_failing_problem_fails_with_the_cli_lines(example, args, kwargs):
    j = run_cli("certify", example, *args, expect=(1,))
    r = tubecert.certify(tubecert.load(example), **kwargs)
    assert_report_is_the_cli(r, j)
    assert not r.passed
    failed = [c for c in r.checks if not c.holds and not c.finding_only]
    assert [c.name for c in failed] == [c["name"] for c in j["checks"] if not c["holds"] and not c["finding_only"]]
    assert failed[0].name == "sets rmpc_l1: the tube fits in the constraints and a terminal set exists"
    assert failed[0].status == "FAIL" and r.n_failed == len(failed)
    assert not r.sets.rmpc_l1.fits and r.sets.rmpc.fits
    assert "RMPC-L1" in r.unavailable
    if kwargs.get("sweep", True):
        assert list(r.sweep.runs) == ["RMPC"] and r.metrics is not None
    else:
        assert r.sweep is None and r.metrics is None and "sweep" not in r.timings


def test_certify_three_states_equals_the_cli():
    j = run_cli("certify", THREE_STATE, "--no-adversarial", "--grid-step", "3")
    r = tubecert.certify(tubecert.load(THREE_STATE), grid_step=3, adversarial=False)
    assert_report_is_the_cli(r, j)
    assert r.passed and r.sweep.n_grid == 27
    assert isinstance(r.sets.rmpc.Z, tubecert.Zonotope)


def test_a_grid_step_that_does_not_fit_is_an_input_error(reference):
    with pytest.raises(tubecert.InputError) as info:
        tubecert.certify(reference, grid_step=0)
    assert info.value.key == "grid_step"


def test_progress_comes_from_the_calling_thread_while_others_run(reference):
    # certify in a worker thread: the main thread keeps running (the GIL is released) and the
    # progress callback runs in the worker, the thread that called certify, one call at a time.
    calls, ticks, out = [], [], {}
    done = threading.Event()

    def progress(d, t):
        calls.append((d, t, threading.get_ident()))

    def work():
        try:
            out["ident"] = threading.get_ident()
            out["report"] = tubecert.certify(reference, grid_step="0.25", adversarial=False, progress=progress)
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    assert out["report"].passed
    assert len(ticks) > 20  # held through certify's 0.2 s or more, the GIL would allow a tick or two
    assert calls and {c[2] for c in calls} == {out["ident"]}
    total = out["report"].sweep.n_grid
    assert calls[-1][:2] == (total, total)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls) and all(c[1] == total for c in calls)


def test_an_exception_in_progress_is_raised_when_certify_returns(reference):
    calls = []

    def progress(d, t):
        calls.append(d)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        tubecert.certify(reference, grid_step="0.5", adversarial=False, progress=progress)
    assert len(calls) == 1  # not called again after it raised


def test_ctrl_c_during_certify_raises_keyboard_interrupt(reference):
    # SIGINT while the main thread is in the library (GIL released): before the sweep (the stages
    # without progress reports) it is raised when the stage ends, during the sweep at its next
    # progress report; either way a KeyboardInterrupt, no report, and the sweep not run to its end.
    # The callback is a built-in (dict.__setitem__: done -> total) that runs no Python code, so the
    # pending signal cannot be raised inside it: only the library's own check stops the call.
    seen = {}
    with pytest.raises(KeyboardInterrupt), sigint_every(0.01):
        tubecert.certify(reference, grid_step="0.1", adversarial=False, progress=seen.__setitem__)
    assert not seen or max(seen) < seen[max(seen)], "certify ran to its end"


def test_ctrl_c_during_the_sweep_of_certify_raises_keyboard_interrupt(reference):
    # The signal arrives inside the sweep (sent from its first progress report): the sweep stops
    # and certify raises KeyboardInterrupt without a report.
    calls = []

    def progress(d, t):
        calls.append(d)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        tubecert.certify(reference, grid_step="0.25", adversarial=False, progress=progress)
    assert len(calls) == 1 and calls[0] < 1000  # it stopped at the first report, far from the end
