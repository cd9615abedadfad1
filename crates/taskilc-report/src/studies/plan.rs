//! What the studies are: each a question and the built-in experiments, with overrides, that
//! answer it ([`STUDIES`]): the five of an imperfect world, and three of the field's learning
//! laws.

/// One experiment of a study: a built-in experiment, with overrides.
#[derive(Clone, Copy, Debug)]
pub struct Variant {
    /// How the figure's key names it.
    pub label: &'static str,
    /// The built-in experiment.
    pub preset: &'static str,
    /// Overrides, `path=value`.
    pub set: &'static [&'static str],
}

/// A study: a question and the experiments that answer it.
#[derive(Clone, Copy, Debug)]
pub struct Study {
    /// Names its figure and its section.
    pub slug: &'static str,
    /// Heading.
    pub title: &'static str,
    /// What it asks.
    pub question: &'static str,
    /// Its experiments.
    pub variants: &'static [Variant],
    /// A second figure of another per-trial quantity, when the study is about it.
    pub second: Option<Quantity>,
}

/// A per-trial quantity a study draws besides the RMS error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The RMS change of the learned v from one sample to the next (N): its roughness.
    Roughness,
    /// The time an actuator spent saturated (s).
    Saturation,
}

const fn v(label: &'static str, preset: &'static str, set: &'static [&'static str]) -> Variant {
    Variant { label, preset, set }
}

/// The studies: five of an imperfect world, three of the field's learning laws.
pub const STUDIES: [Study; 8] = [
    Study {
        slug: "noise",
        title: "1. Measurement noise over 200 trials, with and without a Q-filter",
        question: "Does the error drift back up when the learning update integrates sensor noise trial after trial, and what does a zero-phase Q-filter change?",
        variants: &[
            v(
                "noiseless sensors",
                "noise",
                &["sensing.q_noise_deg=0", "sensing.qdot_noise_radps=0"],
            ),
            v("noisy sensors, plain D-type", "noise", &[]),
            v("noisy sensors, 10 Hz Q-filter", "noise-qfilter", &[]),
        ],
        second: Some(Quantity::Roughness),
    },
    Study {
        slug: "mismatch",
        title: "2. A 20 % heavier robot with joint friction",
        question: "How far does learning get when the plant is 20 % heavier than the model the damping is tuned on, and its joints have viscous and Coulomb friction?",
        variants: &[
            v("the model's robot", "lissajous", &["learning.trials=30"]),
            v("20 % heavier, friction", "mismatch-friction", &[]),
        ],
        second: None,
    },
    Study {
        slug: "rate",
        title: "3. A digital controller at 1000, 250 and 100 Hz",
        question: "What does sampling the controller cost: which gains stay stable, and how fast does learning converge at each rate?",
        variants: &[
            v("1 kHz, paper gains", "rate-1000", &[]),
            v("250 Hz, paper gains", "rate-1000", &["control.rate_hz=250"]),
            v(
                "1 kHz, slow gains",
                "rate-slow-gains",
                &["control.rate_hz=1000"],
            ),
            v(
                "250 Hz, slow gains",
                "rate-slow-gains",
                &["control.rate_hz=250"],
            ),
            v("100 Hz, slow gains", "rate-slow-gains", &[]),
        ],
        second: None,
    },
    Study {
        slug: "reset",
        title: "4. Reset errors",
        question: "What floor does a start posture that differs from trial to trial set on the error learning can reach?",
        variants: &[
            v("exact reset", "lissajous", &["learning.trials=40"]),
            v(
                "0.05 deg per joint",
                "reset-errors",
                &["trials.reset_error_deg=0.05"],
            ),
            v("0.2 deg per joint", "reset-errors", &[]),
        ],
        second: None,
    },
    Study {
        slug: "saturation",
        title: "5. Torque saturation",
        question: "What happens when the learned motion asks for more torque than the actuators have?",
        variants: &[
            v("unlimited torque", "lissajous", &["learning.trials=30"]),
            v("saturating at 1.0, 0.5, 0.1, 0.02 N m", "saturation", &[]),
        ],
        second: Some(Quantity::Saturation),
    },
    Study {
        slug: "laws",
        title: "6. The field's learning laws on the Lissajous figure",
        question: "How fast does each of the field's standard learning laws learn the paper's Lissajous figure in task space, through the Jacobian's transpose and with no inverse kinematics, and which of them fall every trial?",
        variants: &[
            v("D-type (eq. 3)", "lissajous", &[]),
            v(
                "PD, phi_p = 20",
                "lissajous",
                &["learning.law=PD", "learning.phi_p=20"],
            ),
            v("norm-optimal", "lissajous", &["learning.law=norm-optimal"]),
            v(
                "gradient, beta auto",
                "lissajous",
                &["learning.law=gradient"],
            ),
            v(
                "inverse, 20 LSQR iterations",
                "lissajous",
                &["learning.law=inverse"],
            ),
            v(
                "inverse, 100 LSQR iterations",
                "lissajous",
                &["learning.law=inverse", "learning.iterations=100"],
            ),
        ],
        second: None,
    },
    Study {
        slug: "laws-pen",
        title: "7. The learning laws on the hand-writing circle, the pressing force learned too",
        question: "Do the model-based laws carry over to the hand-writing robot, whose pen is held on the paper by a constraint and whose pressing force is learned by eq. 27 alongside?",
        variants: &[
            v("D-type (eq. 3)", "handwriting-circle", &[]),
            v(
                "norm-optimal",
                "handwriting-circle",
                &["learning.law=norm-optimal"],
            ),
            v(
                "gradient, beta auto",
                "handwriting-circle",
                &["learning.law=gradient"],
            ),
            v(
                "inverse, 20 LSQR iterations",
                "handwriting-circle",
                &["learning.law=inverse"],
            ),
        ],
        second: None,
    },
    Study {
        slug: "inverse",
        title: "8. The inverse-model law where the model is wrong",
        question: "The inverse law trusts the nominal model: what do sensor noise, a heavier plant and a lighter one, both with friction, do to it, and what does Tikhonov's regularisation buy?",
        variants: &[
            v("noise, D-type (eq. 3)", "noise", &["learning.trials=40"]),
            v(
                "noise, inverse, alpha = 0",
                "noise",
                &[
                    "learning.trials=40",
                    "learning.law=inverse",
                    "learning.iterations=100",
                ],
            ),
            v(
                "noise, inverse, alpha = 1e-4",
                "noise",
                &[
                    "learning.trials=40",
                    "learning.law=inverse",
                    "learning.iterations=100",
                    "learning.regularization=1e-4",
                ],
            ),
            v(
                "1.2 x heavier, friction, inverse, alpha = 0",
                "mismatch-friction",
                &["learning.law=inverse", "learning.iterations=100"],
            ),
            v(
                "0.3 x lighter, friction, D-type",
                "mismatch-friction",
                &["plant.mass_scale=0.3"],
            ),
            v(
                "0.3 x lighter, friction, inverse, alpha = 0",
                "mismatch-friction",
                &[
                    "plant.mass_scale=0.3",
                    "learning.law=inverse",
                    "learning.iterations=100",
                ],
            ),
            v(
                "0.3 x lighter, friction, inverse, alpha = 1e-5",
                "mismatch-friction",
                &[
                    "plant.mass_scale=0.3",
                    "learning.law=inverse",
                    "learning.iterations=100",
                    "learning.regularization=1e-5",
                ],
            ),
        ],
        second: Some(Quantity::Roughness),
    },
];

/// The second figure's stem of a study, if it has one.
pub fn second_stem(study: &Study) -> Option<String> {
    study.second.map(|q| match q {
        Quantity::Roughness => format!("{}-roughness", study.slug),
        Quantity::Saturation => format!("{}-saturated", study.slug),
    })
}
