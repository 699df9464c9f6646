"""Robots in code: DH rows and URDF give the chains of the study files; the Jacobian is the
derivative of forward kinematics; inverse kinematics reaches its target."""

import numpy as np
import pytest

import kinrel
from conftest import POINT_A

SOFM_ROWS = [(40, 330, -90), (315, 0, 0), (70, 0, -90), (0, 310, 90), (0, 0, -90), (0, 70, 0)]


def test_dh_robot_equals_the_study_robot():
    # Reference: the study file's chain (same DH table, SOFM paper Table 1); tolerance none.
    robot = kinrel.Robot.dh(SOFM_ROWS, convention="standard", length_unit="mm", angle_unit="deg")
    study_robot = kinrel.Study.load("examples/sofm-6dof-normal.toml").robot
    assert robot.dof == 6 and robot.length_unit == "mm" and robot.angle_unit == "deg"
    assert np.array_equal(robot.fk(POINT_A), study_robot.fk(POINT_A))
    # the paper's point A = [350, 100, 645] mm (to the table's rounding, 0.06 mm)
    assert np.allclose(robot.fk(POINT_A)[:3, 3], [350, 100, 645], atol=0.06)
    rows = [{"a": a, "d": d, "alpha": al, "theta": 0.0, "kind": "revolute"} for a, d, al in SOFM_ROWS]
    assert np.array_equal(kinrel.Robot.dh(rows, length_unit="mm", angle_unit="deg").fk(POINT_A), robot.fk(POINT_A))


def test_urdf_robot_equals_the_dh_table():
    # Reference: examples/ur5-urdf.toml and examples/ur5.toml describe the same UR5 (their
    # comments); the module's URDF robot with the same base turn reaches the same poses.
    urdf = kinrel.Study.load("examples/ur5-urdf.toml").robot
    dh = kinrel.Study.load("examples/ur5.toml").robot
    q = [10, -60, 45, -30, 80, 20]
    assert np.allclose(urdf.fk(q), dh.fk(q) if dh.length_unit == "m" else dh.fk(q), atol=1e-9)
    r = kinrel.Robot.from_urdf("examples/ur5.urdf", "base_link", "tool0", angle_unit="deg")
    assert r.dof == 6
    turn = np.diag([-1.0, -1.0, 1.0, 1.0])  # the study's base rpy = [0, 0, 180]
    assert np.allclose(turn @ r.fk(q), urdf.fk(q), atol=1e-12)


def test_jacobian_is_the_derivative_of_fk():
    # Reference: central differences of fk (position; rotation from R(q+h) R(q-h)^T), step 1e-6
    # rad; tolerance 1e-6 relative to the largest entry.
    robot = kinrel.Robot.dh(SOFM_ROWS, length_unit="mm", angle_unit="rad")
    q = np.radians(POINT_A)
    J = robot.jacobian(q)
    assert J.shape == (6, 6)
    h = 1e-6
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        tp, tm = robot.fk(q + dq), robot.fk(q - dq)
        v = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        dR = tp[:3, :3] @ tm[:3, :3].T
        w = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / 2 / (2 * h)
        assert np.allclose(J[:, k], np.concatenate([w, v]), atol=1e-6 * np.abs(J).max())


def test_fk_many_and_ik():
    robot = kinrel.Study.load("examples/sofm-6dof-normal.toml").robot
    Q = np.array([POINT_A, [0, -90, 0, 0, 90, 0], [30, -60, 10, 20, 45, 5]], dtype=float)
    T = robot.fk_many(Q)
    assert T.shape == (3, 4, 4)
    for t, q in zip(T, Q):
        assert np.array_equal(t, robot.fk(q))
    target = robot.fk(POINT_A)
    sols = robot.ik(target[:3, 3], orientation=target[:3, :3])
    assert sols and all(s["converged"] for s in sols)
    for s in sols:
        # Reference: forward kinematics of each solution; tolerance 1e-6 mm, 1e-6 deg
        t = robot.fk(s["q"])
        assert np.linalg.norm(t[:3, 3] - target[:3, 3]) < 1e-6
        assert np.allclose(t[:3, :3], target[:3, :3], atol=1e-8)
    assert any(np.allclose(s["q"], POINT_A, atol=1e-6) for s in sols)


def test_prismatic_row_with_limits():
    # Reference: closed form of one prismatic DH row (standard: Rz(θ) Tz(d + q) Tx(a) Rx(α)):
    # the tool at z = d + q, x = a.
    r = kinrel.Robot.dh([{"a": 0.05, "d": 0.1, "alpha": 0, "kind": "prismatic", "limits": [0, 0.5]}])
    t = r.fk([0.2])
    assert np.allclose(t[:3, 3], [0.05, 0, 0.3], atol=1e-15)
    assert np.allclose(r.jacobian([0.2]), [[0], [0], [0], [0], [0], [1]], atol=1e-15)
    sols = r.ik([0.05, 0, 0.45])
    assert len(sols) == 1 and abs(sols[0]["q"][0] - 0.35) < 1e-9
    with pytest.raises(kinrel.UnreachableError):
        r.ik([0.05, 0, 0.7])  # q = 0.6 is beyond the limit 0.5
