#!/usr/bin/env python3
"""A controller run outside tubecert, logged for `tubecert check-run` (docs/check-run.md).

The reference example's plant (examples/reference.yaml, docs/method.md (M1)),

    x(k+1) = A x(k) + b (u(k) + theta' x(k) + xi),

with its true theta and xi, under a saturated LQR that this script computes itself with
NumPy: K from the discrete Riccati equation for (A, b, Q, R), u(k) = sat(-K x(k)) with the
saturation at the plant-input bound |u| <= 5. Nothing here comes from tubecert; the script
writes the run as a CSV run log (k, x1, x2, u, v; v = u since k_m = 0), which check-run then
certifies against the tube of model rmpc:

    python3 examples/saturated_lqr.py --out run.csv
    build/tubecert check-run examples/reference.yaml run.csv
"""
import argparse
import sys

import numpy as np

# The reference example (examples/reference.yaml): plant, true parameters, input bound.
A = np.array([[1.0, 0.5], [-0.5, -0.2]])
b = np.array([0.5, 0.5])
THETA = np.array([-0.0425, -0.0425])
XI = -0.175
U_MAX = 5.0


def lqr_gain(A, b, Q, R, iterations=10000, tol=1e-14):
    """K with u = -K x, from the discrete algebraic Riccati equation by fixed-point iteration."""
    P = Q.copy()
    B = b.reshape(-1, 1)
    for _ in range(iterations):
        G = R + (B.T @ P @ B).item()
        P_next = A.T @ P @ A - (A.T @ P @ B) @ (B.T @ P @ A) / G + Q
        if np.max(np.abs(P_next - P)) < tol:
            P = P_next
            break
        P = P_next
    return ((B.T @ P @ A) / (R + (B.T @ P @ B).item())).ravel()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="the CSV run log to write")
    ap.add_argument("--x0", default="-3,-1", help="initial state (default: the reference's trajectory_x0)")
    ap.add_argument("--steps", type=int, default=15, help="number of steps (default 15, the reference's N)")
    ap.add_argument("--r", type=float, default=1.0, help="the LQR's input weight R (default 1)")
    args = ap.parse_args()

    x = np.array([float(s) for s in args.x0.split(",")])
    if x.shape != (2,):
        sys.exit("--x0: two numbers, e.g. -3,-1")
    K = lqr_gain(A, b, np.diag([1.0, 0.1]), args.r)

    with open(args.out, "w") as f:
        f.write("# saturated LQR (examples/saturated_lqr.py): u = sat(-K x), K = [%r, %r], R = %r\n"
                % (float(K[0]), float(K[1]), args.r))
        f.write("# model: rmpc\n")
        f.write("k,x1,x2,u,v\n")
        for k in range(args.steps):
            u = float(np.clip(-K @ x, -U_MAX, U_MAX))
            # repr() prints the shortest text that reads back as the same double.
            f.write("%d,%r,%r,%r,%r\n" % (k, float(x[0]), float(x[1]), u, u))
            x = A @ x + b * (u + THETA @ x + XI)  # (M1)
        f.write("%d,%r,%r,,\n" % (args.steps, float(x[0]), float(x[1])))  # the final state: no input


if __name__ == "__main__":
    main()
