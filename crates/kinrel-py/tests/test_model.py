"""The error model as a function: `evaluate` against `kinrel error --exact`, the linear map
against the linear model, the marginals against closed forms."""

import math
import re
import threading
import time

import numpy as np
import pytest

import kinrel
from conftest import POINT_A, SOFM, ROOT, cli_json

Q_A = ",".join(str(v) for v in POINT_A)


def shifted_study(text: str, names, x) -> str:
    """The SOFM study with every input's mean moved to x (file units): `kinrel error` evaluates
    the model at the nominal (mean) inputs, so its dp is the model at x."""
    joint = {f"joint {k} error": k for k in range(1, 7)}
    lines = []
    for line in text.splitlines():
        if line.startswith("all = { normal"):
            for n, v in zip(names, x):
                if n in joint:
                    lines.append(f"joint.{joint[n]} = {{ normal = {{ mean = {v!r}, std = 0.5 }} }}")
            continue
        m = re.match(r"^(a1|a2|a3|d1|d4|d6) = \{ normal = \{ mean = 0, std = ([0-9.]+) \} \}", line)
        if m:
            v = x[names.index(f"link {m.group(1)}")]
            line = f"{m.group(1)} = {{ normal = {{ mean = {v!r}, std = {m.group(2)} }} }}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def test_evaluate_equals_cli_error_exact_per_sample(tmp_path):
    # Reference: `kinrel error --exact --json` of a study whose nominal inputs are each sample.
    # Tolerance: none (the same exact model, the same unit conversions).
    study = kinrel.Study.load("examples/sofm-6dof-normal.toml")
    model = study.error_model(q=POINT_A, exact=True)
    names = model.input_names
    rng = np.random.default_rng(5)
    stds = np.array([0.5] * 6 + [0.33, 0.04, 0.32, 0.07, 0.31, 0.07])
    X = rng.normal(0.0, 1.0, (4, len(names))) * stds * 2.0
    X = np.round(X, 6)  # short decimals, written to TOML exactly
    dp = model.evaluate(X)
    assert dp.shape == (4, 6) and dp.dtype == np.float64
    text = SOFM.read_text()
    for i, x in enumerate(X):
        f = tmp_path / f"s{i}.toml"
        f.write_text(shifted_study(text, names, list(map(float, x))))
        ref = cli_json("error", str(f), "--q", Q_A, "--exact")
        # the study's nominal inputs are the sample (degrees round-trip through radians)
        assert np.allclose([r["nominal"] for r in ref["inputs"]], x, rtol=1e-14, atol=0)
        assert list(dp[i]) == ref["dp"], i
        assert model.pose_error(x).tolist() == ref["dp"]
    # the nominal row is kinrel error at the study's own nominal inputs
    ref0 = cli_json("error", "examples/sofm-6dof-normal.toml", "--q", Q_A, "--exact")
    assert list(model.evaluate(model.nominal.reshape(1, -1))[0]) == ref0["dp"]


def test_linear_model_is_its_linear_map():
    # Reference: the linear model is affine in joint errors and link deviations (fuzzy paper
    # Eqs. 6-9): f(x) = f(0) + L x. Tolerance 1e-12 relative (rounding of the sum).
    study = kinrel.Study.load("examples/sofm-6dof-normal.toml")
    lin = study.error_model(q=POINT_A, exact=False)
    L = lin.linear_map()
    assert L.shape == (6, 12)
    X = np.random.default_rng(1).normal(size=(50, 12)) * 0.3
    got = lin.evaluate(X)
    want = lin.evaluate(np.zeros((1, 12))) + X @ L.T
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    # and the exact model's derivative at the nominal inputs is the same map (first order):
    # central differences of exact evaluate with steps 1e-4 agree to 1e-6 relative
    ex = study.error_model(q=POINT_A, exact=True)
    h = 1e-4
    E = np.eye(12) * h
    fd = ((ex.evaluate(E) - ex.evaluate(-E)) / (2 * h)).T
    assert np.allclose(fd, L, rtol=1e-6, atol=1e-6 * np.abs(L).max())
    assert np.allclose(ex.linear_map(), L, rtol=1e-9, atol=1e-12 * np.abs(L).max())


def test_distributions_are_the_study_marginals():
    # Reference: closed forms of the normal (Φ⁻¹(0.975) = 1.959963984540054) and the sample
    # moments of 200 000 draws (std error of the mean σ/447; tolerance 5 standard errors).
    model = kinrel.Study.load("examples/sofm-6dof-normal.toml").error_model(q=POINT_A)
    ds = model.distributions()
    assert [d.name for d in ds] == model.input_names
    j1 = ds[0]
    assert j1.family == "normal" and math.isclose(j1.std, 0.5, rel_tol=1e-14) and j1.mean == 0
    assert math.isclose(j1.ppf(0.975), 1.959963984540054 * 0.5, rel_tol=1e-12)
    assert math.isclose(j1.cdf(0.5), 0.8413447460685429, rel_tol=1e-12)
    assert math.isclose(j1.pdf(0.0), 1 / (0.5 * math.sqrt(2 * math.pi)), rel_tol=1e-12)
    p = np.array([0.1, 0.5, 0.9])
    assert np.allclose(j1.cdf(j1.ppf(p)), p, rtol=1e-12)
    s = ds[8].sample(200_000, seed=4)  # link a2, std 0.32 mm
    assert abs(s.mean()) < 5 * 0.32 / math.sqrt(len(s))
    assert abs(s.std() - 0.32) < 5 * 0.32 / math.sqrt(2 * len(s))
    assert np.array_equal(s, ds[8].sample(200_000, seed=4))


def progress_gap(call):
    """Runs `call` in a thread while the main thread ticks a loop; returns the longest stretch
    of the call without a tick, as a fraction of the call's duration, and the duration."""
    span = []

    def work():
        t0 = time.perf_counter()
        call()
        span.extend([t0, time.perf_counter()])

    ticks = []
    t = threading.Thread(target=work)
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
    t.join()
    t0, t1 = span
    inside = [t0] + [x for x in ticks if t0 < x < t1] + [t1]
    return max(b - a for a, b in zip(inside, inside[1:])) / (t1 - t0), t1 - t0


def test_evaluate_releases_the_gil():
    # A threaded caller makes progress while evaluate runs. With the GIL held through the call
    # the main thread could run only before the call takes it (one switch interval, 5 ms):
    # the longest stretch without a tick would be nearly the whole call (checked below on a
    # call that holds it, sorting a list). Released, the main thread ticks all along.
    model = kinrel.Study.load("examples/sofm-6dof-normal.toml").error_model(q=POINT_A)
    X = np.zeros((2_000_000, 12))
    gap, duration = progress_gap(lambda: model.evaluate(X))
    assert gap < 0.5, (gap, duration)
    values = np.random.default_rng(0).random(1_000_000).tolist()
    held, d = progress_gap(lambda: sorted(values))
    assert held > 0.5, (held, d)


def test_a_study_without_inputs_has_the_zero_model():
    # Reference: with no uncertain input the perturbed pose is the nominal one: δp = 0 (to
    # rounding, 1e-12 m and deg).
    study = kinrel.Study.load("examples/ur5-urdf.toml")
    model = study.error_model(q=[10, -60, 45, -30, 80, 20])
    assert model.dim == 0 and model.input_names == []
    dp = model.evaluate(np.zeros((3, 0)))
    assert dp.shape == (3, 6) and np.abs(dp).max() < 1e-12
