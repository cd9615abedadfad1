//! Notation: the paper's symbols, their names in code, in experiment files and trial CSVs, and in
//! the Python module and the C ABI. SI units throughout; degrees only where a person types or
//! reads an angle (`q0_deg`).
//!
//! | symbol | meaning | unit | in code | in files and CSVs | in Python and C |
//! |---|---|---|---|---|---|
//! | t, T | time; duration of the motion, after which x_d(T) is held | s | `t`, `motion.duration()` | `t`, `motion.duration_s` | `Trial.t` |
//! | dt, N | the grid step and the samples per trial, t_k = k dt | s, 1 | `dt`, `samples()` | `simulation.dt_s` | |
//! | h | one RK4 step, dt / substeps (the variable `h` in code means only this; h(q, q̇) in formulas is the bias torques below) | s | `h` (`sim::rk4`), `Substeps` | `simulation.substeps` | |
//! | x | endpoint (task) position | m | `x` | `x`, `y` | `Trial.x` |
//! | x_d | desired endpoint position | m | `x_d` | `x_d`, `y_d` | `Trial.x_d` |
//! | ẋ, ẋ_d | endpoint velocity and desired velocity | m/s | `xdot`, `xdot_d` | `xdot`, `ydot` | `Trial.xdot` |
//! | Δx, Δẋ | x − x_d and ẋ − ẋ_d | m, m/s | `dx`, `dx_dot` | | |
//! | q, q̇, q̈ | relative joint angles, velocities, accelerations | rad, rad/s, rad/s² | `q`, `qdot` (fields of `State` and `TrialRecord`), `qddot` | `q1..qn`, `qdot1..qdotn`, `initial.q0_deg` | `Trial.q`, `Trial.qdot` |
//! | τ, τ_f, τ_d | the torque applied to the plant: u with friction and disturbances (imperfect world) | N m | `tau`, `tau_f`, `dist` (`sim/imperfect_world.rs`), `Friction::torque` | | |
//! | u | joint torques of eq. 2 (eq. 26 with contact) | N m | `u` (`TrialRecord::u`, `Controller::torque`'s output) | `u1..un` | `Trial.u`, `Controller.torque()`; C `taskilc_controller_torque(.., u)` |
//! | H(q) | inertia (mass) matrix of eq. 1 | kg m² | `RobotData::mass`, `mass` | `mass_matrix` (inspect) | `Robot.mass_matrix` |
//! | h(q, q̇) | bias torques: Coriolis, centrifugal and gravity, `(½ Ḣ + S) q̇ + g(q)` | N m | `dynamics::bias_torques`, `bias` | `bias_torque` (inspect) | `Robot.bias_torque` |
//! | g(q) | gravity torques | N m | `gravity` | | |
//! | J(q) | task Jacobian ∂x/∂q | m/rad | `RobotData::jac`, `jac` | `jacobian` (inspect) | `Robot.jacobian` |
//! | C | joint damping diag(c_i), eq. 21 | N m s | `FeedbackLaw::damping`, `Damping` | `control.damping_nms` | |
//! | k, ζ_0, ζ_1 | task stiffness, eq. 21's and eq. 2's damping factors | N/m, 1, 1 | `TaskGains::{k, zeta0, zeta1}` | `control.k_npm`, `zeta0`, `zeta1` | |
//! | v_n | learned task-space feedforward of trial n (eq. 3) | N | `v`, `Learner::feedforward` | `v_x`, `v_y` (trial CSV, feedforward file) | `Trial.v`, `Learner.feedforward`; C `taskilc_controller_set_feedforward(.., v, ..)` |
//! | Φ, Ψ | learning gains of eqs. 3 and 23 (capital: gains) | N s/m, N/m | `DType::phi`, `PiType::{phi, psi}`, `LearningLaw::phi()` | `learning.phi`, `learning.psi` | |
//! | 2 ζ_1 √k | the upper end of Appendix A's condition 0 < Φ < 2 ζ_1 √k | N s/m | `learning::convergence::phi_bound`, `Experiment::condition_holds` | `phi_bound`, `condition_holds` (inspect, summary.json) | |
//! | λ_max(J H⁻¹ Jᵀ) | the task's mobility, which bounds a sampled update's Φ | 1/kg | `learning::convergence::mobility`, `LearningLimit` | `learning_limit` (summary.json) | |
//! | T_c | a digital controller's period | s | `LinearLoop::period_s`, `Controller::period_s` | `control.rate_hz` (its inverse) | |
//! | A_d, Γ | the sampled loop's state transition exp(A T_c) and its held input's matrix | 1, s²/(kg m²) | `transition`, `gamma` (`control::digital`) | `digital_loop` (summary.json) | |
//! | φ(q) | the constraint, eq. 25: the pen's height above the paper (lower case: a function of q) | m | `PointOnPlane::phi`, `ContactState::phi`, `TrialRecord::phi` | `pen_height_m`; `contact.phi_m` (inspect) | `Trial.pen_height_m` |
//! | A = ∂φ/∂q | constraint gradient | m/rad | `a` | `constraint_gradient` (inspect) | |
//! | λ, λ_d | contact force (Lagrange multiplier of eq. 24), desired pressing force | N | `lambda`, `lambda_d` | `lambda_n` (trial CSV, log), `contact.lambda_d_n` | `Trial.lambda_n`, `Trial.lambda_d_n` |
//! | Λ | force learning gain of eq. 27 | 1 | `ForceLearning::gain` | `contact.force_gain` | |
//! | σ_n | learned force correction of trial n (eq. 27) | N | `sigma` (record, learner), `force_correction()` (learner, controller) | `force_correction_n` (trial CSV, feedforward file; an older file's `sigma` is read) | `Trial.force_correction_n`; C `taskilc_controller_set_feedforward(.., force_correction_n)` |
//! | σ | path parameter in [0, 1], advanced by the timing law (eqs. 20, 29) | 1 | `Timing::eval`, `Path::point(sigma)` | | |
//! | w = 2π σ | the angle parameter of eqs. 19 and 28 | rad | `w` | | |
//!
//! Two names stay overloaded only where the context fixes them: `phi` is the constraint φ(q)
//! everywhere except the learning gain's `phi()` and `learning.phi` (Φ), and `sigma` is σ_n in
//! records and learners, the path parameter σ in [`crate::motion::trajectory`]. The inertia
//! matrix is `mass`, never `h`; a link's angle in its plane is `angle`. The scratch data of the
//! algorithms on one robot is [`RobotData`](crate::RobotData) (Pinocchio's `Data`; the robot
//! itself is the model, [`Robot`](crate::Robot)); "workspace" is left to the reachable set. The
//! imperfect world is `imperfect` (`sim/imperfect_world.rs`); a physical robot is `online`.
