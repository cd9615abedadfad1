"""MuJoCo as the oracle of taskilc's MJCF reader: for public MJCF files (gymnasium's pusher and
reacher, dm_control's reacher, manipulator and Kinova Jaco arm) and the reader's own made-up
files, taskilc's robot (``Robot.from_mjcf``) against MuJoCo's compiled model of the same file
at 50 seeded states (the chain's joints anywhere in their range, every other joint at qpos0
and at rest): the mass matrix (armature included, and without it), the bias torque (the file's
gravity, none, and a tilted one), the gravity torque, the tool point and its Jacobian (x, y and
z; x and y for a two-joint chain), each to 1e-10 of its largest entry (torques on the scale of
H); the armature, damping and total mass the robot carries.

The public files come from ``pip download --no-deps gymnasium==1.4.0 dm_control==1.0.54``
(into a temporary folder), or from the unpacked folder ``TASKILC_MJCF_CORPUS`` names (holding
``gymnasium/envs/mujoco/assets/...`` and ``dm_control/...``); the test is skipped, saying
why, when neither can be had.
"""

import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="MuJoCo is not installed: pip install mujoco to check the MJCF reader"
)
import taskilc  # noqa: E402

OWN = pathlib.Path(__file__).resolve().parents[2] / "taskilc-urdf" / "tests" / "data" / "mjcf"
PACKAGES = ["gymnasium==1.4.0", "dm_control==1.0.54"]
WANTED = (
    "gymnasium/envs/mujoco/assets/",
    "dm_control/suite/",
    "dm_control/third_party/kinova/",
)
GYM = "gymnasium/envs/mujoco/assets"
JACO = "dm_control/third_party/kinova"
NEEDED = [
    f"{GYM}/pusher.xml",
    f"{GYM}/pusher_v5.xml",
    f"{GYM}/reacher.xml",
    "dm_control/suite/reacher.xml",
    "dm_control/suite/manipulator.xml",
    "dm_control/suite/common/materials.xml",
    f"{JACO}/jaco_arm.xml",
    f"{JACO}/common.xml",
]
TOLERANCE = 1e-10
STATES = 50
# a gravity no file has (in the base body's frame), so that every joint feels it
TILTED = (1.5, -2.0, -9.0)


@pytest.fixture(scope="session")
def corpus(tmp_path_factory):
    """The folder holding the public MJCF files."""
    given = os.environ.get("TASKILC_MJCF_CORPUS")
    if given:
        root = pathlib.Path(given)
    else:
        root = tmp_path_factory.mktemp("mjcf-corpus")
        wheels = root / "wheels"
        try:
            subprocess.run(
                [sys.executable, "-m", "pip", "download", "--no-deps", "-q", "-d", str(wheels)]
                + PACKAGES,
                check=True,
                capture_output=True,
                text=True,
                timeout=900,
            )
        except subprocess.CalledProcessError as e:
            last = (e.stderr or "").strip().splitlines()[-1:] or ["no output"]
            pytest.skip(f"the public MJCF files could not be fetched by pip ({last[0]}); "
                        "set TASKILC_MJCF_CORPUS to a folder holding them unpacked")
        except (OSError, subprocess.TimeoutExpired) as e:
            pytest.skip(f"the public MJCF files could not be fetched by pip ({e}); "
                        "set TASKILC_MJCF_CORPUS to a folder holding them unpacked")
        for wheel in wheels.glob("*.whl"):
            with zipfile.ZipFile(wheel) as z:
                z.extractall(root, [n for n in z.namelist() if n.startswith(WANTED)])
    missing = [f for f in NEEDED if not (root / f).is_file()]
    if missing:
        pytest.skip(f"the MJCF corpus at {root} lacks {', '.join(missing)}")
    return root


@pytest.fixture(scope="session")
def jaco(corpus, tmp_path_factory):
    """Jaco's arm with an <inertial> in each body (MuJoCo's own compiled mass, centre of mass,
    principal axes and moments, from the meshes) and its mesh geoms left out."""
    source = corpus / JACO / "jaco_arm.xml"
    m = mujoco.MjModel.from_xml_path(str(source))
    tree = ET.parse(source)
    root = tree.getroot()
    for body in root.iter("body"):
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body.get("name"))
        for geom in list(body.findall("geom")):
            if geom.get("mesh") is not None:
                body.remove(geom)
        words = lambda v: " ".join(repr(float(x)) for x in v)  # noqa: E731
        inertial = ET.Element("inertial", {
            "pos": words(m.body_ipos[b]),
            "quat": words(m.body_iquat[b]),
            "mass": repr(float(m.body_mass[b])),
            "diaginertia": words(m.body_inertia[b]),
        })
        body.insert(0, inertial)
    for asset in root.findall("asset"):
        for mesh in list(asset.findall("mesh")):
            asset.remove(mesh)
    root.find("compiler").attrib.pop("meshdir", None)
    folder = tmp_path_factory.mktemp("jaco")
    tree.write(folder / "jaco_arm.xml")
    (folder / "common.xml").write_text((corpus / JACO / "common.xml").read_text())
    return folder / "jaco_arm.xml"


def _worst(ours, theirs, floor):
    """The largest difference, relative to MuJoCo's largest entry (or `floor`, if larger)."""
    ours, theirs = np.asarray(ours, float), np.asarray(theirs, float)
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    return float(np.abs(ours - theirs).max() / max(np.abs(theirs).max(), floor))


def _joint_terms(m, dofs):
    """Each chain dof's armature and damping as MuJoCo applies them: the joint's, plus those of
    the actuators driving it through a joint (times their gear squared)."""
    armature = m.dof_armature[dofs].copy()
    damping = m.dof_damping[dofs].copy()
    by_joint = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) in by_joint:
            dof = int(m.jnt_dofadr[m.actuator_trnid[a, 0]])
            if dof in dofs:
                g = m.actuator_gear[a, 0]
                armature[dofs.index(dof)] += g * g * m.actuator_armature[a]
                damping[dofs.index(dof)] += g * g * m.actuator_damping[a]
    if int(m.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_DAMPER):
        damping[:] = 0
    return armature, damping


def check_against_mujoco(path, tool=(0.0, 0.0, 0.0), base=None, seed=0, **tip):
    """taskilc's robot of `path` against MuJoCo's model of it; the worst relative difference
    of each quantity."""
    path = str(path)
    kind, name = next(iter(tip.items()))
    spec = dict(base_body=base, tool_m=list(tool), **tip)
    # the task's coordinates (as many as the joints allow): the tool point's and the Jacobian's
    # rows compared
    task = "xyz" if len(taskilc.Robot.from_mjcf(path, task="xy", **spec).joint_names) >= 3 else "xy"
    rows = ["xyz".index(c) for c in task]
    spec["task"] = task
    robot = taskilc.Robot.from_mjcf(path, **spec)
    weightless = taskilc.Robot.from_mjcf(path, gravity_mps2=[0.0, 0.0, 0.0], **spec)
    tilted = taskilc.Robot.from_mjcf(path, gravity_mps2=list(TILTED), **spec)
    rigid = taskilc.Robot.from_mjcf(path, armature="ignore", damping="ignore", **spec)
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    names = list(robot.joint_names)
    joints = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
    assert min(joints) >= 0, names
    dofs = [int(m.jnt_dofadr[j]) for j in joints]
    n = len(dofs)
    # the joint terms and the mass the robot carries: everything below its first moving body
    armature, damping = _joint_terms(m, dofs)
    np.testing.assert_allclose(robot.armature, armature, rtol=1e-12, atol=0)
    np.testing.assert_allclose(robot.joint_damping, damping, rtol=1e-12, atol=0)
    assert not np.any(rigid.armature) and not np.any(rigid.joint_damping)
    carried = m.body_subtreemass[m.jnt_bodyid[joints[0]]]
    assert abs(robot.total_mass - carried) <= 1e-12 * carried, (robot.total_mass, carried)

    if kind == "tip_site":
        site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        tip_body = int(m.site_bodyid[site])
    else:
        site, tip_body = None, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
    assert tip_body >= 0, name
    base_id = 0 if base is None else mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, base)
    gravity = m.opt.gravity.copy()
    joint_armature, actuator_armature = m.dof_armature.copy(), m.actuator_armature.copy()
    rng = np.random.default_rng(seed)
    keys = ["H", "H rigid", "bias", "bias no gravity", "bias tilted", "gravity", "gravity tilted",
            "tool", "J"]
    worst = dict.fromkeys(keys, 0.0)

    def forward(q, qdot):
        d.qpos[:] = m.qpos0
        d.qvel[:] = 0.0
        d.qpos[[m.jnt_qposadr[j] for j in joints]] = q
        d.qvel[dofs] = qdot
        mujoco.mj_forward(m, d)

    for _ in range(STATES):
        q = np.array([rng.uniform(*(m.jnt_range[j] if m.jnt_limited[j] else (-np.pi, np.pi)))
                      for j in joints])
        qdot = rng.uniform(-2.0, 2.0, n)
        m.opt.gravity[:] = gravity
        forward(q, qdot)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        h = full[np.ix_(dofs, dofs)]
        bias = d.qfrc_bias[dofs].copy()
        if site is not None:
            point = d.site_xpos[site] + d.site_xmat[site].reshape(3, 3) @ np.asarray(tool)
        else:
            point = d.xpos[tip_body] + d.xmat[tip_body].reshape(3, 3) @ np.asarray(tool)
        jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jac(m, d, jacp, jacr, point, tip_body)
        # in the base body's frame (the robot's world)
        r_base = d.xmat[base_id].reshape(3, 3)
        point = (r_base.T @ (point - d.xpos[base_id]))[rows]
        jac = (r_base.T @ jacp[:, dofs])[rows]
        forward(q, np.zeros(n))
        weight = d.qfrc_bias[dofs].copy()
        m.opt.gravity[:] = r_base @ np.asarray(TILTED)
        forward(q, np.zeros(n))
        weight_tilted = d.qfrc_bias[dofs].copy()
        m.opt.gravity[:] = 0.0
        forward(q, qdot)
        bias0 = d.qfrc_bias[dofs].copy()
        m.opt.gravity[:] = r_base @ np.asarray(TILTED)
        forward(q, qdot)
        bias_tilted = d.qfrc_bias[dofs].copy()
        m.dof_armature[:] = 0.0
        m.actuator_armature[:] = 0.0
        forward(q, qdot)
        mujoco.mj_fullM(m, d, full)
        h_rigid = full[np.ix_(dofs, dofs)]
        m.dof_armature[:], m.actuator_armature[:] = joint_armature, actuator_armature

        # torques are compared on the scale of H (a torque of 1 rad/s² of acceleration)
        scale = np.abs(h_rigid).max()
        for key, ours, theirs, floor in [
            ("H", robot.mass_matrix(q), h, 0.0),
            ("H rigid", rigid.mass_matrix(q), h_rigid, 0.0),
            ("bias", robot.bias_torque(q, qdot), bias, scale),
            ("bias no gravity", weightless.bias_torque(q, qdot), bias0, scale),
            ("bias tilted", tilted.bias_torque(q, qdot), bias_tilted, scale),
            ("gravity", robot.gravity_torque(q), weight, scale),
            ("gravity tilted", tilted.gravity_torque(q), weight_tilted, scale),
            ("tool", robot.tool_position(q), point, 1e-3),
            ("J", robot.jacobian(q), jac, 1e-3),
        ]:
            worst[key] = max(worst[key], _worst(ours, theirs, floor))
    m.opt.gravity[:] = gravity
    return worst


def _report(label, worst):
    print(f"\n{label}: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    bad = {k: v for k, v in worst.items() if not v <= TOLERANCE}
    assert not bad, f"{label}: beyond {TOLERANCE:g} of MuJoCo: {bad}"


PUBLIC = [
    ("pusher", f"{GYM}/pusher.xml", dict(tip_body="tips_arm"), (0.1, 0.0, 0.0)),
    ("pusher v5", f"{GYM}/pusher_v5.xml", dict(tip_body="tips_arm"), (0.0, 0.0, 0.0)),
    ("gymnasium reacher", f"{GYM}/reacher.xml", dict(tip_body="fingertip"), (0.0, 0.0, 0.0)),
    # dm_control's reacher has no site: its task reads the finger geom, at the finger body
    ("dm_control reacher", "dm_control/suite/reacher.xml", dict(tip_body="finger"), (0.0,) * 3),
    ("manipulator", "dm_control/suite/manipulator.xml", dict(tip_site="grasp"), (0.01, 0.0, 0.02)),
]


@pytest.mark.parametrize("label,file,tip,tool", PUBLIC, ids=[p[0] for p in PUBLIC])
def test_public_files_match_mujoco(corpus, label, file, tip, tool):
    _report(label, check_against_mujoco(corpus / file, tool=tool, **tip))


def test_jaco_is_refused_by_its_meshes_and_matches_mujoco_with_their_inertials(corpus, jaco):
    with pytest.raises(Exception, match=r'geom "link_1".*mesh'):
        taskilc.Robot.from_mjcf(str(corpus / JACO / "jaco_arm.xml"), tip_site="wristsite")
    _report("jaco (inertials injected)", check_against_mujoco(jaco, tip_site="wristsite",
                                                             tool=(0.0, 0.0, 0.1)))


OWN_FILES = [
    ("features", "features.xml", dict(tip_site="tcp"), (0.01, 0.02, 0.03), None),
    ("radians", "radians.xml", dict(tip_body="tip"), (0.01, 0.0, 0.02), None),
    ("framed", "framed.xml", dict(tip_site="s"), (0.0, 0.0, 0.0), None),
    ("riders", "riders.xml", dict(tip_body="tip"), (0.1, 0.2, 0.3), None),
    ("based", "based.xml", dict(tip_site="end"), (0.01, 0.02, 0.03), "base"),
    ("based on the float", "based.xml", dict(tip_site="end"), (0.0, 0.0, 0.0), "float"),
]


@pytest.mark.parametrize("label,file,tip,tool,base", OWN_FILES, ids=[p[0] for p in OWN_FILES])
def test_the_readers_own_files_match_mujoco(label, file, tip, tool, base):
    _report(label, check_against_mujoco(OWN / file, tool=tool, base=base, **tip))
