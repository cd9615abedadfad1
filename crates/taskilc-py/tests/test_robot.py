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


def test_a_robot_file_read_from_python_is_the_experiments_robot(repo):
    # Robot.from_mjcf and Robot.from_urdf read the file as [robot] kind = "mjcf" / "urdf" does
    mjcf = taskilc.Robot.from_mjcf(repo / "experiments/robots/arm7.xml", tip_site="tool")
    exp = taskilc.Experiment.load(repo / "experiments/arm7-mjcf-circle.toml")
    q = exp.robot.q0
    assert mjcf.joint_names == [f"joint{i}" for i in range(1, 8)]
    assert np.array_equal(mjcf.mass_matrix(q), exp.robot.mass_matrix(q))
    assert np.array_equal(mjcf.armature, [0.05] * 4 + [0.01] * 3)
    assert np.array_equal(mjcf.joint_damping, [0.5] * 4 + [0.1] * 3)
    assert np.array_equal(exp.robot.armature, mjcf.armature)
    # armature and damping ignored: the URDF twin, to its six-digit rounding
    bare = taskilc.Robot.from_mjcf(
        repo / "experiments/robots/arm7.xml", tip_site="tool", armature="ignore", damping="ignore"
    )
    urdf = taskilc.Robot.from_urdf(
        repo / "experiments/robots/arm7.urdf", tip_link="flange", tool_m=[0, 0, 0.1]
    )
    assert np.all(bare.armature == 0) and np.all(urdf.armature == 0)
    h_bare, h_urdf = bare.mass_matrix(q), urdf.mass_matrix(q)
    assert np.abs(h_bare - h_urdf).max() < 1e-6 * np.abs(h_urdf).max()
    assert np.abs(mjcf.mass_matrix(q) - h_bare - np.diag(mjcf.armature)).max() < 1e-15
    assert np.abs(bare.tool_position(q) - urdf.tool_position(q)).max() < 1e-15
    # the task names the coordinates; a planar task has two rows
    xy = taskilc.Robot.from_mjcf(repo / "experiments/robots/arm7.xml", tip_site="tool", task="xy")
    assert xy.task == ["x", "y"] and xy.jacobian(q).shape == (2, 7)
    # and the experiment learns from Python as from the command line
    run = exp.run(trials=3, records="none")
    assert run.metrics[2]["rms_error_m"] < 0.6 * run.metrics[0]["rms_error_m"]


@pytest.mark.parametrize(
    "kwargs,expected",
    [
        ({"tip_site": "pen"}, 'robot.tip_site = "pen": no such site'),
        ({"tip_site": "tool", "tip_body": "flange"}, "not both"),
        ({"tip_site": "tool", "armature": "yes"}, 'armature = "yes": must be "file" or "ignore"'),
        ({"tip_site": "tool", "task": "xw"}, 'task = "xw"'),
        ({"tip_site": "tool", "inertia": "loose"}, 'inertia = "loose"'),
    ],
)
def test_robot_file_refusals_are_one_line_experiment_errors(repo, kwargs, expected):
    with pytest.raises(taskilc.ExperimentError) as e:
        taskilc.Robot.from_mjcf(repo / "experiments/robots/arm7.xml", **kwargs)
    assert expected in str(e.value) and "\n" not in str(e.value), str(e.value)


def test_a_missing_robot_file_is_refused_naming_it(tmp_path):
    with pytest.raises(taskilc.ExperimentError, match="cannot read the MJCF file"):
        taskilc.Robot.from_mjcf(tmp_path / "nowhere.xml")
    with pytest.raises(taskilc.ExperimentError, match="cannot read the URDF file"):
        taskilc.Robot.from_urdf(tmp_path / "nowhere.urdf")
