"""tubecert: exact tube sets and certificates for robust adaptive MPC, from Python.

A thin layer over the C++ library (the module tubecert._tubecert); docs/python.md walks
through it. The first certified set:

    import tubecert
    problem = tubecert.load("examples/reference.yaml")
    sets = tubecert.tube_sets(tubecert.design(problem))
    print(sets.rmpc.Z.vertices, sets.rmpc.all_certificates_hold)
    print(tubecert.certify(problem).passed)     # the verdict of `tubecert certify`

Attribute names follow the keys of the CLI's JSON (docs/json.md). Numbers: float64 NumPy
arrays for the nearest doubles, fractions.Fraction for the exact values (exact()).
Bad input raises tubecert.InputError (message, file, key, expected, got), a reached limit
tubecert.LimitError; findings (a tube that does not fit, a failed certificate) are results.
"""

from __future__ import annotations

import json as _json
from fractions import Fraction as _Fraction

from . import _tubecert
from ._tubecert import (  # noqa: F401  (re-exported)
    CertifyReport,
    Check,
    Design,
    InputError,
    LimitError,
    ModelSets,
    Problem,
    Run,
    RunCertificate,
    Set,
    SetCertificate,
    TubecertError,
    TubeModel,
    TubeSets,
    Zonotope,
    __version__,
    certify,
    design,
    ipopt_available,
    load,
    set_time_limit,
    simulate,
    tube_sets,
)

__all__ = [
    "CertifyReport", "Check", "Design", "InputError", "LimitError", "ModelSets", "Problem", "Record",
    "Run", "RunCertificate", "Set", "SetCertificate", "TubecertError", "TubeModel", "TubeSets",
    "Zonotope", "__version__", "bounds", "certify", "design", "disturbance", "ipopt_available",
    "load", "set_time_limit", "simulate", "sweep", "tube_sets",
]


class Record:
    """A JSON object of the CLI read back: keys as attributes (and items), nested alike.

    to_dict() gives the plain dict (the CLI's JSON object as json.loads reads it).
    """

    __slots__ = ("_d",)

    def __init__(self, d):
        object.__setattr__(self, "_d", d)

    def __getattr__(self, name):
        try:
            return _wrap(self._d[name])
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, key):
        return _wrap(self._d[key])

    def __contains__(self, key):
        return key in self._d

    def __iter__(self):
        return iter(self._d)

    def keys(self):
        return self._d.keys()

    def to_dict(self):
        return self._d

    def __dir__(self):
        return list(self._d)

    def __repr__(self):
        keys = ", ".join(list(self._d)[:8])
        return f"<tubecert.Record {{{keys}{', …' if len(self._d) > 8 else ''}}}>"


def _wrap(v):
    if isinstance(v, dict):
        return Record(v)
    if isinstance(v, list):
        return [_wrap(x) for x in v]
    return v


def bounds(problem, gamma0=None, r_inf=None, l1_tolerance=1e-10):
    """The bounds of the l1 adaptive theory (the CLI's `bounds --json`, docs/bounds.md) as a Record."""
    return Record(_json.loads(_tubecert._bounds_json(problem, gamma0, r_inf, l1_tolerance)))


def disturbance(problem, random=True, adversarial=True, runs=1000, seed=1, steps=0):
    """W (M21a), the (M21b) experiment, the random and adversarial estimates (the CLI's
    `disturbance --json`, docs/disturbance.md) as a Record. steps=0: the problem's N."""
    return Record(_json.loads(_tubecert._disturbance_json(problem, random, adversarial, runs, seed, steps)))


def sweep(sets, grid_step=None, controllers=None, threads=0, progress=None):
    """The grid sweep (the CLI's `sweep`, docs/evaluation.md): a run of every controller from
    every grid point, then the metrics (M22)-(M24) and the validation.

    Returns a Record with points (n_grid, n) float64, runs[NAME] (per-point arrays feasible,
    feasible_outer, cost, cost_outer, final_error, steps, failure, certificates_hold, …) and
    metrics (the keys of `sweep --json`). progress(done, total) is called between chunks of
    the grid; Ctrl-C stops the sweep there with KeyboardInterrupt.
    """
    r = _tubecert._sweep(sets, grid_step, controllers, threads, progress)
    return Record(r)


# ---- the products of certify as Records -----------------------------------------------------------

def _report_bounds(self):
    """The bounds stage (the keys of `bounds --json`) as a Record."""
    return Record(_json.loads(self._bounds_json()))


def _report_disturbance(self):
    """The disturbance stage (the keys of `disturbance --json`; the adversarial search only
    when certify ran it) as a Record."""
    return Record(_json.loads(self._disturbance_json()))


def _report_proofs_check(self):
    """The proofs-check stage (the keys of `proofs-check --json`) as a Record."""
    return Record(_json.loads(self._proofs_check_json()))


def _report_sweep(self):
    """The sweep of the tube controllers as tubecert.sweep returns it (points, runs[NAME],
    metrics), or None when certify ran no sweep."""
    r = self._sweep()
    return None if r is None else Record(r)


def _report_metrics(self):
    """The sweep's metrics and validation (the keys of `sweep --json`), or None without a sweep."""
    r = self._sweep()
    return None if r is None or "metrics" not in r else Record(r["metrics"])


CertifyReport.bounds = property(_report_bounds)
CertifyReport.disturbance = property(_report_disturbance)
CertifyReport.proofs_check = property(_report_proofs_check)
CertifyReport.sweep = property(_report_sweep)
CertifyReport.metrics = property(_report_metrics)


# ---- Problem.from_dict ---------------------------------------------------------------------------

def _plain(v, path):
    """A problem-file value as JSON-compatible data (YAML is a superset of JSON)."""
    if isinstance(v, dict):
        return {str(k): _plain(x, f"{path}.{k}" if path else str(k)) for k, x in v.items()}
    if hasattr(v, "tolist") and not isinstance(v, (str, bytes)):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x, f"{path}[{i}]") for i, x in enumerate(v)]
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return v
    if isinstance(v, _Fraction):
        return str(v)  # "p/q" or "p": read exactly
    if isinstance(v, float):
        # json writes the shortest decimal of the double ("0.1", read as 1/10); NaN and inf
        # come out as words the reader refuses with the key path.
        return v
    return v


def _from_dict(d, file="<dict>"):
    """A Problem from a dict with the problem file's keys (docs/problem-file.md).

    Numbers may be int, float, fractions.Fraction or str ("1/3", "5e-5"). A float is read
    from its shortest decimal text, as a problem file would be: 0.1 is the rational 1/10, not
    the double nearest it. Validation errors raise tubecert.InputError naming `file` and the
    key path, as for a file.
    """
    if not isinstance(d, dict):
        raise TypeError("Problem.from_dict: expected a dict")
    plain = _plain(d, "")
    text = _json.dumps(plain, ensure_ascii=True)
    problem = _tubecert._parse_problem(text, file)
    # plant.sample_time is validated by the reader but not kept in the library's Problem (only
    # check-run reads it): the object keeps it, read from the same text the reader saw.
    ts = plain.get("plant", {}).get("sample_time") if isinstance(plain.get("plant"), dict) else None
    if ts is not None:
        problem._sample_time = _tubecert._user_number(ts if isinstance(ts, str) else _json.dumps(ts))
    return problem


Problem.from_dict = staticmethod(_from_dict)
