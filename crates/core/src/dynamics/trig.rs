//! sin and cos of one argument together, inlined, for the Gauss kernel's hot loop.
//!
//! The right-hand side of the Gauss equations needs sin and cos of i and of u (and of Omega
//! with a sail) at every evaluation; the C library's `sincos` (an out-of-line call with its
//! own range checks) was about 40 % of the kernel's instructions. [`sin_cos`] is the classic
//! fdlibm construction (Sun Microsystems' `k_sin.c`, `k_cos.c` and the medium-size branch of
//! `e_rem_pio2.c`, as in FreeBSD's libm; Muller, *Elementary Functions*, 3rd ed., sec. 11.2 for
//! the Cody-Waite reduction):
//!
//! - reduction: n = nearest integer to x 2/pi, x - n pi/2 = y0 + y1 (a double-double) with
//!   pi/2 split into 33-bit parts so that every product n * part is exact for |n| < 2^20;
//! - the kernels: minimax polynomials of degree 13 (sin) and 14 (cos) on [-pi/4, pi/4]
//!   that take the tail y1 into account, each within 1 ulp;
//! - the quadrant n mod 4 picks and signs the two results.
//!
//! Both results are within 1 ulp of the exact values (the tests check this against the C
//! library, which is correctly rounded in practice, over many arguments); where they are not
//! the C library's bit for bit they differ by one unit in the last place. Arguments of
//! magnitude 2^20 pi/2 (about 1.6e6 rad, 260,000 revolutions of u) or more, and non-finite
//! ones, go to the C library.

// fdlibm's constants, with all their published digits.
#![allow(clippy::excessive_precision)]

/// 2/pi.
const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// The first 33 bits of pi/2.
const PIO2_1: f64 = 1.57079632673412561417e+00;
/// The second 33 bits of pi/2.
const PIO2_2: f64 = 6.07710050630396597660e-11;
/// pi/2 - (PIO2_1 + PIO2_2).
const PIO2_2T: f64 = 2.02226624879595063154e-21;

const S1: f64 = -1.66666666666666324348e-01;
const S2: f64 = 8.33333333332248946124e-03;
const S3: f64 = -1.98412698298579493134e-04;
const S4: f64 = 2.75573137070700676789e-06;
const S5: f64 = -2.50507602534068634195e-08;
const S6: f64 = 1.58969099521155010221e-10;

const C1: f64 = 4.16666666666666019037e-02;
const C2: f64 = -1.38888888888741095749e-03;
const C3: f64 = 2.48015872894767294178e-05;
const C4: f64 = -2.75573143513906633035e-07;
const C5: f64 = 2.08757232129817482790e-09;
const C6: f64 = -1.13596475577881948265e-11;

/// 1.5 * 2^52: adding and subtracting it rounds a double of magnitude < 2^51 to the nearest
/// integer (ties to even) without a call (the portable x86-64 target has no `roundsd`).
const ROUND: f64 = 6_755_399_441_055_744.0;

/// Largest |x| reduced here: |n| < 2^20 keeps n * PIO2_1 and n * PIO2_2 exact.
const MAX_REDUCED: f64 = 1.647e6;

/// sin of y0 + y1, |y0 + y1| <= pi/4 (fdlibm `__kernel_sin` with its tail).
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos of y0 + y1, |y0 + y1| <= pi/4 (FreeBSD's `__kernel_cos`).
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// The C library's sin and cos, out of line: LLVM treats its sin and cos as free of side
/// effects and would otherwise compute them ahead of the branch that needs them.
#[cold]
#[inline(never)]
fn outside(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// (sin x, cos x) within 1 ulp each; see the module's documentation.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Written so that NaN goes to the C library too.
    if x.abs() >= MAX_REDUCED || x.is_nan() {
        return outside(x);
    }
    if x.abs() <= std::f64::consts::FRAC_PI_4 {
        return (kernel_sin(x, 0.0), kernel_cos(x, 0.0));
    }
    let t = x * INV_PIO2 + ROUND;
    let n = t - ROUND;
    // The low bits of t hold n (two's complement within the mantissa).
    let quadrant = t.to_bits() & 3;
    // x - n pi/2 as y0 + y1: fdlibm's medium case with its second iteration always taken,
    // each product n * PIO2_k exact.
    let t = x - n * PIO2_1;
    let w = n * PIO2_2;
    let r = t - w;
    let w = n * PIO2_2T - ((t - r) - w);
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let s = kernel_sin(y0, y1);
    let c = kernel_cos(y0, y1);
    match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    /// Distance in units in the last place between two doubles of the same sign.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        if a.signum() != b.signum() {
            return u64::MAX;
        }
        a.abs().to_bits().abs_diff(b.abs().to_bits())
    }

    /// Against the C library's sin and cos (correctly rounded in practice, an independent
    /// implementation): within 1 ulp everywhere on a dense sweep of the Gauss kernel's
    /// arguments (inclinations, u over 2,000 revolutions, Omega), and identical on most.
    #[test]
    fn within_one_ulp_of_the_c_library() {
        let mut worst = 0u64;
        let mut same = 0usize;
        let n = 2_000_000usize;
        for j in 0..n {
            // Spread over [-12600, 12600] rad with an irrational stride.
            let x = (j as f64 * 0.618_033_988_749_894_9 - 0.5 * n as f64 * 0.618_033_988_749_894_9)
                * 0.020_2;
            let (s, c) = sin_cos(x);
            let (se, ce) = x.sin_cos();
            // Near a zero the relative error is what 1 ulp bounds; compare there too.
            let e = ulps(s, se).max(ulps(c, ce));
            worst = worst.max(e);
            if e == 0 {
                same += 1;
            }
        }
        assert!(worst <= 1, "worst error {worst} ulp");
        assert!(same as f64 > 0.9 * n as f64, "only {same} of {n} identical");
    }

    /// At and around the quadrant boundaries and the node passages u = 2 pi k, where the
    /// reduction cancels most: within 1 ulp of the C library, and the exact zeros and ones.
    #[test]
    fn quadrant_boundaries_and_small_arguments() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for k in -4000i32..4000 {
            let base = f64::from(k) * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, -3e-13, 0.0, 3e-13, 1e-9, 1e-3, 0.3, 0.785] {
                let x = base + d;
                let (s, c) = sin_cos(x);
                let (se, ce) = x.sin_cos();
                assert!(
                    ulps(s, se) <= 1 && ulps(c, ce) <= 1,
                    "x = {x:e}: ({s:e}, {c:e}) against ({se:e}, {ce:e})"
                );
            }
        }
        for x in [1e-300, 1e-20, 1e-8, 0.1, std::f64::consts::FRAC_PI_4, -0.5] {
            let (s, c) = sin_cos(x);
            assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "x = {x:e}");
        }
    }

    /// Large and non-finite arguments go to the C library unchanged.
    #[test]
    fn large_and_non_finite_arguments() {
        for x in [2e6, -1e10, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
