//! How the MJCF reader makes the robot's masses, on made-up files with known answers: each
//! primitive geom against its closed-form mass and inertia, geoms added, the inertia groups,
//! inertiafromgeom, inertials, bodies fixed on the chain and subtrees off it, boundmass and
//! boundinertia, the triangle inequality.

mod mjcf_common;

use approx::assert_relative_eq;
use mjcf_common::{data, read, rot, z};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use taskilc_urdf::mjcf::{MjcfSpec, MjcfTip, from_text, load};

/// A one-joint chain whose body holds `geoms` (and nothing else): its link.
fn link_of(geoms: &str) -> taskilc::Link {
    let c = read(&format!(
        "<mujoco><worldbody><body><joint/>{geoms}</body></worldbody></mujoco>"
    ));
    c.robot.links()[0].clone()
}

fn diag(v: [f64; 3]) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(v))
}

#[test]
fn each_primitive_geom_has_its_closed_form_mass_and_inertia() {
    let rho = 700.0;
    let (r, l) = (0.05, 0.3); // radius, length (fromto along x)
    // sphere
    let m = rho * 4.0 / 3.0 * PI * r * r * r;
    let s = link_of(&format!("<geom size=\"{r}\" density=\"{rho}\"/>"));
    assert_relative_eq!(s.mass, m, max_relative = 1e-14);
    assert!((s.inertia - diag([0.4 * m * r * r; 3])).amax() < 1e-16);
    // box of half sizes a, b, c, by its mass
    let (a, b, c, mb) = (0.1, 0.2, 0.3, 2.0);
    let bx = link_of(&format!(
        "<geom type=\"box\" size=\"{a} {b} {c}\" mass=\"{mb}\"/>"
    ));
    let want = diag([b * b + c * c, a * a + c * c, a * a + b * b]) * (mb / 3.0);
    assert!((bx.inertia - want).amax() < 1e-15);
    // ellipsoid
    let me = rho * 4.0 / 3.0 * PI * a * b * c;
    let el = link_of(&format!(
        "<geom type=\"ellipsoid\" size=\"{a} {b} {c}\" density=\"{rho}\"/>"
    ));
    assert_relative_eq!(el.mass, me, max_relative = 1e-14);
    let want = diag([b * b + c * c, a * a + c * c, a * a + b * b]) * (me / 5.0);
    assert!((el.inertia - want).amax() < 1e-15);
    // cylinder along x by fromto, centred at (l/2, 0, 0)
    let mc = rho * PI * r * r * l;
    let cy = link_of(&format!(
        "<geom type=\"cylinder\" fromto=\"0 0 0 {l} 0 0\" size=\"{r}\" density=\"{rho}\"/>"
    ));
    assert_relative_eq!(cy.mass, mc, max_relative = 1e-14);
    assert!((cy.com - Vector3::new(l / 2.0, 0.0, 0.0)).amax() < 1e-16);
    let side = mc * (3.0 * r * r + l * l) / 12.0;
    assert!((cy.inertia - diag([mc * r * r / 2.0, side, side])).amax() < 1e-15);
    // capsule: the cylinder and two solid hemispheres (centre of mass 3r/8 from the flat face)
    let hemi = rho * 2.0 / 3.0 * PI * r * r * r;
    let ca = link_of(&format!(
        "<geom type=\"capsule\" fromto=\"0 0 0 {l} 0 0\" size=\"{r}\" density=\"{rho}\"/>"
    ));
    assert_relative_eq!(ca.mass, mc + 2.0 * hemi, max_relative = 1e-14);
    let d = l / 2.0 + 3.0 * r / 8.0; // a hemisphere's centre of mass from the capsule's centre
    let hemi_own = hemi * (2.0 * r * r / 5.0 - 9.0 * r * r / 64.0); // about its own centre
    let side = side + 2.0 * (hemi_own + hemi * d * d);
    let axial = mc * r * r / 2.0 + 2.0 * hemi * 2.0 * r * r / 5.0;
    let want = diag([axial, side, side]);
    assert!(
        (ca.inertia - want).amax() < 1e-15,
        "{} vs {want}",
        ca.inertia
    );
    // a box by fromto: half sizes (r, r, l/2) along the segment
    let bf = link_of(&format!(
        "<geom type=\"box\" fromto=\"0 0 0 0 {l} 0\" size=\"{r}\" density=\"{rho}\"/>"
    ));
    let mbf = rho * 8.0 * r * r * l / 2.0;
    assert_relative_eq!(bf.mass, mbf, max_relative = 1e-14);
    let h = l / 2.0;
    let want = diag([r * r + h * h, 2.0 * r * r, r * r + h * h]) * (mbf / 3.0);
    assert!((bf.inertia - want).amax() < 1e-15, "{}", bf.inertia);
}

#[test]
fn geoms_add_by_the_parallel_axis_theorem_within_the_inertia_groups() {
    // two spheres 1 kg each at ±0.5 x, a third in group 6 (not counted), one of mass 0
    let l = link_of(
        r#"<geom size="0.1" mass="1" pos="0.5 0 0"/><geom size="0.1" mass="1" pos="-0.5 0 0"/>
        <geom size="1" mass="50" group="6"/><geom size="1" mass="0" pos="3 0 0"/>"#,
    );
    assert_relative_eq!(l.mass, 2.0, max_relative = 1e-15);
    assert!(l.com.amax() < 1e-16);
    let own = 0.4 * 0.01;
    assert!((l.inertia - diag([2.0 * own, 2.0 * (own + 0.25), 2.0 * (own + 0.25)])).amax() < 1e-15);
    // inertiagrouprange moves the groups counted
    let c = read(
        r#"<mujoco><compiler inertiagrouprange="6 6"/><worldbody><body><joint/>
        <geom size="0.1" mass="1"/><geom size="1" mass="50" group="6"/></body></worldbody></mujoco>"#,
    );
    assert_relative_eq!(c.robot.links()[0].mass, 50.0);
}

#[test]
fn inertiafromgeom_chooses_between_the_inertial_and_the_geoms() {
    let body =
        r#"<inertial pos="0 0 0" mass="3" diaginertia="0.1 0.1 0.1"/><geom size="0.1" mass="1"/>"#;
    let mass = |compiler: &str| {
        let c = read(&format!(
            "<mujoco><compiler {compiler}/><worldbody><body><joint/>{body}</body></worldbody></mujoco>"
        ));
        c.robot.links()[0].mass
    };
    assert_eq!(mass(""), 3.0); // auto: the inertial
    assert_eq!(mass("inertiafromgeom=\"auto\""), 3.0);
    assert_eq!(mass("inertiafromgeom=\"true\""), 1.0); // the geoms, the inertial ignored
    assert_eq!(mass("inertiafromgeom=\"false\""), 3.0);
    // false, and no inertial: massless but for boundmass
    let c = read(
        r#"<mujoco><compiler inertiafromgeom="false" boundmass="0.25" boundinertia="0.5"/>
        <worldbody><body><joint/><geom size="0.1" mass="1"/></body></worldbody></mujoco>"#,
    );
    assert_eq!(c.robot.links()[0].mass, 0.25);
    assert!((c.robot.links()[0].inertia - Matrix3::identity() * 0.5).amax() < 1e-15);
}

#[test]
fn an_inertial_places_its_mass_with_its_own_orientation_or_a_full_tensor() {
    let c = read(
        r#"<mujoco><worldbody><body><joint/>
        <inertial pos="0.1 0.2 0.3" euler="0 0 90" mass="2" diaginertia="1 2 3"/>
        </body></worldbody></mujoco>"#,
    );
    let l = &c.robot.links()[0];
    assert_eq!(l.mass, 2.0);
    assert!((l.com - Vector3::new(0.1, 0.2, 0.3)).amax() < 1e-16);
    assert!(
        (l.inertia - diag([2.0, 1.0, 3.0])).amax() < 1e-15,
        "{}",
        l.inertia
    );
    // fullinertia: ixx iyy izz ixy ixz iyz, in the body's axes
    let c = read(
        r#"<mujoco><worldbody><body><joint/>
        <inertial pos="0 0 0" mass="1" fullinertia="2 3 4 0.1 0.2 0.3"/>
        </body></worldbody></mujoco>"#,
    );
    let want = Matrix3::new(2.0, 0.1, 0.2, 0.1, 3.0, 0.3, 0.2, 0.3, 4.0);
    assert!((c.robot.links()[0].inertia - want).amax() < 1e-14);
}

#[test]
fn bodies_fixed_on_the_chain_and_subtrees_off_it_ride_on_the_moving_body_above() {
    // riders.xml: the moving body (1 kg at its origin) carries a fixed body at (1, 0, 0)
    // turned 90° about z holding 2 kg at its (0, 1, 0); a slide-jointed body at (0, 0, 1)
    // holding 3 kg, and under it a hinged and a ball-jointed body of 1 kg each at its origin;
    // beside the chain, at the world, a free body of 10 kg (not the robot's); below the joint
    // a fixed stand of 5 kg (not the robot's)
    let spec = MjcfSpec {
        tip: MjcfTip::Body("tip".into()),
        ..MjcfSpec::default()
    };
    let c = load(&data("riders.xml"), "riders.xml", &spec).unwrap();
    let l = &c.robot.links()[0];
    assert_eq!(c.joint_names, ["j", "k"]);
    assert_eq!(c.body_names, ["arm", "tip"]);
    assert_relative_eq!(l.mass, 8.0, max_relative = 1e-15);
    // 2 kg at (1, 0, 0) + Rz(90)(0, 1, 0) = (0, 0, 0); 5 kg at (0, 0, 1)
    let want = Vector3::new(0.0, 0.0, 5.0) / 8.0;
    assert!((l.com - want).amax() < 1e-15, "{}", l.com);
    // the tip, hinged at its origin (1, 0, 0) in the arm, turned with the bracket
    let k = &c.robot.joints()[1];
    assert!((k.origin - Vector3::new(1.0, 0.0, 0.0)).amax() < 1e-15);
    assert!((k.rotation - rot(z(), 90.0)).amax() < 1e-15);
    assert_eq!(c.robot.links()[1].mass, 0.5);
}

#[test]
fn a_body_nothing_places_the_mass_of_gets_boundmass_at_its_own_pos() {
    // MuJoCo puts the centre of mass of a body without inertial or massive geom at the body's
    // own pos and quat (as if they were in its own frame), with boundmass and boundinertia
    let c = read(
        r#"<mujoco><compiler boundmass="0.5" boundinertia="0.01"/><worldbody>
  <body><joint/><geom size="0.1" mass="1"/>
    <body pos="1 0 0" euler="0 0 90"/>
  </body>
</worldbody></mujoco>"#,
    );
    let l = &c.robot.links()[0];
    assert_relative_eq!(l.mass, 1.5, max_relative = 1e-15);
    // at (1, 0, 0) + Rz(90)(1, 0, 0) = (1, 1, 0) in the moving body
    assert!(
        (l.com - Vector3::new(1.0, 1.0, 0.0) * 0.5 / 1.5).amax() < 1e-15,
        "{}",
        l.com
    );
    // boundinertia lifts the sphere's own moments too (0.4 × 0.01 = 0.004 < 0.01)
    let d = Vector3::new(1.0, 1.0, 0.0) / 1.5; // each part's offset from the combined centre
    let (p1, p2) = (-d * 0.5, d * 1.0);
    let pa =
        |m: f64, p: Vector3<f64>| (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * m;
    let want = Matrix3::identity() * 0.02 + pa(1.0, p1) + pa(0.5, p2);
    assert!((l.inertia - want).amax() < 1e-15, "{} vs {want}", l.inertia);
}

#[test]
fn a_triangle_inequality_broken_is_balanced_mended_or_refused() {
    let xml = |compiler: &str, diag: &str| {
        format!(
            r#"<mujoco><compiler {compiler}/><worldbody><body name="b"><joint/>
            <inertial pos="0 0 0" mass="1" diaginertia="{diag}"/></body></worldbody></mujoco>"#
        )
    };
    // balanceinertia: MuJoCo sets all three to their mean
    let c = read(&xml("balanceinertia=\"true\"", "1 1 3"));
    assert!((c.robot.links()[0].inertia - Matrix3::identity() * (5.0 / 3.0)).amax() < 1e-15);
    // 0.2 % over: mended with a warning
    let c = read(&xml("", "1 1 2.004"));
    assert_eq!(c.warnings.len(), 1);
    assert!(
        c.warnings[0].contains("body \"b\"") && c.warnings[0].contains("0.200 %"),
        "{}",
        c.warnings[0]
    );
    assert!((c.robot.links()[0].inertia - diag([1.0, 1.0, 2.0])).amax() < 1e-14);
    // strict: refused
    let strict = MjcfSpec {
        inertia: taskilc_urdf::InertiaCheck::Strict,
        ..MjcfSpec::default()
    };
    let e = from_text(&xml("", "1 1 2.004"), "t.xml", None, &strict)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t.xml: body \"b\": ") && e.contains("\"warn\" mends"),
        "{e}"
    );
}
