"""Bad input raises a clear Python exception with the library's message, never a crash."""

import numpy as np
import pytest

import kinrel
from conftest import POINT_A, cli


@pytest.fixture(scope="module")
def model():
    return kinrel.Study.load("examples/sofm-6dof-normal.toml").error_model(q=POINT_A)


def test_malformed_study_raises_study_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nname = 'x'\nlength_unit = 'mm'\nangle_unit = 'deg'\ndh = 'standard'\njoints = []\n")
    with pytest.raises(kinrel.StudyError) as e:
        kinrel.Study.load(str(bad))
    assert isinstance(e.value, ValueError)
    r = cli("fk", str(bad), "--q", "0")
    assert r.returncode == 1
    assert r.stderr.strip() == f"error: {e.value}"
    with pytest.raises(kinrel.StudyError, match="unknown field `jionts`"):
        kinrel.Study.from_toml("[robot]\njionts = []\n")
    with pytest.raises(kinrel.StudyError, match="not valid TOML|TOML parse error"):
        kinrel.Study.from_toml("[robot\n")
    with pytest.raises(kinrel.FileError):
        kinrel.Study.load(str(tmp_path / "missing.toml"))


def test_wrong_shape_dtype_nan(model):
    with pytest.raises(kinrel.InputError, match=r"shape \(n, 12\)"):
        model.evaluate(np.zeros((5, 11)))
    with pytest.raises(kinrel.InputError, match=r"reshape\(1, -1\)"):
        model.evaluate(np.zeros(12))
    with pytest.raises(TypeError, match="float64"):
        model.evaluate(np.zeros((5, 12), dtype=np.int64))
    with pytest.raises(TypeError, match="float64"):
        model.evaluate(np.zeros((5, 12), dtype=np.float32))
    X = np.zeros((5, 12))
    X[3, 8] = np.nan
    with pytest.raises(kinrel.InputError, match=r"X\[3, 8\] \(input `link a2`\) is NaN"):
        model.evaluate(X)
    X[3, 8] = np.inf
    with pytest.raises(kinrel.InputError, match=r"X\[3, 8\]"):
        model.evaluate(X)
    with pytest.raises(TypeError):
        model.evaluate("not an array")
    # a non-contiguous view and a list of lists are accepted and give the same numbers
    Y = np.random.default_rng(0).normal(size=(6, 24))[:, ::2] * 0.1
    assert np.array_equal(model.evaluate(Y), model.evaluate(np.ascontiguousarray(Y)))
    assert np.array_equal(model.evaluate(Y.tolist()), model.evaluate(np.ascontiguousarray(Y)))
    assert model.evaluate(np.zeros((0, 12))).shape == (0, 6)


def test_bad_arguments():
    study = kinrel.Study.load("examples/sofm-6dof-normal.toml")
    with pytest.raises(kinrel.InputError, match="expected 6 joint values, found 2"):
        study.analyze(q=[0, 0], methods=["fosm"])
    with pytest.raises(kinrel.InputError, match="give exactly one of position"):
        study.analyze(methods=["fosm"])
    with pytest.raises(ValueError, match="unknown method `mc`"):
        study.analyze(q=POINT_A, methods=["mc"])
    with pytest.raises(ValueError, match="e_max"):
        study.analyze(q=POINT_A, methods=["fosm"], e_max=-1.0)
    with pytest.raises(kinrel.UnreachableError, match="out of reach"):
        study.analyze(position=[5000, 0, 0], methods=["fosm"])
    with pytest.raises(kinrel.InputError, match="position must be 3 numbers"):
        study.error_model(position=[1, 2])
    with pytest.raises(kinrel.InputError, match="finite"):
        study.robot.fk([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(kinrel.InputError, match=r"shape \(n, 6\)"):
        study.robot.fk_many(np.zeros((3, 5)))
    with pytest.raises(kinrel.StudyError, match="unknown plane"):
        study.map("error", "xw", [0, 1], 0.5)
    with pytest.raises(kinrel.InputError, match="unknown DH convention"):
        kinrel.Robot.dh([(0.1, 0, 0)], convention="craig")
    with pytest.raises(kinrel.StudyError):
        kinrel.Robot.from_urdf("examples/ur5.urdf", "base_link", "no_such_link")
