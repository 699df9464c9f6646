"""The module's numbers equal the CLI's, bit for bit (same seed), on the paper examples.

Reference: the JSON of `target/release/kinrel` for the same study, pose, methods and options;
tolerance: none (float equality after JSON round trip, which is exact for f64), wall-clock
times excepted."""

import csv
import io

import numpy as np
import pytest

import kinrel
from conftest import FUZZY, POINT_A, SOFM, cli, cli_json, without_timings

Q_A = ",".join(str(v) for v in POINT_A)


def test_analyze_sofm_point_a_equals_cli():
    study = kinrel.Study.load(str(SOFM.relative_to(SOFM.parents[1])))
    r = study.analyze(q=POINT_A, methods=["mcs", "fosm", "form", "sofm"], samples=20000, seed=7)
    ref = cli_json("analyze", "examples/sofm-6dof-normal.toml", "--q", Q_A, "--method", "mcs,fosm,form,sofm",
                   "--samples", "20000", "--seed", "7")
    assert without_timings(r.to_dict()) == without_timings(ref)
    # and the attributes read the same document
    assert r.method("mcs").pf == ref["results"][0]["pf"]
    assert r.method("form").beta == ref["results"][2]["beta"]
    assert len(r.method("form").design_points) == len(ref["results"][2]["design_points"])


def test_analyze_fuzzy_3r_position_equals_cli():
    study = kinrel.Study.load("examples/fuzzy-3r.toml")
    r = study.analyze(position=[0.2, 0, 0], methods="fuzzy,mcs", samples=5000, seed=3, e_max=0.004)
    ref = cli_json("analyze", "examples/fuzzy-3r.toml", "--position", "0.2,0,0", "--method", "fuzzy,mcs",
                   "--samples", "5000", "--seed", "3", "--e-max", "0.004")
    assert without_timings(r.to_dict()) == without_timings(ref)
    assert r.method("fuzzy").alpha_f == ref["results"][0]["alpha_f"]


def test_path_equals_cli():
    study = kinrel.Study.load("examples/sofm-6dof-normal.toml")
    r = study.path(methods=["mcs", "fosm"], samples=2000, seed=11)
    ref = cli_json("path", "examples/sofm-6dof-normal.toml", "--method", "mcs,fosm", "--samples", "2000",
                   "--seed", "11")
    assert without_timings(r.to_dict()) == without_timings(ref)
    pf = r.pf("mcs")
    assert pf.shape == (10,)
    assert list(pf) == [p["results"][0]["pf"] for p in ref["points"]]


def test_map_equals_cli_csv(tmp_path):
    study = kinrel.Study.load("examples/fuzzy-3r.toml")
    m = study.map(["error", "dexterity"], "xz", [-0.27, 0.27], 0.03)
    out = tmp_path / "map.csv"
    r = cli("map", "examples/fuzzy-3r.toml", "--metric", "error,dexterity", "--plane", "xz",
            "--range", "-0.27,0.27", "--step", "0.03", "--csv", str(out))
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(io.StringIO(out.read_text())))
    assert rows[0] == ["x", "z", "e_t", "e_r", "dexterity"]
    ref = [[float(v) for v in row] for row in rows[1:]]
    assert m.to_rows() == ref
    # the grid: 19 × 19 nodes, NaN exactly at the unreachable ones
    assert m.values["e_t"].shape == (len(m.axes["z"]), len(m.axes["x"])) == (19, 19)
    assert int(np.sum(~np.isnan(m.values["e_t"]))) == len(ref) == m.reachable


def test_fk_and_ik_equal_cli():
    robot = kinrel.Study.load("examples/sofm-6dof-normal.toml").robot
    ref = cli_json("fk", "examples/sofm-6dof-normal.toml", "--q", Q_A)
    t = robot.fk(POINT_A)
    assert list(t[:3, 3]) == ref["position"]
    assert [list(r) for r in t[:3, :3]] == ref["rotation"]
    assert list(t[3]) == [0, 0, 0, 1]
    ik_ref = cli_json("ik", "examples/fuzzy-3r.toml", "--position", "0.2,0,0")
    sols = kinrel.Study.load("examples/fuzzy-3r.toml").robot.ik([0.2, 0, 0])
    assert [s["q"] for s in sols] == [s["q"] for s in ik_ref["solutions"]]
    assert [s["residual"] for s in sols] == [s["residual"] for s in ik_ref["solutions"]]


def test_run_writes_what_kinrel_run_writes(tmp_path):
    # Reference: `kinrel run` on the same study; results.json equal but for wall-clock times,
    # the same files written.
    import json

    text = SOFM.read_text()
    text = text[: text.index("# The 10-point path")].replace("samples = 100000", "samples = 3000")
    f = tmp_path / "small.toml"
    f.write_text(text)
    study = kinrel.Study.load(str(f))
    out = study.run(tmp_path / "py")
    assert str(out) == str(tmp_path / "py")
    r = cli("run", str(f), "-o", str(tmp_path / "cli"))
    assert r.returncode == 0, r.stderr
    got = json.loads((tmp_path / "py" / "results.json").read_text())
    want = json.loads((tmp_path / "cli" / "results.json").read_text())
    assert without_timings(got) == without_timings(want)
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())
    # a folder kinrel did not make is refused, with the CLI's message
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    with pytest.raises(kinrel.KinrelError, match="was not made by kinrel"):
        study.run(other)
    with pytest.raises(kinrel.InputError, match="load the study with Study.load"):
        kinrel.Study.from_toml(text).run(tmp_path / "x")


def test_closed_chain_analyze_and_error_model_equal_cli():
    # A closed chain (the Delta of examples/delta.toml, loop-closure model) through the module: the
    # analysis equals the CLI's JSON, and the exact error model's samples equal `kinrel error --exact`.
    study = kinrel.Study.load("examples/delta.toml")
    r = study.analyze(position=[100, 50, -900], methods=["mcs", "fosm"], samples=3000, seed=5)
    ref = cli_json("analyze", "examples/delta.toml", "--position", "100,50,-900", "--method", "mcs,fosm",
                   "--samples", "3000", "--seed", "5")
    assert without_timings(r.to_dict()) == without_timings(ref)
    model = study.error_model(position=[100, 50, -900], exact=True)
    err = cli_json("error", "examples/delta.toml", "--position", "100,50,-900", "--exact")
    assert list(model.evaluate(model.nominal.reshape(1, -1))[0]) == err["dp"]


def test_closed_chain_at_a_platform_orientation_equals_cli():
    # The Stewart platform (examples/stewart.toml commands the whole pose) tilted by
    # orientation=[roll, pitch, yaw]: the module's analysis and exact error model equal the CLI's
    # `--orientation`; the study's "tilted" analysis lists its orientation in file units.
    study = kinrel.Study.load("examples/stewart.toml")
    r = study.analyze(position=[80, -40, 760], orientation=[4, -3, 6], methods=["mcs", "fosm"], samples=2000, seed=3)
    ref = cli_json("analyze", "examples/stewart.toml", "--position", "80,-40,760", "--orientation", "4,-3,6",
                   "--method", "mcs,fosm", "--samples", "2000", "--seed", "3")
    assert without_timings(r.to_dict()) == without_timings(ref)
    model = study.error_model(position=[80, -40, 760], orientation=[4, -3, 6], exact=True)
    err = cli_json("error", "examples/stewart.toml", "--position", "80,-40,760", "--orientation", "4,-3,6", "--exact")
    assert list(model.evaluate(model.nominal.reshape(1, -1))[0]) == err["dp"]
    tilted = dict(study.analyses)["tilted"]
    assert tilted["orientation"] == [4, -3, 6] or max(abs(a - b) for a, b in zip(tilted["orientation"], [4, -3, 6])) < 1e-12


def test_mimic_joints_equal_cli():
    # Reference: the CLI's fk of examples/mimic-arm.toml (URDF <mimic> joints: forearm follows
    # the elbow, slide the shoulder), bit for bit; a q has one value per independent joint.
    robot = kinrel.Study.load("examples/mimic-arm.toml").robot
    assert robot.dof == 3 and len(robot.joint_names) == 5
    ref = cli_json("fk", "examples/mimic-arm.toml", "--q", "20,30,-40")
    t = robot.fk([20, 30, -40])
    assert list(t[:3, 3]) == ref["position"]
    assert robot.jacobian([20, 30, -40]).shape == (6, 3)
    with pytest.raises(ValueError):
        robot.fk([20, 30, -40, 0, 0])
