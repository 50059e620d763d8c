//! The planner's per-revolution problem solved in its dual: five multipliers instead of one
//! variable per (bin, normal) column.
//!
//! The planner asks for fractions x of its columns (bin, candidate normal) that minimise
//!
//! 1/2 |A x - b|² + c sum(x) + delta/2 |x|²   subject to  x >= 0,  sum over a bin's x <= cap_b,
//!
//! with A the weighted (and scaled) sensitivities, five rows, and delta a tiny regularisation
//! that makes the problem strictly convex. Its Lagrange dual in the five multipliers lambda of
//! z = A x - b is smooth and strongly convex (Boyd & Vandenberghe, *Convex Optimization*,
//! ch. 5):
//!
//! phi(lambda) = 1/2 |lambda|² + lambda . b - sum_j (q_j x_j + delta/2 x_j²),
//! q = c + A^T lambda,  x(lambda) = Proj_X(-q / delta),
//!
//! whose gradient is lambda - (A x(lambda) - b) and whose generalised Hessian is
//! I + A J A^T / delta, with J the Jacobian of the projection onto the product of the bins'
//! capped simplices (identity on the bin's positive fractions, minus their mean when the bin is
//! full). A semismooth Newton method with a backtracking line search finds the minimiser in a
//! few steps, each costing one pass over the columns and a 5 x 5 Cholesky solve; at the optimum
//! z = lambda and x is the primal solution. The projection gives exact zeros and exactly full
//! bins, so the profile needs no polish; a bin's fractions are spread over the columns that
//! tie for the lowest reduced cost q_j, which is where the optimum is not unique.

use nalgebra::{Matrix5, Vector5};

/// The regularisation delta, in the problem's scaled units (columns of order 1): small
/// enough that it moves the optimum's residual by well under a millimetre, large enough that
/// the fractions, which move by (change of lambda) / delta, are resolved to 1e-7 at double
/// precision.
pub(crate) const DELTA: f64 = 1e-9;

/// Newton iterations before giving up (the caller then falls back to an interior-point
/// solver).
const MAX_ITER: usize = 200;

/// Newton iterations of a warm start taken straight at [`DELTA`] before it gives way to the
/// continuation (from the multipliers of the same problem one revolution or one correction
/// earlier, it converges in 2-5 steps; measured on the SSO's closed loop).
const WARM_ITER: usize = 30;

/// The columns of one problem, grouped by bin.
pub(crate) struct Problem<'a> {
    /// Scaled sensitivities, one per column.
    pub a: &'a [[f64; 5]],
    /// The column ranges of each bin: `bins[k] = (start, end, cap)`.
    pub bins: &'a [(usize, usize, f64)],
    /// Scaled target.
    pub b: [f64; 5],
    /// Price per unit fraction (the same for every column).
    pub c: f64,
}

/// Buffers of [`evaluate`]: the positive values of a bin (for [`michelot_tau`]) and, for
/// every bin of the last evaluation, whether it was full.
#[derive(Default)]
struct Work {
    v: Vec<f64>,
    full: Vec<bool>,
    /// A bin's (v_j, r_j, free) along a line ([`first_breakpoint`]).
    vr: Vec<(f64, f64, bool)>,
}

/// The fractions at `lambda` (written into `x`), and phi and its gradient there; also the
/// generalised Hessian when `hess` is given (and [`hessian`] gives the same from `x` and
/// `work.full` afterwards).
#[expect(
    clippy::needless_range_loop,
    reason = "a bin's columns and fractions are indexed together"
)]
fn evaluate(
    p: &Problem,
    delta: f64,
    lambda: &Vector5<f64>,
    x: &mut [f64],
    work: &mut Work,
    hess: Option<&mut Matrix5<f64>>,
) -> (f64, Vector5<f64>) {
    let Work {
        v: scratch,
        full: fulls,
        ..
    } = work;
    fulls.clear();
    let mut ax = Vector5::zeros();
    let mut inner = 0.0;
    let mut h = Matrix5::identity();
    let want_h = hess.is_some();
    for &(s, e, cap) in p.bins {
        // v_j = -q_j / delta; the projection onto {x >= 0, sum x <= cap}.
        scratch.clear();
        let mut pos_sum = 0.0;
        for j in s..e {
            let q = p.c + dot(&p.a[j], lambda);
            let v = -q / delta;
            x[j] = v;
            if v > 0.0 {
                pos_sum += v;
                scratch.push(v);
            }
        }
        let tau = if pos_sum <= cap {
            0.0
        } else {
            michelot_tau(scratch, pos_sum, cap)
        };
        let full = pos_sum > cap;
        fulls.push(full);
        let mut sum_a = Vector5::zeros();
        let mut n_free = 0usize;
        // v - tau loses the digits of v (of order 1 / delta): a full bin's fractions are
        // rescaled to sum to its capacity exactly (one column alone is then exactly full).
        let mut sum_x = 0.0;
        if full {
            for j in s..e {
                sum_x += (x[j] - tau).max(0.0);
            }
        }
        let rescale = if full && sum_x > 0.0 {
            cap / sum_x
        } else {
            1.0
        };
        for j in s..e {
            let v = x[j];
            let xi = (v - tau).max(0.0) * rescale;
            x[j] = xi;
            if xi > 0.0 {
                let q = -v * delta;
                inner += q * xi + 0.5 * delta * xi * xi;
                let aj = Vector5::from(p.a[j]);
                ax += aj * xi;
                if want_h {
                    h += aj * aj.transpose() / delta;
                    sum_a += aj;
                    n_free += 1;
                }
            }
        }
        if want_h && full && n_free > 0 {
            h -= sum_a * sum_a.transpose() / (delta * n_free as f64);
        }
    }
    let bv = Vector5::from(p.b);
    let phi = 0.5 * lambda.norm_squared() + lambda.dot(&bv) - inner;
    if let Some(out) = hess {
        *out = h;
    }
    (phi, lambda + bv - ax)
}

/// The generalised Hessian that [`evaluate`] gives, from the fractions `x` and the bins'
/// `full` flags it left: the same sums in the same order, so the same numbers bit for bit,
/// without the projection (a pass over the free columns only).
fn hessian(p: &Problem, delta: f64, x: &[f64], full: &[bool]) -> Matrix5<f64> {
    let mut h = Matrix5::identity();
    for (&(s, e, _), &bin_full) in p.bins.iter().zip(full) {
        let mut sum_a = Vector5::zeros();
        let mut n_free = 0usize;
        for (aj, &xi) in p.a[s..e].iter().zip(&x[s..e]) {
            if xi > 0.0 {
                let aj = Vector5::from(*aj);
                h += aj * aj.transpose() / delta;
                sum_a += aj;
                n_free += 1;
            }
        }
        if bin_full && n_free > 0 {
            h -= sum_a * sum_a.transpose() / (delta * n_free as f64);
        }
    }
    h
}

/// The tau with sum max(v - tau, 0) = cap over the positive values `v` (whose sum `sum`
/// exceeds `cap`), by Michelot's method (Condat, "Fast projection onto the simplex and the
/// l1 ball", Math. Program. 158, 2016, sec. 2): tau = (sum of the kept values - cap) / their
/// number, dropping the values at or below tau until none is; tau only grows, so it ends in
/// at most as many passes as values, in practice a few. No sort: a bin of the closed loop
/// has some 65 columns, and sorting them was a sixth of the loop's time. `v` is reordered.
fn michelot_tau(v: &mut Vec<f64>, sum: f64, cap: f64) -> f64 {
    let mut tau = (sum - cap) / v.len() as f64;
    loop {
        let before = v.len();
        v.retain(|&x| x > tau);
        if v.len() == before || v.is_empty() {
            return tau;
        }
        // Summed afresh (not by subtraction): the values are of order 1 / delta.
        tau = (v.iter().sum::<f64>() - cap) / v.len() as f64;
    }
}

fn dot(a: &[f64; 5], l: &Vector5<f64>) -> f64 {
    a[0] * l[0] + a[1] * l[1] + a[2] * l[2] + a[3] * l[3] + a[4] * l[4]
}

/// Newton's method for one delta from `lambda`, at most `max_iter` steps; the number of
/// iterations, or None.
#[expect(
    clippy::too_many_arguments,
    reason = "the problem, the stage's delta and stopping rule, and its buffers"
)]
fn newton(
    p: &Problem,
    delta: f64,
    lambda: &mut Vector5<f64>,
    x: &mut [f64],
    trial: &mut [f64],
    work: &mut Work,
    tol: f64,
    max_iter: usize,
) -> Option<usize> {
    let mut h = Matrix5::zeros();
    let (mut phi, mut g) = evaluate(p, delta, lambda, x, work, Some(&mut h));
    let mut t_last: f64 = 1.0;
    for it in 0..max_iter {
        if g.norm() <= tol {
            return Some(it);
        }
        let d = h.cholesky()?.solve(&(-g));
        let slope = g.dot(&d);
        if slope.is_nan() || slope >= 0.0 {
            return None;
        }
        // Armijo backtracking by halves (with room for round-off once phi has converged to
        // its last digits). phi is convex along d, and piecewise quadratic: its pieces end
        // where a column's fraction reaches or leaves zero or a bin fills or empties, and
        // up to the first such breakpoint the Newton model is exact. At the final delta the
        // curvature jumps there by some 1 / delta, so the steps that pass the test end just
        // past it (a window of some 1e-4 of the step): halving from a trial step only
        // closes in on the breakpoint, and a column took many Newton steps to come in. So
        // at the final delta the first trial is the full step when no breakpoint comes
        // before it, else a step just past the first breakpoint ([`first_breakpoint`],
        // [`PAST`]): a column switches at every step. At the continuation's larger deltas
        // the curvature jumps little, the steps that pass cross many breakpoints, and the
        // search starts at twice the last step and doubles while the test passes (the
        // largest power of two that passes, in a few trials).
        let armijo =
            |t: f64, phi_c: f64| phi_c <= phi + 1e-4 * t * slope + 1e-15 * (1.0 + phi.abs());
        let stiff = delta <= DELTA;
        let mut t = if stiff {
            let t_b = first_breakpoint(p, delta, lambda, &d, x, work);
            if t_b < 1.0 {
                (t_b * (1.0 + PAST)).min(1.0)
            } else {
                1.0
            }
        } else {
            (2.0 * t_last).min(1.0)
        };
        let mut accepted = false;
        let mut trials = 0;
        // phi and its gradient at the last point evaluated into `trial`, if it is the step
        // taken (`at_step`): then the next point's fractions are there already.
        let mut last = (0.0, Vector5::zeros());
        let mut at_step = false;
        while trials < 40 {
            trials += 1;
            last = evaluate(p, delta, &(*lambda + d * t), trial, work, None);
            if armijo(t, last.0) {
                accepted = true;
                at_step = true;
                break;
            }
            t *= 0.5;
        }
        if accepted && trials == 1 && !stiff {
            while t < 1.0 {
                let up = 2.0 * t;
                let at_up = evaluate(p, delta, &(*lambda + d * up), trial, work, None);
                if !armijo(up, at_up.0) {
                    at_step = false;
                    break;
                }
                t = up;
                last = at_up;
            }
        }
        if !accepted {
            return None;
        }
        *lambda += d * t;
        t_last = t;
        if at_step {
            // The same point as the trial's (lambda + d t, the same sum bit for bit): its
            // phi, gradient and fractions, and the Hessian from them.
            (phi, g) = last;
            x.copy_from_slice(trial);
            h = hessian(p, delta, x, &work.full);
        } else {
            (phi, g) = evaluate(p, delta, lambda, x, work, Some(&mut h));
        }
    }
    None
}

/// How far past the first breakpoint [`newton`]'s first trial steps, relative to its
/// distance: well inside the window past it that passes the sufficient-decrease test (some
/// 1e-4 of the step at the final delta), and far enough that the column it switches is on
/// (or off) at the new point despite round-off.
const PAST: f64 = 1e-6;

/// Breakpoints nearer than this (in units of Newton's full step) are not counted: a column
/// at its switch already (to round-off) is not one to step past.
const T_MIN: f64 = 1e-12;

/// The first t > [`T_MIN`] at which the projection's pieces change along lambda + t d
/// (a column's fraction reaching or leaving zero, a bin filling or emptying), from the
/// fractions `x` and the bins' flags `work.full` at lambda; infinity if none.
///
/// Along the line a column's unprojected value is v_j(t) = v_j + t r_j with
/// v_j = -(c + a_j . lambda) / delta and r_j = -(a_j . d) / delta; a full bin's threshold
/// over its free columns F is tau(t) = (sum_F v_j(t) - cap) / |F|. Each breakpoint is a
/// ratio of a difference of such values to a difference of their rates, so both are kept
/// multiplied by delta (which leaves the ratios as they are).
fn first_breakpoint(
    p: &Problem,
    delta: f64,
    lambda: &Vector5<f64>,
    d: &Vector5<f64>,
    x: &[f64],
    work: &mut Work,
) -> f64 {
    let mut t_b = f64::INFINITY;
    let mut consider = |t: f64| {
        if t > T_MIN && t < t_b {
            t_b = t;
        }
    };
    let vr = &mut work.vr;
    for (&(s, e, cap), &full) in p.bins.iter().zip(&work.full) {
        let cap = cap * delta;
        vr.clear();
        let (mut sum_v, mut sum_r, mut n_free) = (0.0, 0.0, 0usize);
        for (aj, &xj) in p.a[s..e].iter().zip(&x[s..e]) {
            let (v, r) = (-(p.c + dot(aj, lambda)), -dot(aj, d));
            if xj > 0.0 {
                sum_v += v;
                sum_r += r;
                n_free += 1;
            }
            vr.push((v, r, xj > 0.0));
        }
        let (tau, r_tau) = if full && n_free > 0 {
            ((sum_v - cap) / n_free as f64, sum_r / n_free as f64)
        } else {
            (0.0, 0.0)
        };
        for &(v, r, free) in vr.iter() {
            let r = r - r_tau;
            if (free && r < 0.0) || (!free && r > 0.0) {
                consider((tau - v) / r);
            }
        }
        if full {
            if tau > 0.0 && r_tau < 0.0 {
                consider(-tau / r_tau);
            }
        } else if sum_r > 0.0 {
            consider((cap - sum_v) / sum_r);
        }
    }
    t_b
}

/// From `start`, Newton's method at `delta`, then at delta / 10 and so on down to
/// [`DELTA`] (each stage from the last one's multipliers), each stage at most `max_iter`
/// steps; the multipliers at [`DELTA`] (with `x` the fractions there), or None.
#[expect(
    clippy::too_many_arguments,
    reason = "the problem, the continuation's start and stopping rule, and its buffers"
)]
fn continuation(
    p: &Problem,
    start: Vector5<f64>,
    mut delta: f64,
    max_iter: usize,
    tol: f64,
    x: &mut [f64],
    trial: &mut [f64],
    work: &mut Work,
) -> Option<Vector5<f64>> {
    let bv = Vector5::from(p.b);
    let mut lambda = start;
    loop {
        let stage_tol = if delta <= DELTA {
            tol
        } else {
            1e-6 * (1.0 + bv.norm())
        };
        newton(p, delta, &mut lambda, x, trial, work, stage_tol, max_iter)?;
        if delta <= DELTA {
            return Some(lambda);
        }
        delta = if delta * 0.1 < 1.5 * DELTA {
            DELTA
        } else {
            delta * 0.1
        };
    }
}

/// Columns per bin that a warm start's restricted problem keeps (the lowest reduced costs
/// at the warm multipliers; see [`solve`]).
const KEEP_PER_BIN: usize = 8;

/// The columns of `p` that a warm start at `lambda` keeps: in each bin those with a
/// negative reduced cost q_j = c + a_j . lambda (the ones with fractions there) and the
/// [`KEEP_PER_BIN`] lowest; their indices, in order, written into `keep` (`q` holds a bin's
/// reduced costs).
///
/// The cut is the bin's [`KEEP_PER_BIN`]-th lowest reduced cost in `total_cmp`'s order
/// (an order statistic, the same whichever way it is found), here by insertion into the
/// sorted list of the lowest so far; the columns at or below it are then read in order, so
/// that no sort is needed (the bins are in order too).
fn warm_columns(p: &Problem, lambda: &Vector5<f64>, keep: &mut Vec<usize>, q: &mut Vec<f64>) {
    keep.clear();
    for &(s, e, _) in p.bins {
        q.clear();
        q.extend((s..e).map(|j| p.c + dot(&p.a[j], lambda)));
        if q.len() > KEEP_PER_BIN {
            let mut low = [f64::INFINITY; KEEP_PER_BIN];
            let mut n_low = 0;
            // From the bin's last column: a bin's reduced costs mostly fall along its
            // candidates, so from that end few of them enter the list.
            for &v in q.iter().rev() {
                if n_low == KEEP_PER_BIN && v.total_cmp(&low[KEEP_PER_BIN - 1]).is_ge() {
                    continue;
                }
                // Insert v into low[..n_low] (sorted), dropping the largest when full.
                let mut i = n_low.min(KEEP_PER_BIN - 1);
                while i > 0 && v.total_cmp(&low[i - 1]).is_lt() {
                    low[i] = low[i - 1];
                    i -= 1;
                }
                low[i] = v;
                n_low = (n_low + 1).min(KEEP_PER_BIN);
            }
            let cut = low[KEEP_PER_BIN - 1];
            keep.extend(
                q.iter()
                    .zip(s..e)
                    .filter(|(v, _)| **v <= cut || **v < 0.0)
                    .map(|(_, j)| j),
            );
        } else {
            keep.extend(s..e);
        }
    }
}

/// The fractions minimising the problem, and the multipliers at the optimum; None if
/// Newton's method does not converge.
///
/// Newton's method on phi takes tiny steps when delta is tiny and far from the optimum (the
/// Hessian at a point is stiff in directions where the active set is about to change), so
/// delta is lowered from 1 to [`DELTA`] by factors of 10, each solve starting from the last
/// one's multipliers (a continuation); each stage then needs a few steps. From `warm`
/// multipliers (the same problem's, a little changed) Newton's method is first tried at
/// [`DELTA`] directly, for at most [`WARM_ITER`] steps; then the continuation's last stages
/// from there; then the whole continuation. Every path stops at the same test of the
/// gradient, so the answer is the same optimum to that tolerance.
///
/// A warm start on many columns first solves the problem restricted to the columns likely
/// to fly ([`warm_columns`]: a few per bin, where the closed loop's bins have some 65), and
/// takes its multipliers when the whole problem's gradient there passes the same test:
/// every column left out then has a fraction of zero at those multipliers (its v_j is at or
/// below its bin's threshold), so the whole problem's fractions and gradient are the
/// restricted one's. Otherwise Newton's method goes on over every column from there.
pub(crate) fn solve(p: &Problem, warm: Option<[f64; 5]>) -> Option<(Vec<f64>, [f64; 5])> {
    let n = p.a.len();
    let mut x = vec![0.0; n];
    // Newton's trial points over every column, needed only when the restricted solve below
    // does not settle the problem (made then).
    let mut trial = Vec::new();
    // The buffers hold one bin's columns at most: made to that size here, so that the
    // iterations allocate nothing.
    let widest = p.bins.iter().map(|&(s, e, _)| e - s).max().unwrap_or(0);
    let mut work = Work {
        v: Vec::with_capacity(widest),
        full: Vec::with_capacity(p.bins.len()),
        vr: Vec::with_capacity(widest),
    };
    let bv = Vector5::from(p.b);
    // The fractions move by (change of lambda) / delta, so at double precision the gradient
    // lambda - (A x - b) is resolved to about 1e-16 / delta (measured: it stalls at 5e-10).
    let tol = 1e-8 * (1.0 + bv.norm());
    // From multipliers near the answer (the last solve's), the last stage, or the last
    // stages, suffice.
    if let Some(w) = warm {
        let w = Vector5::from(w);
        if w.iter().all(|v| v.is_finite()) {
            let mut start = w;
            if n > 2 * KEEP_PER_BIN * p.bins.len() {
                let mut keep = Vec::with_capacity(n);
                warm_columns(p, &w, &mut keep, &mut work.v);
                let a: Vec<[f64; 5]> = keep.iter().map(|&j| p.a[j]).collect();
                let mut bins = Vec::with_capacity(p.bins.len());
                let mut k = 0;
                for &(s, e, cap) in p.bins {
                    let k0 = k;
                    while k < keep.len() && keep[k] < e {
                        debug_assert!(keep[k] >= s);
                        k += 1;
                    }
                    if k > k0 {
                        bins.push((k0, k, cap));
                    }
                }
                let sub = Problem {
                    a: &a,
                    bins: &bins,
                    b: p.b,
                    c: p.c,
                };
                let m = a.len();
                let (mut xs, mut ts) = (vec![0.0; m], vec![0.0; m]);
                if let Some(l) =
                    continuation(&sub, w, DELTA, WARM_ITER, tol, &mut xs, &mut ts, &mut work)
                {
                    let (_, g) = evaluate(p, DELTA, &l, &mut x, &mut work, None);
                    if g.norm() <= tol {
                        return Some((x, l.into()));
                    }
                    start = l;
                }
            }
            trial.resize(n, 0.0);
            for (delta, max_iter) in [(DELTA, WARM_ITER), (1e3 * DELTA, MAX_ITER)] {
                if let Some(l) = continuation(
                    p, start, delta, max_iter, tol, &mut x, &mut trial, &mut work,
                ) {
                    return Some((x, l.into()));
                }
            }
        }
    }
    trial.resize(n, 0.0);
    let l = continuation(p, -bv, 1.0, MAX_ITER, tol, &mut x, &mut trial, &mut work)?;
    Some((x, l.into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Michelot's tau against the definition: sum max(v - tau, 0) = cap, checked directly,
    /// on values spread over six orders of magnitude (a deterministic sequence).
    #[test]
    fn michelot_tau_meets_the_capacity() {
        for n in [1usize, 2, 5, 65, 300] {
            let v: Vec<f64> = (0..n)
                .map(|j| 10f64.powf(6.0 * ((j * 7919 % 1000) as f64 / 1000.0)))
                .collect();
            let sum: f64 = v.iter().sum();
            for cap in [1e-3 * sum, 0.5 * sum, 0.999 * sum] {
                let tau = michelot_tau(&mut v.clone(), sum, cap);
                let got: f64 = v.iter().map(|x| (x - tau).max(0.0)).sum();
                assert!(
                    tau > 0.0 && (got - cap).abs() <= 1e-9 * sum,
                    "{n} {cap}: {got}"
                );
            }
        }
    }

    /// A bin: its columns' range and its cap.
    type Bin = (usize, usize, f64);

    /// A deterministic pseudo-random problem's columns and bins for the tests below: 5 bins of
    /// 12 columns, whose caps range from 0.5 to 1e3 so that some bins fill and some do not.
    fn five_bins_of_twelve(rnd: &mut impl FnMut() -> f64) -> (Vec<[f64; 5]>, Vec<Bin>) {
        let a = (0..60).map(|_| std::array::from_fn(|_| rnd())).collect();
        let bins = (0..5)
            .map(|k| (12 * k, 12 * (k + 1), [20.0, 0.5, 100.0, 2.0, 1e3][k]))
            .collect();
        (a, bins)
    }

    /// The Hessian rebuilt from the fractions and the bins' flags ([`hessian`]) against the
    /// one [`evaluate`] assembles during its projection (the computation it stands in for),
    /// bit for bit, at multipliers that leave some bins full and some not, on deterministic
    /// pseudo-random problems of 5 bins of 12 columns.
    #[test]
    fn the_hessian_from_the_fractions_is_evaluates() {
        let mut rnd = crate::control::test_uniform(7);
        let (a, bins) = five_bins_of_twelve(&mut rnd);
        let p = Problem {
            a: &a,
            bins: &bins,
            b: [0.3, -0.2, 0.1, 0.4, 0.0],
            c: 1e-12,
        };
        let mut work = Work::default();
        let (mut x, mut full_seen, mut free_seen) = (vec![0.0; 60], false, false);
        for k in 0..20 {
            let lambda = Vector5::from_fn(|_, _| 1e-9 * rnd() * (k % 4 + 1) as f64);
            let mut h = Matrix5::zeros();
            evaluate(&p, DELTA, &lambda, &mut x, &mut work, Some(&mut h));
            full_seen |= work.full.iter().any(|f| *f);
            free_seen |= work.full.iter().any(|f| !*f) && x.iter().any(|v| *v > 0.0);
            assert_eq!(hessian(&p, DELTA, &x, &work.full), h, "{k}");
        }
        assert!(full_seen && free_seen, "{full_seen} {free_seen}");
    }

    /// The first breakpoint along a line ([`first_breakpoint`]) against the projection
    /// itself ([`evaluate`], which the line search steps with): which columns have a
    /// fraction and which bins are full must be as at t = 0 just before the breakpoint
    /// (at t_b (1 - 1e-8)) and differ just after it (at t_b (1 + 1e-6)), on deterministic
    /// pseudo-random problems of 5 bins of 12 columns at multipliers that leave some bins
    /// full and some not, along random directions; and with no breakpoint (infinity) the
    /// pattern holds out to a far step.
    #[test]
    fn the_first_breakpoint_is_where_the_projection_changes() {
        let mut rnd = crate::control::test_uniform(99);
        let (a, bins) = five_bins_of_twelve(&mut rnd);
        let p = Problem {
            a: &a,
            bins: &bins,
            b: [0.3, -0.2, 0.1, 0.4, 0.0],
            c: 1e-12,
        };
        let mut work = Work::default();
        let mut x = vec![0.0; 60];
        let mut pattern = |l: &Vector5<f64>, work: &mut Work| -> (Vec<bool>, Vec<bool>) {
            evaluate(&p, DELTA, l, &mut x, work, None);
            (x.iter().map(|v| *v > 0.0).collect(), work.full.clone())
        };
        let (mut finite, mut full_seen) = (0, false);
        for k in 0..200 {
            let lambda = Vector5::from_fn(|_, _| 1e-9 * rnd() * (k % 4 + 1) as f64);
            let d = Vector5::from_fn(|_, _| 1e-9 * rnd());
            let at0 = pattern(&lambda, &mut work);
            full_seen |= at0.1.iter().any(|f| *f);
            let mut x0 = vec![0.0; 60];
            evaluate(&p, DELTA, &lambda, &mut x0, &mut work, None);
            let t_b = first_breakpoint(&p, DELTA, &lambda, &d, &x0, &mut work);
            if t_b.is_finite() {
                finite += 1;
                let before = pattern(&(lambda + d * (t_b * (1.0 - 1e-8))), &mut work);
                let after = pattern(&(lambda + d * (t_b * (1.0 + 1e-6))), &mut work);
                assert_eq!(before, at0, "{k}: changed before t_b = {t_b}");
                assert_ne!(after, at0, "{k}: unchanged after t_b = {t_b}");
            } else {
                assert_eq!(pattern(&(lambda + d * 1e3), &mut work), at0, "{k}");
            }
        }
        assert!(finite > 150 && full_seen, "{finite} {full_seen}");
    }

    /// A brute-force check on a tiny problem: two bins of two columns in 5 rows; the optimum
    /// found by projected gradient descent run to convergence (an independent method).
    #[test]
    fn matches_projected_gradient_on_a_small_problem() {
        let a = [
            [1.0, 0.2, 0.0, 0.1, 0.0],
            [0.3, 1.0, 0.2, 0.0, 0.0],
            [0.0, 0.1, 1.0, 0.3, 0.2],
            [0.2, 0.0, 0.4, 1.0, 0.1],
        ];
        let bins = [(0, 2, 1.0), (2, 4, 0.7)];
        for b in [
            [0.5, 0.4, 0.3, 0.2, 0.1],
            [3.0, 3.0, 3.0, 3.0, 3.0],
            [-1.0, 0.2, 0.3, -0.2, 0.0],
        ] {
            let p = Problem {
                a: &a,
                bins: &bins,
                b,
                c: 1e-3,
            };
            let (x, _) = solve(&p, None).unwrap();
            let (xw, _) = solve(&p, Some([0.1; 5])).unwrap();
            // Projected gradient with a step 1 / L.
            let mut y = vec![0.0; 4];
            let obj = |y: &[f64]| {
                let mut z = [0.0; 5];
                for (j, yj) in y.iter().enumerate() {
                    for e in 0..5 {
                        z[e] += a[j][e] * yj;
                    }
                }
                let r: f64 = (0..5).map(|e| (z[e] - b[e]).powi(2)).sum();
                0.5 * r + 1e-3 * y.iter().sum::<f64>()
            };
            for _ in 0..200_000 {
                let mut z = [0.0; 5];
                for (j, yj) in y.iter().enumerate() {
                    for e in 0..5 {
                        z[e] += a[j][e] * yj;
                    }
                }
                let grad: Vec<f64> = (0..4)
                    .map(|j| (0..5).map(|e| a[j][e] * (z[e] - b[e])).sum::<f64>() + 1e-3)
                    .collect();
                for &(s, e, cap) in &bins {
                    let mut v: Vec<f64> = (s..e).map(|j| y[j] - 0.2 * grad[j]).collect();
                    for vi in &mut v {
                        *vi = vi.max(0.0);
                    }
                    let sum: f64 = v.iter().sum();
                    if sum > cap {
                        // Bisection for tau.
                        let (mut lo, mut hi) = (0.0, v.iter().cloned().fold(0.0, f64::max));
                        for _ in 0..100 {
                            let m = 0.5 * (lo + hi);
                            let s2: f64 = v.iter().map(|vi| (vi - m).max(0.0)).sum();
                            if s2 > cap { lo = m } else { hi = m }
                        }
                        for vi in &mut v {
                            *vi = (*vi - hi).max(0.0);
                        }
                    }
                    for (k, j) in (s..e).enumerate() {
                        y[j] = v[k];
                    }
                }
            }
            assert!(
                (obj(&x) - obj(&y)).abs() < 1e-8,
                "{b:?}: {} vs {} {x:?} {y:?}",
                obj(&x),
                obj(&y)
            );
            // From other multipliers (a warm start) to the same optimum.
            assert!((obj(&xw) - obj(&x)).abs() < 1e-9);
            for &(s, e, cap) in &bins {
                assert!(x[s..e].iter().all(|v| *v >= 0.0));
                assert!(x[s..e].iter().sum::<f64>() <= cap + 1e-12);
            }
        }
    }

    /// The kept columns ([`warm_columns`]: the cut found by insertion, the columns read in
    /// order) against the code it replaced (each bin's reduced costs partitioned by
    /// `select_nth_unstable_by`, the cut read at the K-th place, the kept indices sorted),
    /// on deterministic pseudo-random bins of 1 to 70 columns whose reduced costs repeat
    /// (ties at the cut), change sign and include -0.0 and +0.0: the same indices.
    #[test]
    fn the_kept_columns_are_the_replaced_selections() {
        let reference = |p: &Problem, lambda: &Vector5<f64>| -> Vec<usize> {
            let mut keep = Vec::new();
            let mut q: Vec<(f64, usize)> = Vec::new();
            for &(s, e, _) in p.bins {
                q.clear();
                q.extend((s..e).map(|j| (p.c + dot(&p.a[j], lambda), j)));
                if q.len() > KEEP_PER_BIN {
                    q.select_nth_unstable_by(KEEP_PER_BIN - 1, |a, b| a.0.total_cmp(&b.0));
                    let cut = q[KEEP_PER_BIN - 1].0;
                    keep.extend(
                        q.iter()
                            .filter(|(v, _)| *v <= cut || *v < 0.0)
                            .map(|(_, j)| *j),
                    );
                } else {
                    keep.extend(q.iter().map(|(_, j)| *j));
                }
            }
            keep.sort_unstable();
            keep
        };
        let mut rnd = crate::control::test_uniform(11);
        let (mut keep, mut q) = (Vec::new(), Vec::new());
        for case in 0..200 {
            let nb = 1 + case % 5;
            let mut bins = Vec::new();
            let mut a: Vec<[f64; 5]> = Vec::new();
            for _ in 0..nb {
                let len = 1 + ((rnd() + 1.0) * 35.0) as usize;
                let s = a.len();
                for _ in 0..len {
                    // A few distinct values (ties), zeros of both signs, and both signs.
                    let v = match ((rnd() + 1.0) * 6.0) as usize {
                        0 => 0.0,
                        1 => -0.0,
                        k => (k as f64 - 3.5) * 0.25,
                    };
                    // With the other entries -0.0 and a price of -0.0, a column of v = -0.0
                    // has the reduced cost -0.0 (and one of v = 0.0, +0.0).
                    a.push([v, -0.0, -0.0, -0.0, -0.0]);
                }
                bins.push((s, a.len(), 1.0));
            }
            let p = Problem {
                a: &a,
                bins: &bins,
                b: [0.0; 5],
                c: if case % 3 == 0 { -0.0 } else { 0.1 * rnd() },
            };
            let lambda = Vector5::new(1.5 + rnd(), 1.0, 1.0, 1.0, 1.0);
            warm_columns(&p, &lambda, &mut keep, &mut q);
            assert_eq!(keep, reference(&p, &lambda), "case {case}");
        }
    }

    /// A warm start on many columns, which solves first on the columns its multipliers
    /// keep ([`warm_columns`]), against the cold continuation over every column (another
    /// path to the optimum, started from nothing): the same objective and multipliers, on
    /// deterministic pseudo-random problems of 6 bins of 40 columns, warm-started from the
    /// optimum of a problem with a target moved by some percent (as one correction pass or
    /// revolution starts from the last).
    #[test]
    fn a_warm_start_on_the_kept_columns_gives_the_cold_optimum() {
        let (bins_n, per) = (6, 40);
        let mut rnd = crate::control::test_uniform(42);
        let a: Vec<[f64; 5]> = (0..bins_n * per)
            .map(|_| std::array::from_fn(|_| rnd()))
            .collect();
        let bins: Vec<(usize, usize, f64)> = (0..bins_n)
            .map(|k| (k * per, (k + 1) * per, if k % 2 == 0 { 1.0 } else { 0.6 }))
            .collect();
        let objective = |x: &[f64], b: &[f64; 5], c: f64| {
            let mut z = [0.0; 5];
            for (aj, xj) in a.iter().zip(x) {
                for e in 0..5 {
                    z[e] += aj[e] * xj;
                }
            }
            let r: f64 = (0..5).map(|e| (z[e] - b[e]).powi(2)).sum();
            0.5 * r + c * x.iter().sum::<f64>() + 0.5 * DELTA * x.iter().map(|v| v * v).sum::<f64>()
        };
        for (k, b) in [
            [0.5, 0.4, 0.3, 0.2, 0.1],
            [2.0, -1.0, 1.5, 0.5, -0.5],
            [-1.0, 0.2, 0.3, -0.2, 0.0],
        ]
        .into_iter()
        .enumerate()
        {
            let c = 1e-3 * (k + 1) as f64;
            let moved = b.map(|v| 1.03 * v + 0.01);
            let before = Problem {
                a: &a,
                bins: &bins,
                b: moved,
                c,
            };
            let (_, warm) = solve(&before, None).unwrap();
            let p = Problem {
                a: &a,
                bins: &bins,
                b,
                c,
            };
            let mut kept = Vec::new();
            warm_columns(&p, &Vector5::from(warm), &mut kept, &mut Vec::new());
            assert!(kept.len() < a.len() / 2, "{} kept", kept.len());
            let (cold, l_cold) = solve(&p, None).unwrap();
            let (hot, l_hot) = solve(&p, Some(warm)).unwrap();
            let (fc, fh) = (objective(&cold, &b, c), objective(&hot, &b, c));
            assert!(
                (fc - fh).abs() <= 1e-10 * (1.0 + fc.abs()),
                "{k}: {fc} vs {fh}"
            );
            for e in 0..5 {
                assert!(
                    (l_cold[e] - l_hot[e]).abs() <= 1e-7,
                    "{k}: {l_cold:?} vs {l_hot:?}"
                );
            }
            for &(s, e, cap) in &bins {
                assert!(hot[s..e].iter().all(|v| *v >= 0.0));
                assert!(hot[s..e].iter().sum::<f64>() <= cap + 1e-12);
            }
        }
    }
}
