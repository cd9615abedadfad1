//! The start posture q(0) when the file asks for it to be solved (`initial.solve`, or no
//! `q0_deg`), and with contact a start posture off the paper: found, moved onto it, or refused
//! saying why.

use crate::error::InputError;
use crate::schema::ExperimentSpec;
use taskilc::error::list;
use taskilc::experiment::CONSTRAINT_TOLERANCE;
use taskilc::{Experiment, JointVector};

/// `initial.solve` (or no `q0_deg`): a posture whose tool is on x_d(0) (with contact, whose pen
/// is on the paper) and that the experiment's own start rules accept
/// ([`Experiment::check_start`]: the arm above the paper, inside its limits). The posture nearest
/// the guess comes first; if it breaks a rule (an elbow under the paper, say) or the Newton steps
/// do not reach it, the other branches are tried in turn ([`seeds`]), and the first accepted is
/// taken. Refused, saying what was tried, when none is.
pub(super) fn solve_start(
    experiment: &mut Experiment,
    guess: &[f64],
    source: &str,
) -> Result<(), InputError> {
    if guess.iter().any(|q| !q.is_finite()) || !contact_finite(experiment) {
        return Ok(()); // refused by validate, with the joint or the contact's field
    }
    let guess_rad: Vec<f64> = guess.iter().map(|q| q.to_radians()).collect();
    let candidates = seeds(&guess_rad);
    // why the guess's own branch was refused: what the user is told first
    let mut first: Option<Result<taskilc::ExperimentError, f64>> = None;
    for seed in &candidates {
        experiment.q0 = JointVector::from_slice(seed);
        let refusal = match experiment.start_on_path() {
            Ok(q) => {
                experiment.q0 = q;
                match experiment.check_start() {
                    Ok(()) => return Ok(()),
                    Err(e) => Ok(e),
                }
            }
            Err(residual) => Err(residual),
        };
        first.get_or_insert(refusal);
    }
    experiment.q0 = JointVector::from_slice(&guess_rad);
    let tried = format!(
        "; tried {} start postures (the guess, its joints 2 to {n} flipped in sign, each joint swept in {SWEEP_STEP_DEG} degree steps) and none is accepted",
        candidates.len(),
        n = guess.len()
    );
    match first {
        Some(Ok(rule)) => {
            let mut e = InputError::from_core(source, rule);
            e.reason.push_str(&tried);
            Err(e)
        }
        Some(Err(_)) | None => {
            let residual = match first {
                Some(Err(r)) => r,
                _ => f64::NAN,
            };
            let (x, _) = experiment.motion.desired(0.0);
            Err(InputError::new(
                source,
                "initial.q0_deg",
                list(guess),
                format!(
                    "no posture near this guess puts the tool on x_d(0) = ({}) m{}: {residual:.3e} m left after 100 Newton steps{tried}; try another guess",
                    (0..experiment.robot.task().dim())
                        .map(|i| format!("{:.4}", x[i]))
                        .collect::<Vec<_>>()
                        .join(", "),
                    if experiment.contact.is_some() {
                        " with the pen on the paper"
                    } else {
                        ""
                    }
                ),
            ))
        }
    }
}

/// The spacing of the joint sweeps among the start postures tried (degrees).
const SWEEP_STEP_DEG: i32 = 30;

/// The start postures [`solve_start`] tries, in order (rad): the guess; the guess with joints
/// 2 to n flipped in sign, each subset (an elbow or a wrist on its other side: up to 2^(n-1) - 1
/// of them, for n up to 8); then each joint in turn swept over -165 to 165 degrees in
/// [`SWEEP_STEP_DEG`] steps, the others as guessed (the redundant joint's other choices).
fn seeds(guess: &[f64]) -> Vec<Vec<f64>> {
    let n = guess.len();
    let mut out = vec![guess.to_vec()];
    if (2..=8).contains(&n) {
        for mask in 1u32..(1 << (n - 1)) {
            let mut q = guess.to_vec();
            for (j, x) in q.iter_mut().enumerate().skip(1) {
                if mask & (1 << (j - 1)) != 0 {
                    *x = -*x;
                }
            }
            out.push(q);
        }
    }
    for j in 0..n {
        for k in (-165..=165).step_by(SWEEP_STEP_DEG as usize) {
            let mut q = guess.to_vec();
            q[j] = f64::from(k).to_radians();
            out.push(q);
        }
    }
    out
}

/// Every number of the contact (if any) finite: a start posture is looked for only then (the
/// experiment's validation names a field that is not).
fn contact_finite(experiment: &Experiment) -> bool {
    experiment.contact.is_none_or(|c| {
        [
            c.constraint.offset,
            c.lambda_d,
            c.force_gain,
            c.stabilization.omega,
            c.stabilization.zeta,
            c.lift.unwrap_or(0.0),
        ]
        .iter()
        .all(|x| x.is_finite())
            && c.constraint.normal.iter().all(|x| x.is_finite())
    })
}

/// With contact, a start posture off the paper: moved onto it with `project_q0`, else refused
/// with the distance and the nearest posture on it.
pub(super) fn start_on_paper(
    experiment: &mut Experiment,
    spec: &ExperimentSpec,
    source: &str,
) -> Result<(), InputError> {
    if experiment.q0.iter().any(|q| !q.is_finite()) || !contact_finite(experiment) {
        return Ok(()); // refused by validate, with the joint or the contact's field
    }
    let Some(phi) = experiment
        .start_constraint_value()
        .filter(|phi| phi.abs() > CONSTRAINT_TOLERANCE)
    else {
        return Ok(());
    };
    let projected = experiment.projected_start_posture();
    match (spec.initial.project_q0, projected) {
        (true, Some(q)) => {
            experiment.q0 = q;
            Ok(())
        }
        (_, projected) => {
            let offer = match projected {
                Some(q) => format!(
                    "; set initial.project_q0 = true to start from the nearest posture on it, q0_deg = {} (or initial.solve = \"nearest\" to put the pen on x_d(0) too)",
                    list(&q.iter().map(|x| x.to_degrees()).collect::<Vec<_>>())
                ),
                None => "; no posture on the paper was found near it".to_string(),
            };
            let mut e = taskilc::experiment::rules::off_the_paper(
                spec.initial.q0_deg.as_deref().unwrap_or_default(),
                phi,
            );
            e.reason.push_str(&offer);
            Err(InputError::from_core(source, e))
        }
    }
}
