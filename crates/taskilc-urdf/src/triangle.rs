//! The triangle inequality of a rigid body's principal moments (no moment above the sum of
//! the other two), checked and, within [`INERTIA_TOLERANCE`], mended: shared by the URDF and
//! the MJCF readers.

use crate::chain::{INERTIA_TOLERANCE, InertiaCheck};
use crate::error::UrdfError;
use nalgebra::Matrix3;

/// How far an inertia tensor's largest principal moment exceeds the sum of the other two,
/// relative to it, and the tensor with that moment lowered to the sum (its principal axes
/// kept); `None` within round-off (1e-9) or for a tensor the robot's own check refuses anyway.
pub(crate) fn triangle_excess(inertia: &Matrix3<f64>) -> Option<(f64, Matrix3<f64>)> {
    let e = nalgebra::SymmetricEigen::try_new(*inertia, f64::EPSILON, 10_000)?;
    let v = e.eigenvalues;
    if !v.iter().all(|x| x.is_finite()) || v.min() < 0.0 {
        return None;
    }
    let top = v.imax();
    let c = v[top];
    let others = v.sum() - c;
    let excess = (c - others) / c;
    if !(c > 0.0 && excess > 1e-9) {
        return None;
    }
    let mut mended = v;
    mended[top] = others;
    let m = e.eigenvectors * Matrix3::from_diagonal(&mended) * e.eigenvectors.transpose();
    Some((excess, (m + m.transpose()) * 0.5))
}

/// The inertia tensor of the body `what` describes, checked against the triangle inequality
/// as `check` says: unchanged when physical; mended (with the warning line to report) when a
/// little outside and `check` is [`InertiaCheck::Warn`]; otherwise refused, naming `element`
/// of `file`.
pub(crate) fn mend_inertia(
    inertia: &Matrix3<f64>,
    check: InertiaCheck,
    file: &str,
    element: &str,
    what: &str,
) -> Result<(Matrix3<f64>, Option<String>), UrdfError> {
    let Some((excess, mended)) = triangle_excess(inertia) else {
        return Ok((*inertia, None));
    };
    let what = format!(
        "{what}: its inertia breaks the triangle inequality by {:.3} % of its largest principal moment (no rigid body has one above the sum of the other two)",
        100.0 * excess
    );
    match check {
        InertiaCheck::Warn if excess <= INERTIA_TOLERANCE => Ok((
            mended,
            Some(format!(
                "{file}: {element}: {what}; lowered to that sum (robot.inertia = \"strict\" refuses it)"
            )),
        )),
        InertiaCheck::Warn => Err(UrdfError::new(
            file,
            element,
            "",
            format!(
                "{what}, beyond the {:.0} % a published model's rounding may leave",
                100.0 * INERTIA_TOLERANCE
            ),
        )),
        InertiaCheck::Strict => Err(UrdfError::new(
            file,
            element,
            "",
            format!(
                "{what} (robot.inertia = \"warn\" mends up to {:.0} %)",
                100.0 * INERTIA_TOLERANCE
            ),
        )),
    }
}
