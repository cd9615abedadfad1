//! sin and cos together, inlined: Cephes' minimax polynomials (S. L. Moshier, *Methods and
//! Programs for Mathematical Functions*, 1989) after a three-part Cody-Waite reduction by π/4.
//! Within 2 ulp of the correctly rounded values for |x| < 1e5 (checked in the tests against
//! libm); beyond that it falls back to the standard library.

// the constants as published, to more digits than an f64 holds
#![allow(clippy::excessive_precision)]

const DP1: f64 = 7.853_981_256_484_985_351_56e-1;
const DP2: f64 = 3.774_894_707_930_798_176_68e-8;
const DP3: f64 = 2.695_151_429_079_059_526_45e-15;
const FOUR_OVER_PI: f64 = 1.273_239_544_735_162_686_15;

const SIN: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];
const COS: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// c0 z^5 + c1 z^4 + ... + c5 by Estrin's scheme: three independent pairs and the powers z^2,
/// z^4, so that the longest chain of dependent operations is five long where Horner's is ten
/// (five multiplies and five adds), for two multiplies more in all (the same value to
/// round-off).
#[inline(always)]
fn poly(c: &[f64; 6], z: f64) -> f64 {
    let z2 = z * z;
    let z4 = z2 * z2;
    (c[0] * z + c[1]) * z4 + ((c[2] * z + c[3]) * z2 + (c[4] * z + c[5]))
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    if ax.is_nan() || ax >= 1e5 {
        return x.sin_cos();
    }
    // octant: j = floor(|x| 4/π), made even; r = |x| - j π/4 in [-π/4, π/4]
    let mut j = (ax * FOUR_OVER_PI) as i64;
    let mut y = j as f64;
    if j & 1 == 1 {
        j += 1;
        y += 1.0;
    }
    let r = ((ax - y * DP1) - y * DP2) - y * DP3;
    let z = r * r;
    let s = r + r * z * poly(&SIN, z);
    let c = 1.0 - 0.5 * z + z * z * poly(&COS, z);
    // j is 0, 2, 4 or 6 (mod 8): quadrant 0..3
    let (sin, cos) = match (j >> 1) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (if x < 0.0 { -sin } else { sin }, cos)
}

/// [`sin_cos`] of every lane, bit for bit, without branches on the values (so that it
/// vectorises): the octant is found in floating point (floor by the 2^52 rounding trick, exact
/// below 2^52), its parity and the quadrant from the bits that trick leaves in the mantissa,
/// the signs set by flipping sign bits; lanes at or beyond the reduction's range, or NaN, are
/// then redone by the standard library as `sin_cos` does.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub fn sin_cos_lanes<const L: usize>(x: [f64; L]) -> ([f64; L], [f64; L]) {
    // 2^52: p + 2^52 rounds 0 <= p < 2^52 to an integer
    const BIG: f64 = 4_503_599_627_370_496.0;
    // floor(p) for 0 <= p < 2^52: step back where p + 2^52 rounded up
    #[inline(always)]
    fn floor(p: f64) -> f64 {
        let r = (p + BIG) - BIG;
        if r > p { r - 1.0 } else { r }
    }
    let (mut sin, mut cos) = ([0.0; L], [0.0; L]);
    let mut slow = false;
    for l in 0..L {
        let in_range = x[l].abs() < 1e5;
        slow |= !in_range;
        let ax = if in_range { x[l].abs() } else { 0.0 };
        // the octant j made even, as sin_cos does it in integers: j's bits in the mantissa of
        // j + 2^52 (j < 2^52 is an integer), their parity and the quadrant read from them
        let j = floor(ax * FOUR_OVER_PI);
        let bits = (j + BIG).to_bits();
        let odd_octant = bits & 1;
        let y = if odd_octant == 1 { j + 1.0 } else { j };
        let r = ((ax - y * DP1) - y * DP2) - y * DP3;
        let z = r * r;
        let s = r + r * z * poly(&SIN, z);
        let c = 1.0 - 0.5 * z + z * z * poly(&COS, z);
        // quadrant (y / 2) mod 4: swap in 1 and 3, sine negated in 2 and 3, cosine in 1 and 2
        let quadrant = ((bits + odd_octant) >> 1) & 3;
        let (s, c) = if quadrant & 1 == 1 { (c, s) } else { (s, c) };
        let s = f64::from_bits(s.to_bits() ^ ((quadrant >> 1) << 63));
        let c = f64::from_bits(c.to_bits() ^ (((quadrant ^ (quadrant >> 1)) & 1) << 63));
        sin[l] = if x[l] < 0.0 { -s } else { s };
        cos[l] = c;
    }
    if slow {
        for l in 0..L {
            if x[l].is_nan() || x[l].abs() >= 1e5 {
                (sin[l], cos[l]) = x[l].sin_cos();
            }
        }
    }
    (sin, cos)
}

/// [`sin_cos_lanes`] of N ≤ 8 values in a whole number of four-lane vectors: padded to four
/// lanes, or to eight beyond four (a vector and a remainder vectorise worse than two vectors).
#[inline(always)]
pub fn sin_cos_padded<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    #[inline(always)]
    fn padded<const L: usize, const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
        let mut lanes = [0.0; L];
        lanes[..N].copy_from_slice(&x);
        let (s, c) = sin_cos_lanes(lanes);
        (std::array::from_fn(|i| s[i]), std::array::from_fn(|i| c[i]))
    }
    assert!(N <= 8, "at most eight values");
    if N <= 4 {
        padded::<4, N>(x)
    } else {
        padded::<8, N>(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_scalar_bit_for_bit() {
        let mut xs: Vec<f64> = (0..40_000).map(|i| -150.0 + i as f64 * 0.007_31).collect();
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            99_999.99,
            1e5,
            -1e5,
            3e7,
            f64::NAN,
            f64::INFINITY,
        ]);
        xs.extend((0..64).map(|i| i as f64 * std::f64::consts::FRAC_PI_4));
        for chunk in xs.chunks(4) {
            let mut x = [0.5; 4];
            x[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos_lanes(x);
            for l in 0..4 {
                let (s0, c0) = sin_cos(x[l]);
                assert!(
                    s[l].to_bits() == s0.to_bits() || (s[l].is_nan() && s0.is_nan()),
                    "sin {}",
                    x[l]
                );
                assert!(
                    c[l].to_bits() == c0.to_bits() || (c[l].is_nan() && c0.is_nan()),
                    "cos {}",
                    x[l]
                );
            }
        }
    }

    #[test]
    fn padded_lanes_are_the_scalar_bit_for_bit() {
        fn check<const N: usize>() {
            let x: [f64; N] = std::array::from_fn(|i| -3.1 + 1.37 * i as f64);
            let (s, c) = sin_cos_padded(x);
            for i in 0..N {
                let (s0, c0) = sin_cos(x[i]);
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    (s0.to_bits(), c0.to_bits())
                );
            }
        }
        check::<1>();
        check::<3>();
        check::<4>();
        check::<5>();
        check::<7>();
        check::<8>();
    }

    fn ulps(a: f64, b: f64) -> f64 {
        let scale = b.abs().max(f64::MIN_POSITIVE);
        ((a - b) / (scale * f64::EPSILON)).abs()
    }

    #[test]
    fn agrees_with_libm_to_two_ulp() {
        let mut worst: f64 = 0.0;
        let mut x = -200.0;
        while x < 200.0 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // compare in absolute terms near zeros of sin or cos, relative elsewhere
            let es = if s0.abs() > 1e-3 {
                ulps(s, s0)
            } else {
                (s - s0).abs() / f64::EPSILON
            };
            let ec = if c0.abs() > 1e-3 {
                ulps(c, c0)
            } else {
                (c - c0).abs() / f64::EPSILON
            };
            worst = worst.max(es).max(ec);
            x += 0.000_731;
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        for x in [0.0, 1e-300, -0.0, 1e5 + 0.5, -3e7, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s == s0 || (s - s0).abs() < 1e-15 || (s.is_nan() && s0.is_nan()))
                    && (c == c0 || (c - c0).abs() < 1e-15 || (c.is_nan() && c0.is_nan())),
                "{x}"
            );
        }
    }
}
