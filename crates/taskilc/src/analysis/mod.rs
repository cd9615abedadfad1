//! Section II's theory made computable: the ideal motion q_d(t) and input v_d(t) the learning
//! converges to, and per-trial checks of the convergence argument ([`ideal`]); the convergence
//! certificate of an experiment's learning on its linearised trial ([`certificate`]).

pub mod certificate;
pub mod ideal;
