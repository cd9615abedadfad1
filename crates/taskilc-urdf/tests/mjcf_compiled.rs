//! The reader's bodies against MuJoCo 4.2's own compiled model of the same files: for each
//! moving body that is one link of the robot (nothing fixed to it), its mass, centre of mass
//! and principal moments as `mujoco.MjModel.from_xml_path` gives them (`body_mass`,
//! `body_ipos`, `body_inertia`; `jnt_pos` places the link frame), printed to 17 digits.
//! (crates/taskilc-py/tests/test_mjcf.py checks H, the bias, the tool point and the Jacobian
//! against MuJoCo itself.)

use nalgebra::Vector3;
use taskilc_urdf::mjcf::{MjcfSpec, MjcfTip, load};

struct Compiled {
    body: &'static str,
    mass: f64,
    ipos: [f64; 3],
    inertia: [f64; 3],
    jnt_pos: [f64; 3],
}

fn check(file: &str, tip: MjcfTip, base: Option<&str>, bodies: &[Compiled]) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mjcf")
        .join(file);
    let spec = MjcfSpec {
        tip,
        base_body: base.map(str::to_string),
        ..MjcfSpec::default()
    };
    let chain = load(&path, file, &spec).unwrap();
    for b in bodies {
        let i = chain.body_names.iter().position(|n| n == b.body).unwrap();
        let link = &chain.robot.links()[i];
        assert!(
            (link.mass - b.mass).abs() <= 1e-14 * b.mass,
            "{file} {}: mass {} vs {}",
            b.body,
            link.mass,
            b.mass
        );
        // the link frame is the body's, moved to the joint's anchor
        let com = Vector3::from(b.ipos) - Vector3::from(b.jnt_pos);
        assert!(
            (link.com - com).amax() < 1e-15,
            "{file} {}: com {} vs {com}",
            b.body,
            link.com
        );
        let mut moments: Vec<f64> = nalgebra::SymmetricEigen::new(link.inertia)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        moments.sort_by(f64::total_cmp);
        for (got, want) in moments.iter().zip(b.inertia) {
            assert!(
                (got - want).abs() <= 1e-12 * b.inertia[2],
                "{file} {}: moments {moments:?} vs {:?}",
                b.body,
                b.inertia
            );
        }
    }
}

#[test]
fn geoms_fromto_frames_and_bounds_compile_as_mujoco_compiles_them() {
    // two rotated geoms (an ellipsoid of density 1000, a cylinder of given mass) whose
    // smallest principal moment boundinertia lifts to 2e-4, angles in radians
    check(
        "radians.xml",
        MjcfTip::Body("tip".into()),
        None,
        &[Compiled {
            body: "b",
            mass: 0.4513274122871835,
            ipos: [0.14431372758558222, 0.0, 0.0],
            inertia: [0.0002, 0.004268365302112799, 0.004320594311024474],
            jnt_pos: [0.0, 0.0, 0.05],
        }],
    );
    // capsules by fromto, a box, on a turned floating base
    check(
        "based.xml",
        MjcfTip::Site("end".into()),
        Some("base"),
        &[
            Compiled {
                body: "l1",
                mass: 0.7453306613228979,
                ipos: [0.0, 0.05, 0.1],
                inertia: [
                    0.00032522003739767315,
                    0.004515494753956928,
                    0.004515494753956928,
                ],
                jnt_pos: [0.0; 3],
            },
            Compiled {
                body: "l2",
                mass: 0.28483773392547457,
                ipos: [0.0, 0.1, 0.0],
                inertia: [
                    5.562713391956328e-05,
                    0.0012536211324884715,
                    0.0012536211324884715,
                ],
                jnt_pos: [0.0, 0.0, 0.01],
            },
            Compiled {
                body: "l3",
                mass: 0.192,
                ipos: [0.0, 0.0, 0.06],
                inertia: [5.1200000000000004e-05, 0.000256, 0.000256],
                jnt_pos: [0.0; 3],
            },
        ],
    );
}
