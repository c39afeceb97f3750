"""Every number the bindings return equals the CLI's JSON: on examples/reference.yaml, and for
bounds, sets, simulate, disturbance and a coarse sweep also on a 3-state and a 4-state example."""
from fractions import Fraction

import numpy as np
import pytest

import tubecert
from conftest import FOUR_STATE, REFERENCE, THREE_STATE, run_cli

SET_KEYS = ["W", "Z", "X_bar", "U_bar", "Xf_bar", "Xf_nominal", "K_H"]
CONTROLLERS = ["LQR", "MPC", "RMPC", "L1AC", "LQR-L1", "MPC-L1", "RMPC-L1"]


def assert_set_equal(s, j, where):
    assert s.A.tolist() == j["A"], where + ".A"
    assert s.b.tolist() == j["b"], where + ".b"
    assert s.vertices.tolist() == j["vertices"], where + ".vertices"
    assert s.volume == j["volume"], where + ".volume"
    assert s.facets == j["facets"], where + ".facets"
    assert s.num_vertices == j["num_vertices"], where + ".num_vertices"


def assert_pair_equal(box, j, where):
    lo, hi = box
    assert lo.tolist() == j["lo"] and hi.tolist() == j["hi"], where


# The shipped examples compared number by number: the planar reference (every set explicit), a
# 3-state one (Z a zonotope, K_H implicit) and a 4-state one whose RMPC-L1 tube does not fit.
EXAMPLES = [REFERENCE, THREE_STATE, FOUR_STATE]
SETS_EXIT = {REFERENCE: (0,), THREE_STATE: (0,), FOUR_STATE: (1,)}  # 1: a finding


@pytest.mark.parametrize("example", EXAMPLES)
@pytest.mark.parametrize("model", ["rmpc", "rmpc_l1"])
def test_sets_equal_the_cli_json(example_sets, cli_json, example, model):
    sets = example_sets(example)
    m, j = getattr(sets, model), cli_json("sets", example, expect=SETS_EXIT[example])[model]
    assert m.key == model
    if "finding" in j:  # the tube does not fit: a finding, no sets
        assert not m.fits and m.failure == j["finding"] and j["sets"] is None
        assert m.Z is None and m.K_H is None and m.K_H_bounding_box() is None and not m.all_certificates_hold
        return
    assert m.fits
    explicit = [k for k in SET_KEYS if k not in ("Z", "K_H")]
    for key in explicit:
        assert_set_equal(getattr(m, key), j[key], f"{model}.{key}")
    if m.explicit_sets:
        assert_set_equal(m.Z, j["Z"], f"{model}.Z")
        assert_set_equal(m.K_H, j["K_H"], f"{model}.K_H")
    else:
        Z, jz = m.Z, j["Z"]
        assert isinstance(Z, tubecert.Zonotope) and jz["form"] == "zonotope"
        assert Z.centre.tolist() == jz["centre"] and Z.generators.tolist() == jz["generators"]
        assert Z.num_generators == jz["num_generators"] and Z.volume is jz["volume"] is None
        assert_pair_equal(Z.bounding_box(), jz["bounding_box"], f"{model}.Z.bounding_box")
        assert m.K_H is None and j["K_H"]["form"] == "sum" and not j["K_H"]["empty"]
        assert_pair_equal(m.K_H_bounding_box(), j["K_H"]["bounding_box"], f"{model}.K_H.bounding_box")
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
    if example == REFERENCE:
        assert m.K_H_bounding_box()[0].tolist() == m.K_H.bounding_box()[0].tolist()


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


@pytest.mark.parametrize("example", EXAMPLES)
def test_to_json_is_the_cli_object(example_sets, cli_json, example):
    import json
    mine, cli = json.loads(example_sets(example).to_json()), cli_json("sets", example, expect=SETS_EXIT[example])
    for o in (mine, cli):
        o.pop("seconds", None)
        for model in ("rmpc", "rmpc_l1"):
            if isinstance(o[model], dict):
                o[model].pop("seconds", None)
    assert mine == cli


# A start inside X for the examples without evaluation.trajectory_x0.
X0 = {REFERENCE: None, THREE_STATE: "1,-0.5,0.5", FOUR_STATE: "1,-0.5,0.25,0"}


def assert_run_equal(r, j, name):
    assert r.controller == j["controller"] == name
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


@pytest.mark.parametrize("example", EXAMPLES)
def test_simulate_equals_the_cli_json(example_sets, cli_json, example):
    x0 = X0[example]
    cli = cli_json("simulate", example, *(["--x0", x0] if x0 else []), expect=SETS_EXIT[example])
    runs = tubecert.simulate(example_sets(example), "all", x0=None if x0 is None else x0.split(","))
    assert list(runs) == CONTROLLERS
    for name, r in runs.items():
        if name in cli["unavailable"]:
            assert not r.available and r.unavailable_reason == cli["unavailable"][name]
            assert name not in cli["controllers"]
            continue
        assert r.available and r.unavailable_reason == ""
        assert_run_equal(r, cli["controllers"][name], name)
    assert (example == FOUR_STATE) == ("RMPC-L1" in cli["unavailable"])


def test_simulate_from_another_x0_equals_the_cli(reference_sets):
    j = run_cli("simulate", REFERENCE, "--controller", "RMPC-L1", "--x0", "1.5,-0.5")["controllers"]["RMPC-L1"]
    r = tubecert.simulate(reference_sets, "RMPC-L1", x0=[1.5, -0.5])
    assert r.x.tolist() == j["x"] and r.u.tolist() == [s["u"] for s in j["steps"]]
    assert [c.margin for c in r.certificates] == [c["margin"] for c in j["certificates"]]
    exact = tubecert.simulate(reference_sets, "RMPC-L1", x0=[Fraction(3, 2), "-0.5"])
    assert exact.x.tolist() == r.x.tolist()


@pytest.mark.parametrize("example", EXAMPLES)
def test_bounds_equal_the_cli_json(example):
    j = run_cli("bounds", example)
    b = tubecert.bounds(tubecert.load(example))
    assert b.to_dict() == j
    assert isinstance(b, tubecert.Record)
    assert b.lambda_theta == j["lambda_theta"] and b.gamma0_star == j["gamma0_star"]
    assert b.lqr.to_dict() == j["lqr"]


@pytest.mark.parametrize("example,step", [(REFERENCE, "0.5"), (FOUR_STATE, "3")])
def test_sweep_equals_the_cli_json(example_sets, example, step):
    j = run_cli("sweep", example, "--grid-step", step, expect=(0, 1))  # 1: a certificate fails (FOUR_STATE's RMPC)
    s = tubecert.sweep(example_sets(example), grid_step=step)
    assert s.n_grid == j["n_grid"] and s.qp_count == j["qp_count"]
    assert s.grid_step == j["grid_step"] and s.grid_step_exact == Fraction(j["grid_step_exact"])
    assert s.points.shape == (j["n_grid"], tubecert.load(example).n)
    assert s.unavailable.to_dict() == j["unavailable"]
    m = s.metrics
    assert m.area_X == j["area_X"] and m.measure == j["measure"] and m.ball_sides == j["ball_sides"]
    assert m.K_H_area.to_dict() == j["K_H_area"]
    assert m.K_H_area_bounds.to_dict() == j["K_H_area_bounds"]
    assert sorted(m.controllers.keys()) == sorted(j["controllers"])
    for name, cli in j["controllers"].items():
        mine = m.controllers[name].to_dict()
        for key, value in cli.items():
            assert mine[key] == value, f"{name}.{key}"
        runs = s.runs[name]
        assert int(runs.feasible.sum()) == cli["n_feasible"]
        assert int(runs.feasible_outer.sum()) == cli["n_feasible_outer"]
        if "certificate_failures" in cli:
            assert int((~runs.certificates_hold).sum()) == cli["certificate_failures"]
    for zeta, per in j["sublevel"].items():
        for name, e in per.items():
            assert m.sublevel[zeta][name].to_dict() == e, (zeta, name)
    assert sorted(m.validation.keys()) == sorted(j["validation"])
    for name, e in j["validation"].items():
        mine = m.validation[name].to_dict()
        assert mine == e, name


def _without_seconds(o):
    if isinstance(o, dict):
        return {k: _without_seconds(v) for k, v in o.items() if "seconds" not in k}
    if isinstance(o, list):
        return [_without_seconds(v) for v in o]
    return o


@pytest.mark.parametrize("example", EXAMPLES)
def test_disturbance_equals_the_cli_json(example):
    j = run_cli("disturbance", example, "--no-adversarial", "--runs", "200")
    d = tubecert.disturbance(tubecert.load(example), adversarial=False, runs=200)
    assert _without_seconds(d.to_dict()) == _without_seconds(j)
    assert _without_seconds(d.W_l1.to_dict()) == _without_seconds(j["W_l1"]) and d.random is not None
