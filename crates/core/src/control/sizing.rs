//! The requirement's linear programme (see [`crate::control::requirement`]): the smallest
//! peak per-bin sum of the sail's y = (A/m0) x that meets a target, its rows built once here
//! for both users, the requirement maps and the sail each closed-loop plan needs
//! ([`smallest_sail_on`], on the loop's own columns and target). Its own module, below the
//! planner and the requirement, so that neither imports the other.
//!
//! The LP is solved by the dense simplex method of `control/simplex.rs`, and by Clarabel's
//! interior-point method (an LP is its QP with P = 0) when that stops without an answer it
//! can vouch for.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSettingsBuilderError, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverError, SolverStatus, ZeroConeT,
};

use crate::control::simplex::{Outcome, Row, solve, solve_with_duals};
use crate::environment::shared_error::Shared;

/// One LP column: its bin and its per-revolution change at A/m0 = 1 m²/kg.
pub(crate) type Column = (usize, [f64; 5]);

/// How the LP holds an element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Hold {
    /// Not at all.
    Free,
    /// Exactly.
    Exact,
    /// Within the tolerance.
    Within,
}

/// Why the LP has no answer: both solvers stopped without one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum LpError {
    /// Clarabel refused the LP's settings.
    #[error("the LP's settings are refused: {0}")]
    Settings(Shared<DefaultSettingsBuilderError>),
    /// Clarabel refused the LP's data.
    #[error("the LP could not be set up: {0}")]
    Setup(Shared<SolverError>),
    /// Clarabel stopped without a solution or a certificate of infeasibility.
    #[error("the LP stopped with status {status}")]
    Solver {
        /// Clarabel's status.
        status: String,
    },
}

/// The LP in the simplex method's dense form: rows `a` (row-major, `kind.len()` rows of
/// `cols + 1` variables: y, then s), their kinds and right-hand sides, the objective `c`
/// (s), and the row of each bin (`usize::MAX` for bins without columns, which get none).
pub(crate) struct LpRows {
    pub(crate) a: Vec<f64>,
    pub(crate) kind: Vec<Row>,
    pub(crate) rhs: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) bin_row: Vec<usize>,
}

/// The rows of min s subject to (G y)_e = t_e ([`Hold::Exact`]), |W_e ((G y)_e - t_e)| <=
/// `tol_m` ([`Hold::Within`]: an upper and a lower bound), y >= 0, and the y of each bin
/// summing to at most s; weights `wts` [m per unit of each element].
pub(crate) fn lp_rows(
    cols: &[Column],
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    hold: &[Hold; 5],
    tol_m: f64,
) -> LpRows {
    let n = cols.len();
    let nv = n + 1;
    // Bins with columns get a row each.
    let mut bin_row = vec![usize::MAX; bins];
    let mut nbr = 0;
    for (b, _) in cols {
        if bin_row[*b] == usize::MAX {
            bin_row[*b] = nbr;
            nbr += 1;
        }
    }
    // Rows: the exact elements, two per element held within the tolerance (upper and lower
    // bound), then the bin sums - s <= 0; variables y, then s.
    let mut a = Vec::with_capacity((10 + nbr) * nv);
    let mut kind = Vec::with_capacity(10 + nbr);
    let mut rhs = Vec::with_capacity(10 + nbr);
    for e in 0..5 {
        let coeffs = cols.iter().map(|(_, g)| wts[e] * g[e]);
        let wt = wts[e] * target[e];
        match hold[e] {
            Hold::Free => {}
            Hold::Exact => {
                a.extend(coeffs.chain([0.0]));
                kind.push(Row::Eq);
                rhs.push(wt);
            }
            Hold::Within => {
                a.extend(coeffs.clone().chain([0.0]));
                a.extend(coeffs.map(|v| -v).chain([0.0]));
                kind.extend([Row::Le, Row::Le]);
                rhs.extend([wt + tol_m, -wt + tol_m]);
            }
        }
    }
    let first_bin = a.len();
    let element_rows = kind.len();
    a.resize(first_bin + nbr * nv, 0.0);
    for (j, (b, _)) in cols.iter().enumerate() {
        a[first_bin + bin_row[*b] * nv + j] = 1.0;
    }
    for r in 0..nbr {
        a[first_bin + r * nv + n] = -1.0;
    }
    kind.resize(element_rows + nbr, Row::Le);
    rhs.resize(element_rows + nbr, 0.0);
    let mut c = vec![0.0; nv];
    c[n] = 1.0;
    for r in &mut bin_row {
        if *r != usize::MAX {
            *r += element_rows;
        }
    }
    LpRows {
        a,
        kind,
        rhs,
        c,
        bin_row,
    }
}

/// The minimal peak per-bin sum s and the y of the LP over `cols` with the elements held to
/// `target` as `hold` says, within `tol_m` metres (weights `wts`); None if infeasible.
///
/// Solved by the dense simplex method (a few dozen rows: about ten times faster here than
/// Clarabel, whose set-up and factorisations dominate at this size), and by Clarabel when
/// that stops without an answer it can vouch for.
///
/// # Errors
/// [`LpError`] when both solvers stop without an answer.
pub(crate) fn min_peak(
    cols: &[Column],
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    hold: &[Hold; 5],
    tol_m: f64,
) -> Result<Option<(f64, Vec<f64>)>, LpError> {
    let lp = lp_rows(cols, bins, wts, target, hold, tol_m);
    match solve(&lp.c, &lp.a, &lp.kind, &lp.rhs) {
        Outcome::Optimal(mut x) => {
            let s = x.pop().unwrap_or(0.0);
            Ok(Some((s, x)))
        }
        Outcome::Infeasible => Ok(None),
        Outcome::Failed => min_peak_clarabel(cols, bins, wts, target, hold, tol_m, None),
    }
}

/// [`min_peak`] by Clarabel's interior-point method (an LP is its QP with P = 0), to its
/// default accuracy or with its gap and feasibility tolerances at `accuracy`.
///
/// # Errors
/// [`LpError`] when Clarabel refuses the problem or stops without an answer.
pub(crate) fn min_peak_clarabel(
    cols: &[Column],
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    hold: &[Hold; 5],
    tol_m: f64,
    accuracy: Option<f64>,
) -> Result<Option<(f64, Vec<f64>)>, LpError> {
    let n = cols.len();
    let exact: Vec<usize> = (0..5).filter(|&e| hold[e] == Hold::Exact).collect();
    let within: Vec<usize> = (0..5).filter(|&e| hold[e] == Hold::Within).collect();
    let me = exact.len();
    let mc = me + 2 * within.len();
    // Bins with columns get a row each.
    let mut bin_row = vec![usize::MAX; bins];
    let mut nbr = 0;
    for (b, _) in cols {
        if bin_row[*b] == usize::MAX {
            bin_row[*b] = nbr;
            nbr += 1;
        }
    }
    // Rows: the exact elements (zero cone), then 2 per element held within the tolerance
    // (upper and lower bound), -y <= 0, bin sums - s <= 0, -s <= 0 (non-negative cone).
    let m = mc + n + nbr + 1;
    let nv = n + 1;
    let mut colptr = Vec::with_capacity(nv + 1);
    let mut rowval = Vec::with_capacity(n * (mc + 2) + nbr + 1);
    let mut nzval = Vec::with_capacity(n * (mc + 2) + nbr + 1);
    colptr.push(0);
    for (j, (b, g)) in cols.iter().enumerate() {
        for (k, &e) in exact.iter().enumerate() {
            let v = wts[e] * g[e];
            if v != 0.0 {
                rowval.push(k);
                nzval.push(v);
            }
        }
        for (k, &e) in within.iter().enumerate() {
            let v = wts[e] * g[e];
            if v != 0.0 {
                rowval.extend([me + 2 * k, me + 2 * k + 1]);
                nzval.extend([v, -v]);
            }
        }
        rowval.push(mc + j);
        nzval.push(-1.0);
        rowval.push(mc + n + bin_row[*b]);
        nzval.push(1.0);
        colptr.push(rowval.len());
    }
    for r in 0..nbr {
        rowval.push(mc + n + r);
        nzval.push(-1.0);
    }
    rowval.push(m - 1);
    nzval.push(-1.0);
    colptr.push(rowval.len());
    let a_csc = CscMatrix::new(m, nv, colptr, rowval, nzval);
    let p_csc = CscMatrix::new(nv, nv, vec![0; nv + 1], Vec::new(), Vec::new());
    let mut q = vec![0.0; nv];
    q[n] = 1.0;
    let mut bvec = Vec::with_capacity(m);
    for &e in &exact {
        bvec.push(wts[e] * target[e]);
    }
    for &e in &within {
        let wt = wts[e] * target[e];
        bvec.extend([wt + tol_m, -wt + tol_m]);
    }
    bvec.resize(m, 0.0);
    let cones = [ZeroConeT(me), NonnegativeConeT(m - me)];
    let mut builder = DefaultSettingsBuilder::default();
    builder.verbose(false).max_iter(200);
    match accuracy {
        // The KKT systems here are well conditioned (the variables are metres of drift per
        // m²/kg): refinement only triples the time, and the paper case's A/m0 agrees to 1e-10.
        None => builder.iterative_refinement_enable(false),
        Some(tol) => builder
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .tol_ktratio(tol)
            .max_iter(400),
    };
    let lp_settings = builder
        .build()
        .map_err(|e| LpError::Settings(Shared::new(e)))?;
    let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &bvec, &cones, lp_settings)
        .map_err(|e| LpError::Setup(Shared::new(e)))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            let y = x[..n].iter().map(|v| v.max(0.0)).collect();
            Ok(Some((x[n].max(0.0), y)))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(None),
        other => Err(LpError::Solver {
            status: format!("{other:?}"),
        }),
    }
}

/// Reduced costs below -this price a left-out column into [`smallest_sail_on`]'s restricted
/// LP (in m²/kg of s per unit of y: a column left out at -1e-10 could lower s by some 1e-9
/// m²/kg at most, for y of order 10).
const PRICE_TOL: f64 = 1e-10;

/// Columns added per round of pricing, the most negative first.
const PRICE_BATCH: usize = 64;

/// Rounds of pricing before the whole LP is solved instead.
const PRICE_ROUNDS: usize = 10;

/// The smallest A/m0 [m²/kg] with which some profile on the planner's columns `cols` (bin,
/// candidate, change per revolution at the sail's A/m0 `area_to_mass` [m²/kg]) meets
/// `target` within `tol_m` metres on every element (weights `wts`):
///
/// min s  subject to  |W_e ((G y)_e - t_e)| <= tol_m (every e),  y >= 0,
/// sum over a bin's normals of y <= s,
///
/// with G the columns at A/m0 = 1 m²/kg (every force scales with A/m0, eqs. 6-7). `Ok(None)`
/// when no profile of any size does (the cone of normals and the lit arcs cannot produce
/// that change).
///
/// The closed loop asks this every revolution on some 1560 columns, of which the optimum
/// uses a few dozen, and from one revolution to the next they are nearly the same ones. So
/// the LP is solved on a restricted set: the (bin, candidate) pairs of the last solve's
/// optimum (`warm`, updated here), plus each bin's untilted normal; the duals of that
/// optimum then price every column left out (its reduced cost 0 - y . a_j), those with a
/// negative one join and the LP is solved again (column generation: Chvatal, *Linear
/// Programming*, ch. 13; Nocedal & Wright, ch. 13). It stops when no column prices below
/// [`PRICE_TOL`]: the duals are then feasible for the whole LP with the same objective, which
/// proves the restricted optimum optimal for it (weak duality). Without a warm set, when the
/// restricted LP is infeasible or its duals cannot be read, or after [`PRICE_ROUNDS`] rounds,
/// the whole LP is solved.
///
/// # Errors
/// [`LpError`] when the simplex method and Clarabel both stop without an answer.
pub(crate) fn smallest_sail_on(
    cols: &[(usize, usize, [f64; 5])],
    area_to_mass: f64,
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    tol_m: f64,
    warm: &mut Vec<(usize, usize)>,
) -> Result<Option<f64>, LpError> {
    if area_to_mass.is_nan() || area_to_mass <= 0.0 || cols.is_empty() {
        return Ok(None);
    }
    let hold = [Hold::Within; 5];
    let unit: Vec<Column> = cols
        .iter()
        .map(|(b, _, g)| (*b, g.map(|v| v / area_to_mass)))
        .collect();
    let keep = |x: &[f64], idx: &mut dyn Iterator<Item = usize>, warm: &mut Vec<(usize, usize)>| {
        warm.clear();
        for (j, xj) in idx.zip(x) {
            if *xj > 0.0 {
                warm.push((cols[j].0, cols[j].1));
            }
        }
        warm.sort_unstable();
    };
    if !warm.is_empty() {
        let mut inside: Vec<bool> = cols
            .iter()
            .map(|(b, c, _)| *c == 0 || warm.binary_search(&(*b, *c)).is_ok())
            .collect();
        for _ in 0..PRICE_ROUNDS {
            let idx: Vec<usize> = (0..cols.len()).filter(|&j| inside[j]).collect();
            let sub: Vec<Column> = idx.iter().map(|&j| unit[j]).collect();
            let lp = lp_rows(&sub, bins, wts, target, &hold, tol_m);
            let (Outcome::Optimal(x), Some(y)) = solve_with_duals(&lp.c, &lp.a, &lp.kind, &lp.rhs)
            else {
                break;
            };
            // The rows are (upper, lower) per element, then the bins': a column's reduced
            // cost is 0 - y . a_j.
            let mut priced: Vec<(f64, usize)> = Vec::new();
            for (j, (b, g)) in unit.iter().enumerate() {
                if inside[j] {
                    continue;
                }
                let mut ya = match lp.bin_row[*b] {
                    usize::MAX => 0.0,
                    r => y[r],
                };
                for e in 0..5 {
                    ya += (y[2 * e] - y[2 * e + 1]) * wts[e] * g[e];
                }
                if -ya < -PRICE_TOL {
                    priced.push((-ya, j));
                }
            }
            if priced.is_empty() {
                let s = x.last().map_or(0.0, |s| s.max(0.0));
                keep(&x, &mut idx.into_iter(), warm);
                return Ok(Some(s));
            }
            priced.sort_unstable_by(|p, q| p.0.total_cmp(&q.0));
            for (_, j) in priced.into_iter().take(PRICE_BATCH) {
                inside[j] = true;
            }
        }
    }
    // The whole LP.
    let lp = lp_rows(&unit, bins, wts, target, &hold, tol_m);
    match solve(&lp.c, &lp.a, &lp.kind, &lp.rhs) {
        Outcome::Optimal(x) => {
            keep(&x, &mut (0..cols.len()), warm);
            Ok(x.last().map(|s| s.max(0.0)))
        }
        Outcome::Infeasible => {
            warm.clear();
            Ok(None)
        }
        Outcome::Failed => {
            warm.clear();
            Ok(min_peak_clarabel(&unit, bins, wts, target, &hold, tol_m, None)?.map(|(s, _)| s))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Column generation from a warm set against the whole LP by Clarabel's interior-point
    /// method, tolerances at 1e-11 (an independent solver), on deterministic pseudo-random
    /// columns (8 bins of 40 normals) and targets that some profile of a known size meets;
    /// the warm set is updated to the optimum's columns, and a second call from it agrees.
    #[test]
    fn column_generation_matches_the_whole_lp() {
        let (bins, cands) = (8, 40);
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let cols: Vec<(usize, usize, [f64; 5])> = (0..bins)
            .flat_map(|b| (0..cands).map(move |c| (b, c)))
            .map(|(b, c)| (b, c, std::array::from_fn(|_| rnd())))
            .collect();
        let wts = [1.0, 2.0, 0.5, 1.5, 1.0];
        let area_to_mass = 7.0;
        for k in 0..4 {
            // A profile of fractions 0.1 on a few normals of each bin, at this sail.
            let mut target = [0.0; 5];
            for (j, (_, c, g)) in cols.iter().enumerate() {
                if (c + k) % 13 == 0 && j % 3 != 0 {
                    for e in 0..5 {
                        target[e] += 0.1 * g[e];
                    }
                }
            }
            let unit: Vec<Column> = cols
                .iter()
                .map(|(b, _, g)| (*b, g.map(|v| v / area_to_mass)))
                .collect();
            let (want, _) = min_peak_clarabel(
                &unit,
                bins,
                &wts,
                &target,
                &[Hold::Within; 5],
                0.01,
                Some(1e-11),
            )
            .unwrap()
            .unwrap();
            let mut warm = vec![(0, 3), (2, 5), (7, 39)];
            let got = smallest_sail_on(&cols, area_to_mass, bins, &wts, &target, 0.01, &mut warm)
                .unwrap()
                .unwrap();
            assert!((got - want).abs() <= 1e-7 * want, "{got} vs {want}");
            assert!(!warm.is_empty() && warm.windows(2).all(|w| w[0] < w[1]));
            let again = smallest_sail_on(&cols, area_to_mass, bins, &wts, &target, 0.01, &mut warm)
                .unwrap()
                .unwrap();
            assert!((again - want).abs() <= 1e-7 * want, "{again} vs {want}");
            let cold = smallest_sail_on(
                &cols,
                area_to_mass,
                bins,
                &wts,
                &target,
                0.01,
                &mut Vec::new(),
            )
            .unwrap()
            .unwrap();
            assert!((cold - want).abs() <= 1e-7 * want, "{cold} vs {want}");
        }
    }
}
