//! Seeded random numbers for the imperfect world: sensor noise, reset errors, disturbance
//! torques. Reproducible by construction: every random signal is drawn from its own stream,
//! named by the experiment's seed, what it is for ([`Stream`]) and an index (the trial), so
//! that the same file and seed give the same numbers whatever else the experiment contains.
//!
//! The generator is xoshiro256++ (Blackman and Vigna, "Scrambled linear pseudorandom number
//! generators", 2021), its state filled by SplitMix64 from the stream's key; normal deviates
//! come from the ziggurat method (Marsaglia and Tsang, J. Stat. Softw. 5(8), 2000, in the
//! 128-layer form of Doornik, "An improved ziggurat method to generate normal random samples",
//! 2005): one 64-bit draw for about 97 % of the deviates. No dependency, no allocation; the
//! ziggurat's tables are computed once per process.

/// What a random stream is for: each has its own sequence for the same seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stream {
    /// Joint angle noise of the sensors.
    Sensing,
    /// Joint speed noise of the sensors (its own stream: turning one noise on leaves the
    /// other's draws as they were).
    SpeedSensing,
    /// A parameter sweep's random draws (index: the Monte Carlo sample).
    Sweep,
    /// The start posture's error at each trial's reset.
    Reset,
    /// The disturbance torque that repeats every trial (index 0 for every trial).
    RepeatingTorque,
    /// The disturbance torque drawn anew for each trial.
    RandomTorque,
}

impl Stream {
    fn id(self) -> u64 {
        match self {
            Self::Sensing => 1,
            Self::Reset => 2,
            Self::RepeatingTorque => 3,
            Self::RandomTorque => 4,
            Self::SpeedSensing => 5,
            Self::Sweep => 6,
        }
    }
}

/// One step of SplitMix64 (Steele, Lea and Flood 2014): the seeding generator.
fn splitmix64(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A xoshiro256++ generator with a ziggurat normal sampler.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    s: [u64; 4],
}

/// Layers of the ziggurat.
const LAYERS: usize = 128;
/// Where the base layer's tail starts, and the area of each layer (Doornik 2005).
const ZIG_R: f64 = 3.442619855899;
const ZIG_V: f64 = 9.91256303526217e-3;

/// The ziggurat's layer edges x_i and their ratios x_{i+1} / x_i.
struct Ziggurat {
    x: [f64; LAYERS + 1],
    ratio: [f64; LAYERS],
}

fn ziggurat() -> &'static Ziggurat {
    static TABLES: std::sync::OnceLock<Ziggurat> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let f = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; LAYERS + 1];
        x[0] = ZIG_V / f(ZIG_R);
        x[1] = ZIG_R;
        for i in 2..LAYERS {
            x[i] = (-2.0 * (ZIG_V / x[i - 1] + f(x[i - 1])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        let mut ratio = [0.0; LAYERS];
        for i in 0..LAYERS {
            ratio[i] = x[i + 1] / x[i];
        }
        Ziggurat { x, ratio }
    })
}

impl Rng {
    /// The stream `stream` of experiment seed `seed`, at `index` (a trial number, or 0).
    pub fn new(seed: u64, stream: Stream, index: u64) -> Self {
        // mix the three parts through SplitMix64 so that neighbouring keys are unrelated
        let mut key = seed;
        let a = splitmix64(&mut key);
        let mut key = a ^ stream.id().wrapping_mul(0xD1B5_4A32_D192_ED03);
        let b = splitmix64(&mut key);
        let mut key = b ^ index.wrapping_mul(0xA24B_AED4_963E_E407);
        let s = [
            splitmix64(&mut key),
            splitmix64(&mut key),
            splitmix64(&mut key),
            splitmix64(&mut key),
        ];
        Self::from_state(s)
    }

    /// A generator with the raw state `s` (not all zero), as in the reference implementation.
    pub fn from_state(s: [u64; 4]) -> Self {
        Self { s }
    }

    /// The next 64 random bits (xoshiro256++).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform deviate in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (mean 0, variance 1), by the ziggurat.
    pub fn normal(&mut self) -> f64 {
        let z = ziggurat();
        loop {
            let bits = self.next_u64();
            // the layer from the low 7 bits, a uniform in (-1, 1) from the top 53
            let i = (bits & (LAYERS as u64 - 1)) as usize;
            let u = 2.0 * ((bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)) - 1.0;
            if u.abs() < z.ratio[i] {
                return u * z.x[i];
            }
            if i == 0 {
                // the tail beyond R (Marsaglia 1964); 1 - uniform lies in (0, 1]
                loop {
                    let x = (1.0 - self.uniform()).ln() / ZIG_R;
                    let y = (1.0 - self.uniform()).ln();
                    if -2.0 * y >= x * x {
                        return if u < 0.0 { x - ZIG_R } else { ZIG_R - x };
                    }
                }
            }
            // the wedge between layer i's rectangle and the density
            let x = u * z.x[i];
            let f0 = (-0.5 * (z.x[i] * z.x[i] - x * x)).exp();
            let f1 = (-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x)).exp();
            if f1 + self.uniform() * (f0 - f1) < 1.0 {
                return x;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro256plusplus_matches_the_reference_algorithm() {
        // the reference C code's first outputs from the state {1, 2, 3, 4}
        let mut r = Rng::from_state([1, 2, 3, 4]);
        assert_eq!(r.next_u64(), 41943041);
        assert_eq!(r.next_u64(), 58720359);
        assert_eq!(r.next_u64(), 3588806011781223);
    }

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let draw = |seed, stream, index| {
            let mut r = Rng::new(seed, stream, index);
            (0..4).map(|_| r.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(draw(7, Stream::Sensing, 3), draw(7, Stream::Sensing, 3));
        assert_ne!(draw(7, Stream::Sensing, 3), draw(7, Stream::Sensing, 4));
        assert_ne!(draw(7, Stream::Sensing, 3), draw(7, Stream::Reset, 3));
        assert_ne!(draw(7, Stream::Sensing, 3), draw(8, Stream::Sensing, 3));
    }

    #[test]
    fn normal_deviates_have_mean_zero_and_variance_one() {
        // n = 200 000: the sample mean has standard error 1/sqrt(n) = 2.2e-3 and the sample
        // variance sqrt(2/n) = 3.2e-3; 5 standard errors fail by chance with odds below 1e-6
        let n = 200_000;
        let mut r = Rng::new(42, Stream::Sensing, 1);
        let z: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = (1.0 / n as f64).sqrt();
        assert!(mean.abs() < 5.0 * se, "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "variance {var}"
        );
        // the tails: P(|z| > 3) = 2.70e-3
        let tail = z.iter().filter(|x| x.abs() > 3.0).count() as f64 / n as f64;
        assert!(
            (tail - 2.70e-3).abs() < 5.0 * (2.70e-3 / n as f64).sqrt(),
            "tail {tail}"
        );
        // uniforms: mean 1/2, variance 1/12
        let u: Vec<f64> = (0..n).map(|_| r.uniform()).collect();
        let um = u.iter().sum::<f64>() / n as f64;
        assert!(
            (um - 0.5).abs() < 5.0 * (1.0 / 12.0 / n as f64).sqrt(),
            "mean {um}"
        );
        assert!(u.iter().all(|x| (0.0..1.0).contains(x)));
    }
}
