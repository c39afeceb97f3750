"""Bad input raises tubecert.InputError with the CLI's message, file and key path; problems
round-trip through dicts; findings are results, not exceptions."""
from fractions import Fraction

import pytest

import tubecert
from conftest import REFERENCE, run_cli


def write_variant(tmp_path, old, new, name="variant.yaml"):
    text = open(REFERENCE, encoding="utf-8").read()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new), encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("old,new,key", [
    ("[-0.5, -0.2]]", "[-0.5, abc]]", "plant.A[1][1]"),
    ("theta_true: [-0.0425, -0.0425]", "theta_true: [-0.0425, 0.5]", "uncertainty.theta_true[1]"),
    ("omega: 0.95", "omega: 2.5", "l1.filter.first_order.omega"),
])
def test_load_errors_carry_the_cli_message_file_and_key(tmp_path, old, new, key):
    path = write_variant(tmp_path, old, new)
    cli = run_cli("sets", path, expect=(2,))["error"]
    with pytest.raises(tubecert.InputError) as info:
        tubecert.load(path)
    e = info.value
    assert e.key == key == cli["key"]
    assert e.file == path == cli["file"]
    assert e.message == str(e) == cli["message"]
    assert isinstance(e, ValueError) and isinstance(e, tubecert.TubecertError)


def test_missing_file_is_an_input_error():
    with pytest.raises(tubecert.InputError) as info:
        tubecert.load("examples/no_such_problem.yaml")
    assert info.value.file == "examples/no_such_problem.yaml"
    assert info.value.key == ""


def test_to_dict_round_trip(reference):
    d = reference.to_dict()
    assert d["plant"]["A"] == [[Fraction(1), Fraction(1, 2)], [Fraction(-1, 2), Fraction(-1, 5)]]
    assert d["mpc"]["N"] == 15 and isinstance(d["mpc"]["N"], int)
    assert d["mpc"]["mrpi_epsilon"] == Fraction(1, 20000)
    again = tubecert.Problem.from_dict(d)
    assert again.to_dict() == d
    assert again.name == "reference"


def test_from_dict_reads_floats_as_their_decimal_and_gives_the_same_sets(reference_sets):
    d = {
        "name": "reference",
        "plant": {"A": [[1.0, 0.5], [-0.5, -0.2]], "b": [0.5, 0.5], "c": [1, 0], "k_m": [0, 0]},
        "constraints": {"X": {"box": {"lo": [-5, -2], "hi": [5, 2]}}, "U": {"lo": -5, "hi": 5}},
        "uncertainty": {"theta": {"lo": [-0.05, -0.05], "hi": [0.05, 0.05]}, "xi": {"lo": -0.2, "hi": 0.2},
                        "theta_true": [-0.0425, -0.0425], "xi_true": -0.175},
        "l1": {"filter": {"first_order": {"omega": 0.95}}},
        "mpc": {"Q": {"diag": [1, 0.1]}, "R": 0.055, "N": 15, "H": 9, "mrpi_epsilon": 5e-5},
        "evaluation": {"trajectory_x0": [-3.0, -1.0]},
        "disturbance": {"r_max": 5},
    }
    p = tubecert.Problem.from_dict(d)
    assert p.to_dict()["plant"]["A"][1][1] == Fraction(-1, 5)  # 0.2 read as 1/5, not the double
    sets = tubecert.tube_sets(tubecert.design(p))
    for model in ("rmpc", "rmpc_l1"):
        assert sets[model].Z.exact() == reference_sets[model].Z.exact()
        assert sets[model].K_H.exact() == reference_sets[model].K_H.exact()


def test_from_dict_errors_name_the_key_path(reference):
    d = reference.to_dict()
    d["plant"]["A"][1][0] = "abc"
    with pytest.raises(tubecert.InputError) as info:
        tubecert.Problem.from_dict(d, file="my_design")
    assert info.value.key == "plant.A[1][0]" and info.value.file == "my_design"
    assert info.value.message.startswith("my_design: plant.A[1][0]: expected a number")
    d = reference.to_dict()
    d["uncertainty"]["theta_true"] = [Fraction(1, 2), 0]
    with pytest.raises(tubecert.InputError) as info:
        tubecert.Problem.from_dict(d)
    assert info.value.key == "uncertainty.theta_true[0]"
    d = reference.to_dict()
    d["mpc"]["colour"] = 3
    with pytest.raises(tubecert.InputError) as info:
        tubecert.Problem.from_dict(d)
    assert "colour" in info.value.key


def test_x0_outside_X_is_an_input_error(reference_sets):
    with pytest.raises(tubecert.InputError) as info:
        tubecert.simulate(reference_sets, "LQR", x0=[6, 0])
    assert info.value.key == "x0"
    with pytest.raises(ValueError):
        tubecert.simulate(reference_sets, "NOPE")


def test_a_tube_that_does_not_fit_is_a_finding_not_an_exception():
    # examples/pendulum.yaml: RMPC-L1's plant-input tube does not fit (README).
    cli = run_cli("sets", "examples/pendulum.yaml", expect=(1,))
    sets = tubecert.tube_sets(tubecert.design(tubecert.load("examples/pendulum.yaml")))
    m = sets.rmpc_l1
    assert not m.fits and m.failure == cli["rmpc_l1"]["finding"]
    assert m.Z is None and m.K_H is None and not m.all_certificates_hold
    assert not sets.all_certificates_hold
    assert sets.rmpc.fits
    run = tubecert.simulate(sets, "RMPC-L1")
    assert not run.available and run.unavailable_reason
    assert tubecert.simulate(sets, "RMPC").available


def test_sample_time_is_kept_by_load_and_from_dict(tmp_path, reference):
    # The library checks plant.sample_time but keeps it out of its Problem (only check-run reads
    # it); the Python Problem keeps it, so to_dict gives it back.
    assert reference.sample_time is None and "sample_time" not in reference.to_dict()["plant"]
    path = write_variant(tmp_path, "  k_m: [0, 0]", "  sample_time: 0.01\n  k_m: [0, 0]")
    p = tubecert.load(path)
    assert p.sample_time == Fraction(1, 100)
    d = p.to_dict()
    assert d["plant"]["sample_time"] == Fraction(1, 100)
    again = tubecert.Problem.from_dict(d)
    assert again.sample_time == Fraction(1, 100) and again.to_dict() == d
    for value, exact in [(0.02, Fraction(1, 50)), ("1/3", Fraction(1, 3)), (2, Fraction(2)), (Fraction(1, 7), Fraction(1, 7))]:
        d["plant"]["sample_time"] = value
        assert tubecert.Problem.from_dict(d).sample_time == exact
    d["plant"]["sample_time"] = -1
    with pytest.raises(tubecert.InputError) as info:
        tubecert.Problem.from_dict(d)
    assert info.value.key == "plant.sample_time"
    # A design and its sets give back the Problem they were made from, sample_time and all.
    design = tubecert.design(p)
    assert design.problem is p
    assert tubecert.tube_sets(design).design.problem.sample_time == Fraction(1, 100)
    assert tubecert.tube_sets(tubecert.design(p)).design.problem is p
