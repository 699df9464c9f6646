"""Benchmark: ErrorModel.evaluate on 1e6 samples of the SOFM paper's 6-DOF arm at point A
against the CLI's Monte Carlo of 1e6 samples at the same pose (exact model, both).

    python crates/kinrel-py/bench/evaluate.py [--repeat 15] [--kinrel target/release/kinrel]

Prints the minimum and median wall-clock times and their ratio (evaluate / CLI MCS); docs/performance.md
records it. The samples are drawn beforehand with the module's marginals (not timed), so the
timed call is the batched model alone: no per-sample Python work.
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import time

import numpy as np

import kinrel

ROOT = pathlib.Path(__file__).resolve().parents[3]
STUDY = ROOT / "examples" / "sofm-6dof-normal.toml"
Q_A = [15.94, -87.43, -2.62, 0, 90.06, 61.68]
N = 1_000_000


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--kinrel", default=str(ROOT / "target" / "release" / "kinrel"))
    a = ap.parse_args()

    model = kinrel.Study.load(str(STUDY)).error_model(q=Q_A, exact=True)
    X = np.column_stack([d.sample(N, seed=1, stream=k) for k, d in enumerate(model.distributions())])
    model.evaluate(X[:1000])  # warm up the thread pool
    cmd = [a.kinrel, "analyze", str(STUDY), "--q", ",".join(map(str, Q_A)), "--method", "mcs",
           "--samples", str(N), "--seed", "1", "--json", "--quiet"]
    # Interleaved, so that a load from other processes weighs on both alike; the minimum is the
    # least disturbed run of each.
    t_eval, t_cli, t_mcs = [], [], []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        dp = model.evaluate(X)
        t_eval.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True, check=True)
        t_cli.append(time.perf_counter() - t0)
        t_mcs.append(json.loads(out.stdout)["results"][0]["seconds"])
    e_t = np.linalg.norm(dp[:, 3:], axis=1)
    pf_cli = json.loads(out.stdout)["results"][0]["pf"]

    for name, f in (("min", min), ("median", statistics.median)):
        me, mc, mm = f(t_eval), f(t_cli), f(t_mcs)
        print(f"{name} of {a.repeat}: evaluate {me:.3f} s; CLI MCS {mc:.3f} s wall clock with the process "
              f"({mm:.3f} s inside the method); ratio {me / mc:.2f} (wall clock), {me / mm:.2f} (method only)")
    print(f"Pf from evaluate's samples: {np.mean(e_t > 2.8):.5f}; CLI MCS Pf: {pf_cli:.5f}")


if __name__ == "__main__":
    main()
