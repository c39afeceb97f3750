#!/usr/bin/env python3
"""The reference example from Python: exact tube sets, the seven controllers from one initial
state, and the figures, drawn with matplotlib (headless, Agg) into PNG files.

    /usr/bin/python3 examples/python/reference_figures.py [--problem FILE] [--out DIR]

Writes DIR/sets.png (both models' sets), DIR/trajectories.png (the seven runs over K_H,
with RMPC-L1's tube x̄0*(k) ⊕ Z) and DIR/inputs.png (u(k), v(k) against U and V), and prints
one line per controller. Exit 0 when the figures are written and every certificate (sets and
runs) holds, 1 when a certificate fails, 2 for a problem that is not planar. docs/python.md
walks through this file.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tubecert  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "..", "reference.yaml")

COLOURS = {"LQR": "#1f77b4", "MPC": "#ff7f0e", "RMPC": "#2ca02c", "L1AC": "#7f7f7f",
           "LQR-L1": "#9467bd", "MPC-L1": "#8c564b", "RMPC-L1": "#d62728"}


def outline(ax, s, **style):
    """A 2-D Set as a closed outline (its vertices are counter-clockwise)."""
    v = s.vertices
    if len(v) == 0:
        return
    v = np.vstack([v, v[:1]])
    ax.plot(v[:, 0], v[:, 1], **style)


def fill(ax, s, **style):
    if s.num_vertices:
        ax.fill(s.vertices[:, 0], s.vertices[:, 1], **style)


def start_point(problem):
    """evaluation.trajectory_x0, else the first grid point (the lower corner of X's box)."""
    if problem.trajectory_x0 is not None:
        return problem.trajectory_x0
    lo, _ = problem.X.bounding_box()
    return lo if problem.X.contains(lo) else problem.X.vertices.mean(axis=0)


def draw_sets(sets, path):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), constrained_layout=True)
    for ax, model in zip(axes, sets):
        X = sets.design.problem.X
        outline(ax, X, color="black", lw=1.5, label="X")
        if not model.fits:
            ax.set_title(f"{model.key}: the tube does not fit")
            continue
        fill(ax, model.K_H, color="#d62728", alpha=0.12)
        outline(ax, model.K_H, color="#d62728", lw=1.5, label=f"K_H (area {model.K_H.volume:.3f})")
        outline(ax, model.X_bar, color="#1f77b4", lw=1.2, ls="--", label="X̄ = X ⊖ Z")
        outline(ax, model.Xf_bar, color="#2ca02c", lw=1.2, label="X̄f")
        fill(ax, model.Z, color="#ff7f0e", alpha=0.35)
        outline(ax, model.Z, color="#ff7f0e", lw=1.2, label=f"Z ({model.Z.num_vertices} vertices)")
        verdict = "all certificates hold" if model.all_certificates_hold else "A CERTIFICATE FAILS"
        ax.set_title(f"{model.key}: {len(model.certificates)} set certificates, {verdict}", fontsize=10)
        ax.set_xlabel("x1")
        ax.set_ylabel("x2")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def draw_trajectories(sets, runs, x0, path):
    fig, ax = plt.subplots(figsize=(9, 4.8), constrained_layout=True)
    outline(ax, sets.design.problem.X, color="black", lw=1.5, label="X")
    for model, ls in zip(sets, ("--", ":")):
        if model.fits:
            outline(ax, model.K_H, color="#555555", lw=1, ls=ls, label=f"K_H {model.key}")
    tube = runs.get("RMPC-L1")
    Z = sets.rmpc_l1.Z if sets.rmpc_l1.fits else None
    if tube is not None and tube.available and Z is not None:
        for c in tube.x0_star:
            if not np.isnan(c).any():
                v = Z.vertices + c
                v = np.vstack([v, v[:1]])
                ax.plot(v[:, 0], v[:, 1], color=COLOURS["RMPC-L1"], alpha=0.35, lw=0.8)
    for name, r in runs.items():
        if not r.available:
            continue
        label = f"{name} ({'feasible' if r.feasible else 'infeasible'})"
        ax.plot(r.x[:, 0], r.x[:, 1], "-o", ms=2.5, lw=1.2, color=COLOURS[name], label=label)
    ax.plot([x0[0]], [x0[1]], "k*", ms=12, label="x0")
    ax.set_xlabel("x1")
    ax.set_ylabel("x2")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_title("closed-loop runs from x0; thin outlines: RMPC-L1's tube x̄0*(k) ⊕ Z", fontsize=10)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def draw_inputs(problem_dict, runs, path):
    U = problem_dict["constraints"]["U"]
    V = problem_dict["constraints"]["V"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, constrained_layout=True)
    for ax, key, bound, title in ((axes[0], "u", U, "plant input u(k)"), (axes[1], "v", V, "outer signal v(k)")):
        for name, r in runs.items():
            if r.available and len(r.u):
                ax.step(np.arange(len(r.u)), getattr(r, key), where="post", marker=".", color=COLOURS[name], label=name)
        for b in (bound["lo"], bound["hi"]):
            ax.axhline(float(b), color="black", lw=0.8, ls="--")
        ax.set_title(title + (" and U" if key == "u" else " and V"), fontsize=10)
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("k")
    axes[0].legend(fontsize=7, ncol=4)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=REFERENCE, help="problem file (default: examples/reference.yaml)")
    ap.add_argument("--out", default="out/python_figures", help="directory for the PNG files")
    args = ap.parse_args(argv)

    problem = tubecert.load(args.problem)
    if problem.n != 2:
        print(f"{args.problem}: this example draws planar problems (n = 2), not n = {problem.n}", file=sys.stderr)
        return 2
    design = tubecert.design(problem)
    sets = tubecert.tube_sets(design)
    x0 = start_point(problem)
    runs = tubecert.simulate(sets, "all", x0=x0)

    os.makedirs(args.out, exist_ok=True)
    paths = [os.path.join(args.out, name) for name in ("sets.png", "trajectories.png", "inputs.png")]
    draw_sets(sets, paths[0])
    draw_trajectories(sets, runs, x0, paths[1])
    draw_inputs(problem.to_dict(), runs, paths[2])

    ok = sets.all_certificates_hold
    print(f"{problem.name}: x0 = {list(map(float, x0))}, tubecert {tubecert.__version__}")
    print(f"{'controller':<9} {'feasible':>8} {'final |x(N)|':>12} {'cost':>9}  certificates")
    for name, r in runs.items():
        if not r.available:
            print(f"{name:<9} does not run: {r.unavailable_reason}")
            continue
        certs = "-" if not r.certificates else (
            f"{len(r.certificates)} hold" if r.all_certificates_hold else
            "FAIL: " + ", ".join(c.name for c in r.certificates if not c.holds))
        fe = "-" if r.final_error is None else f"{r.final_error:.4g}"
        print(f"{name:<9} {'yes' if r.feasible else 'no':>8} {fe:>12} {r.cost:>9.4g}  {certs}")
        ok = ok and r.all_certificates_hold
    for p in paths:
        if not os.path.isfile(p) or os.path.getsize(p) == 0:
            print(f"{p}: not written", file=sys.stderr)
            return 1
        print(f"wrote {p}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
