//! Notation: the paper's symbols, their names in code, in experiment files and in the trial CSVs.
//! SI units throughout; degrees only where a person types or reads an angle (`q0_deg`).
//!
//! | symbol | meaning | unit | in code | in files and CSVs |
//! |---|---|---|---|---|
//! | t, T | time; duration of the motion, after which x_d(T) is held | s | `t`, `motion.duration()` | `t`, `motion.duration_s` |
//! | x | endpoint (task) position | m | `x` | `x`, `y` |
//! | x_d | desired endpoint position | m | `x_d` | `x_d`, `y_d` |
//! | ẋ, ẋ_d | endpoint velocity and desired velocity | m/s | `xdot`, `xdot_d` | `xdot`, `ydot` |
//! | Δx, Δẋ | x − x_d and ẋ − ẋ_d | m, m/s | `dx`, `dx_dot` | |
//! | q, q̇, q̈ | relative joint angles, velocities, accelerations | rad, rad/s, rad/s² | `q`, `qdot` (fields of `State` and `TrialRecord`), `qddot` | `q1..qn`, `qdot1..qdotn`, `initial.q0_deg` |
//! | u | joint torques of eq. 2 (eq. 26 with contact) | N m | `u` | `u1..un` |
//! | H(q) | inertia (mass) matrix of eq. 1 | kg m² | `Workspace::mass`, `mass` in the kernels | `mass_matrix` (inspect) |
//! | h(q, q̇) | bias torques: Coriolis, centrifugal and gravity, `(½ Ḣ + S) q̇ + g(q)` | N m | `dynamics::bias_torques` | `bias_torque` (inspect) |
//! | g(q) | gravity torques | N m | `gravity` | |
//! | J(q) | task Jacobian ∂x/∂q | m/rad | `Workspace::jac`, `jac` | `jacobian` (inspect) |
//! | C | joint damping diag(c_i), eq. 21 | N m s | `FeedbackLaw::damping` | `control.damping_nms` |
//! | k, ζ_0, ζ_1 | task stiffness, eq. 21's and eq. 2's damping factors | N/m, 1, 1 | `TaskGains::{k, zeta0, zeta1}` | `control.k_npm`, `zeta0`, `zeta1` |
//! | v_n | learned task-space feedforward of trial n (eq. 3) | N | `v`, `Learner::feedforward` | `v_x`, `v_y` |
//! | Φ, Ψ | learning gains of eqs. 3 and 23 (capital: gains) | N s/m, N/m | `DType::phi`, `PiType::{phi, psi}`, `LearningLaw::phi()` | `learning.phi`, `learning.psi` |
//! | φ(q) | the constraint, eq. 25: the pen's height above the paper (lower case: a function of q) | m | `PointOnPlane::phi`, `ContactState::phi`, `TrialRecord::phi` | `pen_height_m` |
//! | A = ∂φ/∂q | constraint gradient | m/rad | `a` | `constraint_gradient` (inspect) |
//! | λ, λ_d | contact force (Lagrange multiplier of eq. 24), desired pressing force | N | `lambda`, `lambda_d` | `lambda_n`, `contact.lambda_d_n` |
//! | Λ | force learning gain of eq. 27 | 1 | `ForceLearning::gain` | `contact.force_gain` |
//! | σ_n | learned force correction of trial n (eq. 27) | N | `sigma` (record, learner) | `force_correction_n` |
//! | σ | path parameter in [0, 1], advanced by the timing law (eqs. 20, 29) | 1 | `Timing::eval`, `Path::point(sigma)` | |
//! | w = 2π σ | the angle parameter of eqs. 19 and 28 | rad | `w` | |
//!
//! Two names stay overloaded only where the context fixes them: `phi` is the constraint φ(q)
//! everywhere except the learning gain's `phi()` and `learning.phi` (Φ), and `sigma` is σ_n in
//! records and learners, the path parameter σ in [`crate::motion::trajectory`]. Inside the fused kernels
//! the inertia matrix is `mass`, never `h`, and a link's angle in its plane is `angle`.
