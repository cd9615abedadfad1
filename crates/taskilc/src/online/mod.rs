//! The learning law on a physical robot: the controller a torque loop ticks with the measured
//! joint state ([`controller`], eq. 2 / eq. 26), and the learning update between trials from
//! the trial's log ([`logs`], eq. 3 / eq. 23 / eq. 27), exactly as the simulator's learner
//! would.

pub mod controller;
pub mod logs;
