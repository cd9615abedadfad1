//! The robot model refuses every bad parameter its documentation names, with the documented
//! [`ModelError`] variant.

use nalgebra::{Matrix3, Unit, Vector3};
use taskilc::{Joint, Link, MAX_DOF, ModelError, Robot};

fn joint(x: f64) -> Joint {
    Joint {
        origin: Vector3::new(x, 0.0, 0.0),
        rotation: Matrix3::identity(),
        axis: Vector3::z_axis(),
    }
}

fn link() -> Link {
    Link {
        mass: 0.5,
        com: Vector3::new(0.1, 0.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(1e-3, 2e-3, 2.5e-3)),
    }
}

/// `Robot::new` of a valid three-joint chain with one part changed by `edit`.
fn new_with(
    edit: impl FnOnce(&mut Vec<Joint>, &mut Vec<Link>, &mut Vector3<f64>, &mut Vector3<f64>),
) -> Result<Robot, ModelError> {
    let mut joints = vec![joint(0.0), joint(0.2), joint(0.2)];
    let mut links = vec![link(), link(), link()];
    let mut tool = Vector3::new(0.15, 0.0, 0.0);
    let mut gravity = Vector3::new(0.0, 0.0, -9.81);
    edit(&mut joints, &mut links, &mut tool, &mut gravity);
    Robot::new("test", joints, links, tool, gravity)
}

/// The link index and reason of a [`ModelError::BadLink`], or a panic.
fn bad_link(r: Result<Robot, ModelError>) -> (usize, String) {
    match r {
        Err(ModelError::BadLink { index, reason }) => (index, reason),
        other => panic!("expected BadLink, got {other:?}"),
    }
}

#[test]
fn new_accepts_a_valid_chain_and_refuses_each_bad_parameter() {
    assert!(new_with(|_, _, _, _| {}).is_ok());
    // joint count
    assert_eq!(
        Robot::new("none", vec![], vec![], Vector3::zeros(), Vector3::zeros()),
        Err(ModelError::JointCount(0))
    );
    let many = MAX_DOF + 1;
    assert_eq!(
        Robot::new(
            "many",
            (0..many).map(|_| joint(0.1)).collect(),
            (0..many).map(|_| link()).collect(),
            Vector3::zeros(),
            Vector3::zeros(),
        ),
        Err(ModelError::JointCount(many))
    );
    assert!(
        Robot::new(
            "max",
            (0..MAX_DOF).map(|_| joint(0.1)).collect(),
            (0..MAX_DOF).map(|_| link()).collect(),
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .is_ok()
    );
    // one link list per joint
    assert_eq!(
        new_with(|_, l, _, _| {
            l.pop();
        }),
        Err(ModelError::Length {
            what: "links",
            got: 2,
            expected: 3
        })
    );
    // masses: positive and finite
    for m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = new_with(|_, l, _, _| l[1].mass = m);
        assert!(
            matches!(r, Err(ModelError::NotPositive { what: "mass", index: 1, value }) if value.to_bits() == m.to_bits()),
            "mass {m}: {r:?}"
        );
    }
    // centre of mass and inertia entries finite
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (i, reason) = bad_link(new_with(|_, l, _, _| l[2].com.y = bad));
        assert!(i == 2 && reason.contains("non-finite"), "{reason}");
        let (i, reason) = bad_link(new_with(|_, l, _, _| l[0].inertia[(1, 1)] = bad));
        assert!(i == 0 && reason.contains("non-finite"), "{reason}");
    }
    // inertia symmetric
    let (i, reason) = bad_link(new_with(|_, l, _, _| l[1].inertia[(0, 1)] = 1e-4));
    assert!(i == 1 && reason.contains("not symmetric"), "{reason}");
    // inertia positive semi-definite: a negative moment, and a symmetric tensor with positive
    // diagonal but a negative eigenvalue
    let (i, reason) = bad_link(new_with(|_, l, _, _| l[1].inertia[(2, 2)] = -1e-3));
    assert!(i == 1 && reason.contains("negative eigenvalue"), "{reason}");
    let indefinite = Matrix3::new(1e-3, 2e-3, 0.0, 2e-3, 1e-3, 0.0, 0.0, 0.0, 1e-3);
    let (i, reason) = bad_link(new_with(|_, l, _, _| l[2].inertia = indefinite));
    assert!(i == 2 && reason.contains("negative eigenvalue"), "{reason}");
    // positive moments that no rigid body has: 1 + 1 < 3 (about the centre of mass)
    let impossible = Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 3e-3));
    let (i, reason) = bad_link(new_with(|_, l, _, _| l[1].inertia = impossible));
    assert!(i == 1 && reason.contains("triangle inequality"), "{reason}");
    // the same, rotated off the axes: the principal moments are what count
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let rotated = r.matrix() * impossible * r.matrix().transpose();
    let (i, reason) = bad_link(new_with(|_, l, _, _| l[1].inertia = rotated));
    assert!(i == 1 && reason.contains("triangle inequality"), "{reason}");
    // a flat plate is the limit, I_z = I_x + I_y: accepted
    let plate = Matrix3::from_diagonal(&Vector3::new(1e-3, 2e-3, 3e-3));
    assert!(new_with(|_, l, _, _| l[1].inertia = plate).is_ok());
    // a thin rod (one zero moment) is semi-definite, so accepted
    assert!(
        new_with(|_, l, _, _| l[0].inertia = Matrix3::from_diagonal(&Vector3::new(0.0, 1e-3, 1e-3)))
            .is_ok()
    );
    // joint placement finite
    for bad in [f64::NAN, f64::INFINITY] {
        let (i, reason) = bad_link(new_with(|j, _, _, _| j[1].origin.z = bad));
        assert!(i == 1 && reason.contains("joint placement"), "{reason}");
        let (i, reason) = bad_link(new_with(|j, _, _, _| j[2].rotation[(0, 2)] = bad));
        assert!(i == 2 && reason.contains("joint placement"), "{reason}");
    }
    // the fixed rotation a proper rotation: not a scaled, sheared or mirrored matrix
    for r in [
        Matrix3::identity() * 2.0,
        Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)),
    ] {
        let (i, reason) = bad_link(new_with(|j, _, _, _| j[1].rotation = r));
        assert!(i == 1 && reason.contains("rotation"), "{reason}");
    }
    // the axis a finite unit vector
    for a in [
        Vector3::new(f64::NAN, 0.0, 1.0),
        Vector3::new(0.0, 0.0, 2.0),
        Vector3::zeros(),
    ] {
        let (i, reason) = bad_link(new_with(|j, _, _, _| j[0].axis = Unit::new_unchecked(a)));
        assert!(i == 0 && reason.contains("axis"), "{reason}");
    }
    // a zero axis normalised is NaN: refused too
    let (_, reason) = bad_link(new_with(|j, _, _, _| {
        j[2].axis = Unit::new_normalize(Vector3::zeros())
    }));
    assert!(reason.contains("axis"), "{reason}");
    // tool and gravity finite
    assert!(matches!(
        new_with(|_, _, t, _| t.x = f64::NAN),
        Err(ModelError::NotFinite { what: "tool", .. })
    ));
    assert!(matches!(
        new_with(|_, _, _, g| g.z = f64::NEG_INFINITY),
        Err(ModelError::NotFinite {
            what: "gravity",
            ..
        })
    ));
    // the messages name the link as joints are numbered, from 1, and the problem
    let e = new_with(|_, l, _, _| l[1].inertia[(0, 1)] = 1e-4).unwrap_err();
    assert_eq!(e.to_string(), "link 2: inertia tensor is not symmetric");
    let e = new_with(|_, _, t, _| t.y = f64::INFINITY).unwrap_err();
    assert_eq!(e.to_string(), "tool = [0.15, inf, 0] must be finite");
}

#[test]
fn planar_accepts_valid_lists_and_refuses_each_bad_parameter() {
    let (l, c, m, i) = (
        [0.3, 0.2, 0.1],
        [0.15, 0.1, 0.05],
        [1.0, 0.5, 0.2],
        [1e-2, 5e-3, 1e-3],
    );
    let planar = |l: &[f64], c: &[f64], m: &[f64], i: &[f64]| Robot::planar("p", l, c, m, i);
    let robot = planar(&l, &c, &m, &i).unwrap();
    assert!(robot.is_planar_z() && robot.dof() == 3);
    // joint count
    assert_eq!(planar(&[], &[], &[], &[]), Err(ModelError::JointCount(0)));
    let many = vec![0.1; MAX_DOF + 1];
    assert_eq!(
        planar(&many, &many, &many, &many),
        Err(ModelError::JointCount(MAX_DOF + 1))
    );
    let most = vec![0.1; MAX_DOF];
    assert!(planar(&most, &most, &most, &most).is_ok());
    // every list as long as the lengths
    for (what, r) in [
        ("coms", planar(&l, &c[..2], &m, &i)),
        ("masses", planar(&l, &c, &[1.0, 0.5, 0.2, 0.1], &i)),
        ("inertias_z", planar(&l, &c, &m, &i[..1])),
    ] {
        assert!(
            matches!(r, Err(ModelError::Length { what: w, expected: 3, .. }) if w == what),
            "{what}: {r:?}"
        );
    }
    // lengths, masses and moments positive and finite
    for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let with = |v: &[f64; 3]| {
            let mut v = *v;
            v[1] = bad;
            v
        };
        for (what, r) in [
            ("lengths", planar(&with(&l), &c, &m, &i)),
            ("masses", planar(&l, &c, &with(&m), &i)),
            ("inertias_z", planar(&l, &c, &m, &with(&i))),
        ] {
            assert!(
                matches!(r, Err(ModelError::NotPositive { what: w, index: 1, value }) if w == what && value.to_bits() == bad.to_bits()),
                "{what} = {bad}: {r:?}"
            );
        }
    }
    // the last length too (it places the tool)
    assert!(matches!(
        planar(&[0.3, 0.2, 0.0], &c, &m, &i),
        Err(ModelError::NotPositive {
            what: "lengths",
            index: 2,
            ..
        })
    ));
    // centres of mass finite
    for bad in [f64::NAN, f64::INFINITY] {
        let (index, reason) = bad_link(planar(&l, &[0.15, 0.1, bad], &m, &i));
        assert!(index == 2 && reason.contains("centre of mass"), "{reason}");
    }
}
