"""The SOFM paper's 6-DOF arm at point A: Pf by Monte Carlo, FOSM, FORM and SOFM (the numbers of
`kinrel analyze examples/sofm-6dof-normal.toml --q 15.94,-87.43,-2.62,0,90.06,61.68`)."""
import pathlib

import kinrel

study = kinrel.Study.load(pathlib.Path(__file__).parents[1] / "sofm-6dof-normal.toml")
r = study.analyze(q=[15.94, -87.43, -2.62, 0, 90.06, 61.68], methods=["mcs", "fosm", "form", "sofm"], seed=1)
for m in r.results:
    print(f"{m.method:5} Pf = {m.pf:.4f}" + (f"  beta = {m.beta:.3f}" if m.beta is not None else ""))
