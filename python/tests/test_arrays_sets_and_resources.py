"""Array shapes and dtypes, exact membership and support, zonotopes (n = 3), the GIL released
in long calls, Ctrl-C in a sweep, and no growth of memory or reference counts over 1000 calls."""
import gc
import os
import sys
import threading
import time
from fractions import Fraction

import numpy as np
import pytest

import tubecert
from conftest import run_cli, sigint_every


def test_set_arrays_have_the_documented_shapes_and_dtypes(reference_sets):
    Z = reference_sets.rmpc.Z
    assert Z.A.dtype == np.float64 and Z.A.shape == (Z.facets, 2)
    assert Z.b.dtype == np.float64 and Z.b.shape == (Z.facets,)
    assert Z.vertices.dtype == np.float64 and Z.vertices.shape == (Z.num_vertices, 2)
    assert isinstance(Z.volume, float) and Z.volume > 0
    U = reference_sets.rmpc.U_bar
    assert U.A.shape == (2, 1) and U.vertices.shape == (2, 1)
    lo, hi = Z.bounding_box()
    assert lo.shape == hi.shape == (2,)
    ex = Z.exact()
    assert set(ex) == {"A", "b", "vertices", "volume"}
    assert all(isinstance(v, Fraction) for row in ex["vertices"] for v in row)


def test_run_arrays_have_the_documented_shapes_and_dtypes(reference, reference_sets):
    N, n = reference.N, reference.n
    r = tubecert.simulate(reference_sets, "RMPC")
    assert r.completed
    assert r.x.shape == (N + 1, n) and r.x.dtype == np.float64
    assert r.u.shape == r.v.shape == (N,) and r.u.dtype == np.float64
    assert r.w.shape == r.x0_star.shape == (N, n)
    assert r.qp_iterations.shape == (N,) and r.qp_iterations.dtype == np.int64
    assert len(r.qp_status) == N and len(r.predicted) == N
    assert r.predicted[0].shape == (reference.H + 1, n)
    assert np.array_equal(r.predicted[0][0], r.x0_star[0])
    lqr = tubecert.simulate(reference_sets, "LQR")  # x(1) leaves X: one step taken, x(0) and x(1) kept
    assert not lqr.completed and lqr.x.shape == (2, n) and lqr.u.shape == (1,)
    assert np.isnan(lqr.x0_star).all() and lqr.final_error is None
    assert lqr.violation["constraint"] == "x(k+1) ∈ X"
    c = r.certificates[0]
    assert c.id == c.name and isinstance(c.holds, bool) and isinstance(c.margin, float) and isinstance(c.step, int)


def test_the_l1_estimates_per_step(reference, reference_sets):
    N, n = reference.N, reference.n
    r = tubecert.simulate(reference_sets, "RMPC-L1")
    assert r.theta_hat.shape == (N, n) and r.xi_hat.shape == (N,) and r.theta_hat.dtype == np.float64
    # rho_hat0 = 0 on the reference: the estimate used at step 0 is exactly 0.
    assert np.array_equal(r.theta_hat[0], np.zeros(n)) and r.xi_hat[0] == 0.0
    # The projection keeps the estimate in Θ × Ξ (|θ_i| <= 0.05, |ξ| <= 0.2), and it moves.
    assert np.all(np.abs(r.theta_hat) <= 0.05) and np.all(np.abs(r.xi_hat) <= 0.2)
    assert np.any(r.theta_hat[1:] != 0.0) or np.any(r.xi_hat[1:] != 0.0)
    # Controllers without the l1 layer have none.
    rmpc = tubecert.simulate(reference_sets, "RMPC")
    assert np.isnan(rmpc.theta_hat).all() and np.isnan(rmpc.xi_hat).all()


def test_membership_and_support_are_exact(reference_sets):
    Z = reference_sets.rmpc.Z
    ex = Z.exact()
    for a, b in zip(ex["A"], ex["b"]):
        assert Z.support(a) == b  # every canonical row is a facet: h_Z(a_i) = b_i exactly
    v = ex["vertices"][0]
    assert Z.contains(v)
    a, b = ex["A"][0], ex["b"][0]
    # The vertex moved outwards by 2^-200 along a facet normal through it: outside, exactly.
    row = next(i for i, (ai, bi) in enumerate(zip(ex["A"], ex["b"])) if sum(x * y for x, y in zip(ai, v)) == bi)
    a = ex["A"][row]
    out = [x + Fraction(1, 2**200) * y for x, y in zip(v, a)]
    assert not Z.contains(out)
    assert Z.contains([Fraction(0), Fraction(0)])
    assert Z.contains(np.zeros(2)) and Z.contains(["0", "1/1000"])
    assert not Z.contains([10.0, 0.0])
    with pytest.raises(ValueError):
        Z.contains([0.0])
    K_H = reference_sets.rmpc_l1.K_H
    x0 = [-3, -1]
    assert K_H.contains(x0) == reference_sets.rmpc_l1.K_H_contains(x0) is True
    assert "Polyhedron('H'" in K_H.to_mpt3("K_H")


def test_zonotope_for_three_states():
    problem = tubecert.load("examples/three_state.yaml")
    sets = tubecert.tube_sets(tubecert.design(problem))
    cli = run_cli("sets", "examples/three_state.yaml")
    Z, jz = sets.rmpc.Z, cli["rmpc"]["Z"]
    assert isinstance(Z, tubecert.Zonotope) and not sets.rmpc.explicit_sets
    assert Z.centre.shape == (3,) and Z.center.tolist() == jz["centre"]
    assert Z.generators.shape == (3, Z.num_generators) == (3, jz["num_generators"])
    assert Z.generators.tolist() == jz["generators"]
    assert Z.volume is None and sets.rmpc.K_H is None
    c = Z.exact()["centre"]
    assert Z.contains(c)
    g = [row[0] for row in Z.exact()["generators"]]
    d = [Fraction(1), Fraction(0), Fraction(0)]
    assert Z.support(d) >= c[0]
    assert not Z.contains([x + 1000 for x in c])
    assert sets.rmpc.K_H_contains([0, 0, 0])
    assert len(g) == 3


def test_long_calls_release_the_gil(reference_sets):
    ticks = []
    done = threading.Event()

    def work():
        try:
            tubecert.sweep(reference_sets, grid_step="0.1", controllers=["RMPC", "RMPC-L1"])
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    # With the GIL held through the sweep this loop could not run while it works (a tick or two at
    # most); released, it ticks about once a millisecond through the sweep's 0.1 s or more.
    assert len(ticks) > 20


def test_ctrl_c_stops_a_sweep(reference_sets):
    # SIGINT from another thread while the main thread is in the library (GIL released): the
    # sweep stops after the chunk it is in with KeyboardInterrupt, before its last chunk.
    # A built-in callback (dict.__setitem__: done -> total) runs no Python code, so the pending
    # signal cannot be raised inside it: only the library's own check stops the sweep.
    seen = {}
    with pytest.raises(KeyboardInterrupt), sigint_every(0.01):
        tubecert.sweep(reference_sets, grid_step="0.1", progress=seen.__setitem__)
    assert not seen or max(seen) < seen[max(seen)], "the sweep ran to its end"


def test_an_exception_in_the_progress_callback_stops_the_sweep(reference_sets):
    calls = []

    def progress(done, total):
        calls.append(done)
        if done == 2:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        tubecert.sweep(reference_sets, grid_step="0.25", progress=progress)
    assert calls == [1, 2]


def test_a_progress_callback_sees_every_chunk(reference_sets):
    calls = []
    s = tubecert.sweep(reference_sets, grid_step="1", controllers=["LQR"], progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1][0] == calls[-1][1]
    assert s.points.shape == (s.n_grid, 2) and s.runs.LQR.feasible.dtype == np.bool_
    assert s.runs.LQR.cost.shape == (s.n_grid,)


def _rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_no_growth_over_1000_calls(reference_sets):
    m = reference_sets.rmpc

    def calls():
        Z = m.Z
        Z.vertices, Z.A, Z.b, Z.exact(), Z.contains([0.1, 0.2]), Z.support([1, 0])
        m.certificates, m.K_bar
        r = tubecert.simulate(reference_sets, "RMPC")
        r.x, r.u, r.certificates, r.predicted

    for _ in range(100):  # warm-up: caches, allocator pools
        calls()
    gc.collect()
    refs = sys.getrefcount(reference_sets), sys.getrefcount(m)
    rss = _rss_bytes()
    blocks = sys.getallocatedblocks()
    for _ in range(1000):
        calls()
    gc.collect()
    assert (sys.getrefcount(reference_sets), sys.getrefcount(m)) == refs
    assert sys.getallocatedblocks() - blocks < 1000  # Python objects: nothing kept per call
    grown = _rss_bytes() - rss
    # A run kept alive costs ~13 kB of resident memory (measured): leaking the runs would add ~13 MiB.
    assert grown < 8 * 2**20, f"resident memory grew by {grown / 2**20:.1f} MiB over 1000 calls"
