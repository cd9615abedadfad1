//! The trial's sample grid t_k = k dt, k = 0..N-1, over the horizon T + hold.

/// The number of steps of length `dt` in `horizon` if it is a whole number (to a relative 1e-6)
/// and at least one, else `None`.
pub fn whole_steps(horizon: f64, dt: f64) -> Option<usize> {
    let steps = horizon / dt;
    ((steps - steps.round()).abs() <= 1e-6 * steps.max(1.0) && steps.round() >= 1.0)
        .then(|| steps.round() as usize)
}
