"""Every number the bindings return equals the CLI's JSON on the shipped reference example."""
from fractions import Fraction

import numpy as np
import pytest

import tubecert
from conftest import REFERENCE, run_cli

SET_KEYS = ["W", "Z", "X_bar", "U_bar", "Xf_bar", "Xf_nominal", "K_H"]
CONTROLLERS = ["LQR", "MPC", "RMPC", "L1AC", "LQR-L1", "MPC-L1", "RMPC-L1"]


def assert_set_equal(s, j, where):
    assert s.A.tolist() == j["A"], where + ".A"
    assert s.b.tolist() == j["b"], where + ".b"
    assert s.vertices.tolist() == j["vertices"], where + ".vertices"
    assert s.volume == j["volume"], where + ".volume"
    assert s.facets == j["facets"], where + ".facets"
    assert s.num_vertices == j["num_vertices"], where + ".num_vertices"


@pytest.mark.parametrize("model", ["rmpc", "rmpc_l1"])
def test_sets_equal_the_cli_json(reference_sets, cli_sets, model):
    m, j = getattr(reference_sets, model), cli_sets[model]
    assert m.key == model and m.fits
    for key in SET_KEYS:
        assert_set_equal(getattr(m, key), j[key], f"{model}.{key}")
    assert len(m.K_bar) == len(j["K_bar"])
    for i, (s, js) in enumerate(zip(m.K_bar, j["K_bar"])):
        assert_set_equal(s, js, f"{model}.K_bar[{i}]")
    assert m.B.tolist() == j["B"]
    assert m.K.tolist() == j["K"]
    assert m.K_significant_bits == j["K_significant_bits"]
    assert m.closed_loop_spectral_radius == j["closed_loop_spectral_radius"]
    assert m.explicit_sets == j["explicit_sets"]
    assert m.mrpi == j["mrpi"]
    assert m.W.source == j["W"]["source"] and m.W.key == j["W"]["key"]
    assert m.Xf_bar.gilbert_tan_steps == j["Xf_bar"]["gilbert_tan_steps"]
    assert m.Xf_nominal.gilbert_tan_steps == j["Xf_nominal"]["gilbert_tan_steps"]
    assert [(c.name, c.holds, c.margin, c.where) for c in m.certificates] == [
        (c["name"], c["holds"], c["margin"], c["where"]) for c in j["certificates"]]
    assert m.all_certificates_hold == j["all_certificates_hold"] is True
    pi, jpi = m.plant_input, j["plant_input"]
    assert pi["in_tube"] == jpi["in_tube"] and pi["note"] == jpi["note"]
    for key in ("U_bar", "E_u"):
        assert (key in pi) == (key in jpi)
        if key in jpi:
            assert_set_equal(pi[key], jpi[key], f"{model}.plant_input.{key}")


def test_exact_sets_equal_the_cli_exact_json(reference_sets):
    j = run_cli("sets", REFERENCE, "--exact")
    for model in ("rmpc", "rmpc_l1"):
        for key in SET_KEYS:
            ex = getattr(reference_sets[model], key).exact()
            je = j[model][key]["exact"]
            assert ex["A"] == [[Fraction(x) for x in row] for row in je["A"]], f"{model}.{key}"
            assert ex["b"] == [Fraction(x) for x in je["b"]]
            assert ex["vertices"] == [[Fraction(x) for x in row] for row in je["vertices"]]
            assert ex["volume"] == Fraction(je["volume"])
            assert all(isinstance(x, Fraction) for x in ex["b"])


def test_to_json_is_the_cli_object(reference_sets, cli_sets):
    import json
    mine = json.loads(reference_sets.to_json())
    for model in ("rmpc", "rmpc_l1"):
        mine[model].pop("seconds"), cli_sets[model].pop("seconds", None)
    mine.pop("seconds"), cli_sets.pop("seconds", None)
    assert mine == cli_sets


def test_simulate_equals_the_cli_json(reference_sets, cli_simulate):
    runs = tubecert.simulate(reference_sets, "all")
    assert list(runs) == CONTROLLERS
    assert cli_simulate["unavailable"] == {}
    for name, r in runs.items():
        j = cli_simulate["controllers"][name]
        assert r.available and r.controller == j["controller"] == name
        assert r.x0.tolist() == j["x0"]
        assert r.x.tolist() == j["x"], name
        steps = j["steps"]
        assert r.u.tolist() == [s["u"] for s in steps], name
        assert r.v.tolist() == [s["v"] for s in steps], name
        assert r.w.tolist() == [s["w"] for s in steps], name
        assert [None if np.isnan(row).all() else row.tolist() for row in r.x0_star] == [s["x0_star"] for s in steps]
        assert r.qp_status == [s["qp_status"] for s in steps]
        assert r.qp_iterations.tolist() == [s["qp_iterations"] for s in steps]
        for key in ("completed", "feasible", "feasible_outer", "cost", "cost_outer", "final_error",
                    "all_certificates_hold"):
            assert getattr(r, key) == j[key], f"{name}.{key}"
        for key in ("violation", "violation_outer"):
            mine = getattr(r, key)
            if mine is not None:
                mine = {k: v for k, v in mine.items() if k != "proven"}
            assert mine == j[key], f"{name}.{key}"
        assert [(c.name, c.holds, c.margin, c.margin_exact, c.step, c.where, c.evaluations, c.premise_failed_steps)
                for c in r.certificates] == [
            (c["name"], c["holds"], c["margin"], c["margin_exact"], c["step"], c["where"], c["evaluations"],
             c["premise_failed_steps"]) for c in j["certificates"]], name


def test_simulate_from_another_x0_equals_the_cli(reference_sets):
    j = run_cli("simulate", REFERENCE, "--controller", "RMPC-L1", "--x0", "1.5,-0.5")["controllers"]["RMPC-L1"]
    r = tubecert.simulate(reference_sets, "RMPC-L1", x0=[1.5, -0.5])
    assert r.x.tolist() == j["x"] and r.u.tolist() == [s["u"] for s in j["steps"]]
    assert [c.margin for c in r.certificates] == [c["margin"] for c in j["certificates"]]
    exact = tubecert.simulate(reference_sets, "RMPC-L1", x0=[Fraction(3, 2), "-0.5"])
    assert exact.x.tolist() == r.x.tolist()


def test_bounds_equal_the_cli_json(reference):
    j = run_cli("bounds", REFERENCE)
    b = tubecert.bounds(reference)
    assert b.to_dict() == j
    assert isinstance(b, tubecert.Record)
    assert b.lambda_theta == j["lambda_theta"] and b.gamma0_star == j["gamma0_star"]
    assert b.lqr.to_dict() == j["lqr"]


def test_sweep_equals_the_cli_json(reference_sets):
    j = run_cli("sweep", REFERENCE, "--grid-step", "0.5")
    s = tubecert.sweep(reference_sets, grid_step="0.5")
    assert s.n_grid == j["n_grid"] and s.qp_count == j["qp_count"]
    assert s.grid_step == j["grid_step"] and s.grid_step_exact == Fraction(j["grid_step_exact"])
    m = s.metrics
    assert m.area_X == j["area_X"] and m.measure == j["measure"]
    assert m.K_H_area.to_dict() == j["K_H_area"]
    for name in CONTROLLERS:
        mine, cli = m.controllers[name].to_dict(), j["controllers"][name]
        for key, value in cli.items():
            assert mine[key] == value, f"{name}.{key}"
        runs = s.runs[name]
        assert int(runs.feasible.sum()) == cli["n_feasible"]
        assert int(runs.feasible_outer.sum()) == cli["n_feasible_outer"]
    for zeta, per in j["sublevel"].items():
        for name, e in per.items():
            assert m.sublevel[zeta][name].to_dict() == e, (zeta, name)
    for name, e in j["validation"].items():
        mine = m.validation[name].to_dict()
        assert mine == e, name


def _without_seconds(o):
    if isinstance(o, dict):
        return {k: _without_seconds(v) for k, v in o.items() if "seconds" not in k}
    if isinstance(o, list):
        return [_without_seconds(v) for v in o]
    return o


def test_disturbance_equals_the_cli_json(reference):
    j = run_cli("disturbance", REFERENCE, "--no-adversarial", "--runs", "200")
    d = tubecert.disturbance(reference, adversarial=False, runs=200)
    assert _without_seconds(d.to_dict()) == _without_seconds(j)
    assert _without_seconds(d.W_l1.to_dict()) == _without_seconds(j["W_l1"]) and d.random is not None
