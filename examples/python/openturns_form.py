"""kinrel's error model inside OpenTURNS: the SOFM paper's 6-DOF arm at point A wrapped as a
vectorised `openturns.PythonFunction`, its inputs as OpenTURNS marginals (the same
distributions kinrel samples), run through OpenTURNS' FORM and subset simulation and compared
with kinrel's own FORM and Monte Carlo.

    pip install ./crates/kinrel-py openturns
    python examples/python/openturns_form.py
"""
import pathlib

import numpy as np
import openturns as ot

import kinrel

STUDY = pathlib.Path(__file__).resolve().parents[1] / "sofm-6dof-normal.toml"
Q_A = [15.94, -87.43, -2.62, 0, 90.06, 61.68]  # degrees
E_MAX = 2.8  # mm, the study's [limit]

study = kinrel.Study.load(STUDY)
model = study.error_model(q=Q_A, exact=True)


def performance(X):
    """Z = e_max² − ‖δp_t‖² for a whole sample at once (one call into Rust, no loop)."""
    dp = model.evaluate(np.asarray(X, dtype=np.float64))
    return (E_MAX**2 - np.sum(dp[:, 3:] ** 2, axis=1)).reshape(-1, 1)


g = ot.PythonFunction(model.dim, 1, func_sample=performance)
g.setInputDescription(model.input_names)
families = {"normal": lambda d: ot.Normal(d.mean, d.std)}
marginals = [families[d.family](d) for d in model.distributions()]
X = ot.RandomVector(ot.JointDistribution(marginals))
event = ot.ThresholdEvent(ot.CompositeRandomVector(g, X), ot.Less(), 0.0)

# FORM: Z's gradient vanishes at the mean (the error is zero there), so start a little off it.
start = ot.Point(np.array([d.mean for d in model.distributions()]) + 0.01 * np.array([d.std for d in model.distributions()]))
solver = ot.AbdoRackwitz()
solver.setStartingPoint(start)
for tol in (solver.setMaximumAbsoluteError, solver.setMaximumRelativeError, solver.setMaximumResidualError,
            solver.setMaximumConstraintError):
    tol(1e-10)
solver.setMaximumIterationNumber(1000)
form = ot.FORM(solver, event)
form.run()
fr = form.getResult()

ot.RandomGenerator.SetSeed(1)
ss = ot.SubsetSampling(event)
ss.setMaximumOuterSampling(2000)
ss.run()
sr = ss.getResult()

ref = study.analyze(q=Q_A, methods=["mcs", "form"], samples=1_000_000, seed=1)
k_mcs, k_form = ref.method("mcs"), ref.method("form")
print(f"OpenTURNS FORM:             Pf = {fr.getEventProbability():.4f}, beta = {fr.getHasoferReliabilityIndex():.5f}")
betas = ", ".join(f"{d['beta']:.5f}" for d in k_form.design_points)
print(f"kinrel FORM:                Pf = {k_form.pf:.4f} (most likely point), design points at beta = {betas}, "
      f"series Pf = {k_form.pf_series:.4f}")
# The failure set ‖δp_t‖ > e_max is two-sided about the zero-error mean: FORM has two design
# points of nearly equal beta; a single-start FORM (OpenTURNS') finds one of them, kinrel's
# multi-start FORM both.
print(f"OpenTURNS subset sampling:  Pf = {sr.getProbabilityEstimate():.4f} "
      f"(cov {sr.getCoefficientOfVariation():.3f}, {sr.getOuterSampling() * sr.getBlockSize()} samples a level)")
print(f"kinrel Monte Carlo (1e6):   Pf = {k_mcs.pf:.4f} [{k_mcs.pf_ci95[0]:.4f}, {k_mcs.pf_ci95[1]:.4f}]")
