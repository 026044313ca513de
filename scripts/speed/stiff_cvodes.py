#!/usr/bin/env python3
"""The stiff test set in CasADi + CVODES, run as ae's `examples/stiff_set.rs` ran it.

Reads the JSON array that `stiff_set` writes (one object per problem and tolerance:
"problem", "rtol", "atol", "t_end", "initial", "reference", ...), integrates the same
problem from the same initial state to the same t_end by CVODES (BDF, Newton, direct
sparse solve by CSparse, the Jacobian by CasADi's AD) at the same rtol and atol, and
writes the same keys plus "tool", "casadi_version" and CVODES's derivative and Jacobian wall
times ("rhs_wall_s", "jacobian_wall_s"). The error of both tools is
`error()` below, on "final" and "reference".

The equations are those of the Bari test set (Mazzia & Magherini 2008, problems ROBER,
VDPOL, HIRES, POLLU, OREGO) and Hairer & Wanner II:
- "vdp1000" is Van der Pol with mu = 1000, y1' = y2, y2' = mu (1 - y1^2) y2 - y1, unless
  t_end is 2: then the test set's scaled VDPOL, y2' = ((1 - y1^2) y2 - y1) / eps with
  eps = 1 / mu^2 = 1e-6.

    stiff_cvodes.py --ae out/speed/ae_stiff.json --json out/speed/casadi_stiff.json
"""

import argparse
import json
import os
import statistics
import sys
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import casadi as ca  # noqa: E402

from b1_casadi import cvodes_options, stats_keys  # noqa: E402  (this script's folder)


def error(final, reference, rtol, atol):
    """The error of a run: max_i |y_i - ref_i| / (|ref_i| + atol / rtol).

    One function for both tools (compare.py uses it too), so that the formula is
    changed in one place if ae's README-stiff.md settles on another."""
    floor = atol / rtol
    return max(abs(y - r) / (abs(r) + floor) for y, r in zip(final, reference))


def robertson(y, t_end):
    y1, y2, y3 = y[0], y[1], y[2]
    return ca.vertcat(
        -0.04 * y1 + 1e4 * y2 * y3,
        0.04 * y1 - 1e4 * y2 * y3 - 3e7 * y2**2,
        3e7 * y2**2,
    )


def van_der_pol(y, t_end):
    mu = 1000.0
    y1, y2 = y[0], y[1]
    if t_end == 2.0:  # the test set's VDPOL, time scaled by mu
        return ca.vertcat(y2, ((1 - y1**2) * y2 - y1) * mu**2)
    return ca.vertcat(y2, mu * (1 - y1**2) * y2 - y1)


def hires(y, t_end):
    return ca.vertcat(
        -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007,
        1.71 * y[0] - 8.75 * y[1],
        -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4],
        8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3],
        -1.745 * y[4] + 0.43 * (y[5] + y[6]),
        -280 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6],
        280 * y[5] * y[7] - 1.81 * y[6],
        -(280 * y[5] * y[7] - 1.81 * y[6]),
    )


POLLUTION_K = [0.35, 26.6, 1.23e4, 8.6e-4, 8.2e-4, 1.5e4, 1.3e-4, 2.4e4, 1.65e4, 9e3, 2.2e-2, 1.2e4,
               1.88, 1.63e4, 4.8e6, 3.5e-4, 1.75e-2, 1e8, 4.44e11, 1.24e3, 2.1, 5.78, 4.74e-2,
               1.78e3, 3.12]


def pollution(y, t_end):
    k = POLLUTION_K
    # The 25 reaction rates, r[j] for the test set's r(j + 1); y[i] is its y(i + 1).
    r = [
        k[0] * y[0], k[1] * y[1] * y[3], k[2] * y[4] * y[1], k[3] * y[6], k[4] * y[6],
        k[5] * y[6] * y[5], k[6] * y[8], k[7] * y[8] * y[5], k[8] * y[10] * y[1],
        k[9] * y[10] * y[0], k[10] * y[12], k[11] * y[9] * y[1], k[12] * y[13],
        k[13] * y[0] * y[5], k[14] * y[2], k[15] * y[3], k[16] * y[3], k[17] * y[15],
        k[18] * y[15], k[19] * y[16] * y[5], k[20] * y[18], k[21] * y[18],
        k[22] * y[0] * y[3], k[23] * y[18] * y[0], k[24] * y[19],
    ]

    def rate(*terms):  # sum of r(j) for j in terms; negative j subtracts r(|j|)
        return sum(r[abs(j) - 1] * (1 if j > 0 else -1) for j in terms)

    return ca.vertcat(
        rate(-1, -10, -14, -23, -24, 2, 3, 9, 11, 12, 22, 25),
        rate(-2, -3, -9, -12, 1, 21),
        rate(-15, 1, 17, 19, 22),
        rate(-2, -16, -17, -23, 15),
        rate(-3, 4, 4, 6, 7, 13, 20),
        rate(-6, -8, -14, -20, 3, 18, 18),
        rate(-4, -5, -6, 13),
        rate(4, 5, 6, 7),
        rate(-7, -8),
        rate(-12, 7, 9),
        rate(-9, -10, 8, 11),
        rate(9),
        rate(-11, 10),
        rate(-13, 12),
        rate(14),
        rate(-18, -19, 16),
        rate(-20),
        rate(20),
        rate(-21, -22, -24, 23, 25),
        rate(-25, 24),
    )


def oregonator(y, t_end):
    return ca.vertcat(
        77.27 * (y[1] + y[0] * (1 - 8.375e-6 * y[0] - y[1])),
        (y[2] - (1 + y[0]) * y[1]) / 77.27,
        0.161 * (y[0] - y[2]),
    )


PROBLEMS = {
    "robertson": robertson,
    "vdp1000": van_der_pol,
    "hires": hires,
    "pollution": pollution,
    "oregonator": oregonator,
}


def run_one(entry, runs):
    name, t_end = entry["problem"], float(entry["t_end"])
    rtol, atol = float(entry["rtol"]), float(entry["atol"])
    initial = [float(v) for v in entry["initial"]]
    y = ca.SX.sym("y", len(initial))
    started = time.perf_counter()
    integrator = ca.integrator("F", "cvodes", {"x": y, "ode": PROBLEMS[name](y, t_end)}, 0.0, [t_end],
                               cvodes_options(rtol, atol))
    build_s = time.perf_counter() - started
    walls = []
    for _ in range(max(runs, 1)):
        started = time.perf_counter()
        result = integrator(x0=ca.DM(initial))
        walls.append(time.perf_counter() - started)
    stats = integrator.stats()
    final = result["xf"].full().ravel().tolist()
    reference = [float(v) for v in entry["reference"]]
    return {
        "tool": "casadi-cvodes",
        "casadi_version": ca.__version__,
        "problem": name,
        "rtol": rtol,
        "atol": atol,
        "t_end": t_end,
        **stats_keys(stats),
        "wall_s": statistics.median(walls),
        "wall_runs_s": walls,
        "build_s": build_s,
        "error": error(final, reference, rtol, atol),
        "final": final,
        "initial": initial,
        "reference": reference,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ae", required=True, help="the JSON that ae's stiff_set wrote")
    parser.add_argument("--json", required=True, help="write CVODES's runs here")
    parser.add_argument("--runs", type=int, default=3, help="timed runs (the median is reported)")
    args = parser.parse_args()
    with open(args.ae) as f:
        entries = json.load(f)
    unknown = sorted({e["problem"] for e in entries} - PROBLEMS.keys())
    if unknown:
        raise SystemExit(f"stiff_cvodes.py: no equations for {unknown}")
    runs = []
    for entry in entries:
        run = run_one(entry, args.runs)
        print(f"{run['problem']:>11} rtol {run['rtol']:.1e} atol {run['atol']:.1e}: {run['steps']} steps, "
              f"{run['newton_iterations']} Newton, {run['lu_factorizations']} LUs, "
              f"{run['wall_s'] * 1e3:.2f} ms, error {run['error']:.2e}", file=sys.stderr, flush=True)
        runs.append(run)
    os.makedirs(os.path.dirname(args.json) or ".", exist_ok=True)
    with open(args.json, "w") as f:
        json.dump(runs, f, indent=1)


if __name__ == "__main__":
    main()
