"""The robot's kinematics and dynamics from Python: the numbers `taskilc inspect` prints, and
the identities they must satisfy, checked independently of the code that computes them."""

import json

import numpy as np
import pytest

import taskilc


def inspect(cli, name, *args):
    return json.loads(cli("inspect", name, *args).stdout)


@pytest.mark.parametrize("name", ["lissajous", "handwriting-circle", "arm7-circle"])
def test_mass_matrix_equals_inspect(cli, name):
    exp = taskilc.Experiment.preset(name)
    robot = exp.robot
    report = inspect(cli, name)
    q0 = robot.q0
    assert np.array_equal(robot.mass_matrix(q0), np.array(report["mass_matrix"]))
    assert np.array_equal(robot.jacobian(q0), np.array(report["jacobian"]))
    assert np.array_equal(robot.bias_torque(q0, np.zeros(robot.dof)), np.array(report["bias_torque"]))


def test_inspect_at_a_posture_in_degrees(cli):
    robot = taskilc.Experiment.preset("lissajous").robot
    deg = [10.0, 20.0, 30.0, 40.0]
    report = inspect(cli, "lissajous", "--q", ",".join(map(str, deg)))
    np.testing.assert_allclose(
        robot.mass_matrix(np.radians(deg)), report["mass_matrix"], rtol=1e-15, atol=1e-18
    )


def test_mass_matrix_is_symmetric_positive_definite():
    rng = np.random.default_rng(7)
    for name in ["lissajous", "arm7-circle"]:
        robot = taskilc.Experiment.preset(name).robot
        for _ in range(5):
            h = robot.mass_matrix(rng.uniform(-np.pi, np.pi, robot.dof))
            np.testing.assert_allclose(h, h.T, rtol=0, atol=1e-15)
            assert np.linalg.eigvalsh(h).min() > 0


def test_jacobian_is_the_derivative_of_the_tool_position():
    rng = np.random.default_rng(3)
    for name in ["lissajous", "arm7-circle", "handwriting-circle"]:
        robot = taskilc.Experiment.preset(name).robot
        q = rng.uniform(-1.0, 1.0, robot.dof)
        j = robot.jacobian(q)
        assert j.shape == (len(robot.task), robot.dof)
        eps = 1e-6
        fd = np.column_stack(
            [
                (robot.tool_position(q + eps * e) - robot.tool_position(q - eps * e)) / (2 * eps)
                for e in np.eye(robot.dof)
            ]
        )
        np.testing.assert_allclose(j, fd, rtol=0, atol=1e-8)
        qdot = rng.normal(size=robot.dof)
        np.testing.assert_allclose(robot.tool_velocity(q, qdot), j @ qdot, rtol=1e-13, atol=1e-15)


def test_bias_torque_is_the_christoffel_form():
    """h(q, qdot) - g(q) = C(q, qdot) qdot with C from the derivatives of H (finite
    differences of mass_matrix): the Coriolis and centrifugal terms, independently."""
    rng = np.random.default_rng(11)
    for name in ["lissajous", "arm7-circle"]:
        robot = taskilc.Experiment.preset(name).robot
        n = robot.dof
        q, qdot = rng.uniform(-1, 1, n), rng.normal(size=n)
        eps = 1e-6
        dh = [
            (robot.mass_matrix(q + eps * e) - robot.mass_matrix(q - eps * e)) / (2 * eps)
            for e in np.eye(n)
        ]  # dh[k][i, j] = dH_ij / dq_k
        hdot = sum(dh[k] * qdot[k] for k in range(n))
        grad = np.array([qdot @ dh[k] @ qdot for k in range(n)])
        coriolis = hdot @ qdot - 0.5 * grad
        h = robot.bias_torque(q, qdot) - robot.gravity_torque(q)
        np.testing.assert_allclose(h, coriolis, rtol=1e-6, atol=1e-9)


def test_constraint_with_contact():
    robot = taskilc.Experiment.preset("handwriting-circle").robot
    phi, grad = robot.constraint(robot.q0)
    assert abs(phi) < 1e-9 and grad.shape == (robot.dof,)
    assert taskilc.Experiment.preset("lissajous").robot.constraint([0, 0, 0, 0]) is None
