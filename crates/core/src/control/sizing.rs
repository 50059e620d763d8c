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

use crate::control::simplex::{BasicVar, Outcome, Row, solve, solve_with_basis};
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

/// A variable of [`smallest_sail_on`]'s LP as a warm start names it, so that it can be found
/// again among the next revolution's columns: a column by its (bin, candidate), the peak s,
/// or the slack of a row (an element's upper row 2e or lower row 2e + 1, or a bin's row).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Basic {
    /// The y of a (bin, candidate) column.
    Column(usize, usize),
    /// The peak per-bin sum s.
    Peak,
    /// The slack of element row 2e (upper bound) or 2e + 1 (lower bound).
    ElementSlack(usize),
    /// The slack of a bin's row.
    BinSlack(usize),
}

/// What [`smallest_sail_warm`] keeps from one solve to the next: the optimum's columns
/// (the restricted LP's starting set) and its basis.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SizingWarm {
    /// The (bin, candidate) pairs the last optimum flies, sorted.
    pub(crate) columns: Vec<(usize, usize)>,
    /// The last optimum's basis (empty: none).
    pub(crate) basis: Vec<Basic>,
}

/// Reduced costs and pivots of the warm revised simplex method: as the tableau's
/// (`control/simplex.rs`), on rows scaled to a largest coefficient of 1.
const WARM_COST_TOL: f64 = 1e-11;
const WARM_PIVOT_TOL: f64 = 1e-9;

/// The whole LP of [`smallest_sail_on`] in the form the warm revised simplex method works
/// on: every row `<=`, with a slack; variables the columns' y (0..n), the peak s (n), then
/// the slacks (n + 1 + i). Element rows 2e and 2e + 1 are scaled by `scale[e]` (their
/// largest coefficient becomes 1); bin rows have coefficients 1 and -1.
struct WarmLp<'a> {
    cols: &'a [(usize, usize, [f64; 5])],
    /// The scaled coefficients of each column in the upper element rows.
    coef: Vec<[f64; 5]>,
    /// The row of each bin (`usize::MAX`: no columns, no row).
    bin_row: Vec<usize>,
    /// The bin of each bin row (rows 10..).
    row_bin: Vec<usize>,
    rhs: Vec<f64>,
}

impl<'a> WarmLp<'a> {
    /// The LP of [`smallest_sail_on`] on `cols` (changes at the sail's `area_to_mass`).
    fn new(
        cols: &'a [(usize, usize, [f64; 5])],
        area_to_mass: f64,
        bins: usize,
        wts: &[f64; 5],
        target: &[f64; 5],
        tol_m: f64,
    ) -> Self {
        let mut big = [0.0_f64; 5];
        for (_, _, g) in cols {
            for e in 0..5 {
                big[e] = big[e].max((wts[e] * g[e] / area_to_mass).abs());
            }
        }
        let scale: [f64; 5] =
            std::array::from_fn(|e| if big[e] > 0.0 { 1.0 / big[e] } else { 1.0 });
        let coef = cols
            .iter()
            .map(|(_, _, g)| std::array::from_fn(|e| scale[e] * (wts[e] * g[e] / area_to_mass)))
            .collect();
        let mut bin_row = vec![usize::MAX; bins];
        let mut row_bin = Vec::new();
        for (b, _, _) in cols {
            if bin_row[*b] == usize::MAX {
                bin_row[*b] = 10 + row_bin.len();
                row_bin.push(*b);
            }
        }
        let mut rhs = Vec::with_capacity(10 + row_bin.len());
        for e in 0..5 {
            let wt = wts[e] * target[e];
            rhs.extend([scale[e] * (wt + tol_m), scale[e] * (-wt + tol_m)]);
        }
        rhs.resize(10 + row_bin.len(), 0.0);
        WarmLp {
            cols,
            coef,
            bin_row,
            row_bin,
            rhs,
        }
    }

    /// The variables of the basis `names` in this LP, completed with the slacks of the bin
    /// rows it lacks; None unless that makes one variable per row.
    fn start(&self, names: &[Basic]) -> Option<Vec<usize>> {
        let m = self.rows();
        let mut basis: Vec<usize> = names.iter().filter_map(|v| self.find(*v)).collect();
        basis.sort_unstable();
        basis.dedup();
        let n = self.cols.len();
        for r in 10..m {
            if basis.len() >= m {
                break;
            }
            if !names.contains(&Basic::BinSlack(self.row_bin[r - 10])) {
                basis.push(n + 1 + r);
            }
        }
        (basis.len() == m).then_some(basis)
    }

    fn rows(&self) -> usize {
        self.rhs.len()
    }

    fn vars(&self) -> usize {
        self.cols.len() + 1 + self.rows()
    }

    /// y . a_k for every variable k, written into `out` (length vars).
    fn dots(&self, y: &[f64], out: &mut [f64]) {
        let n = self.cols.len();
        let yd: [f64; 5] = std::array::from_fn(|e| y[2 * e] - y[2 * e + 1]);
        for (k, (c, (b, _, _))) in self.coef.iter().zip(self.cols).enumerate() {
            out[k] = y[self.bin_row[*b]]
                + yd[0] * c[0]
                + yd[1] * c[1]
                + yd[2] * c[2]
                + yd[3] * c[3]
                + yd[4] * c[4];
        }
        out[n] = -y[10..].iter().sum::<f64>();
        out[n + 1..].copy_from_slice(y);
    }

    /// The column of the variable k, written into `out` (length rows).
    fn column(&self, k: usize, out: &mut [f64]) {
        let n = self.cols.len();
        out.fill(0.0);
        if k < n {
            for e in 0..5 {
                out[2 * e] = self.coef[k][e];
                out[2 * e + 1] = -self.coef[k][e];
            }
            out[self.bin_row[self.cols[k].0]] = 1.0;
        } else if k == n {
            out[10..].fill(-1.0);
        } else {
            out[k - n - 1] = 1.0;
        }
    }

    /// The cost of the variable k (only s costs).
    fn cost(&self, k: usize) -> f64 {
        if k == self.cols.len() { 1.0 } else { 0.0 }
    }

    /// The variable a warm start names, if it exists in this LP.
    fn find(&self, v: Basic) -> Option<usize> {
        let n = self.cols.len();
        match v {
            Basic::Column(b, c) => self.cols.binary_search_by(|x| (x.0, x.1).cmp(&(b, c))).ok(),
            Basic::Peak => Some(n),
            Basic::ElementSlack(i) => (i < 10).then_some(n + 1 + i),
            Basic::BinSlack(b) => match self.bin_row.get(b) {
                Some(&r) if r != usize::MAX => Some(n + 1 + r),
                _ => None,
            },
        }
    }

    /// The name of the variable k.
    fn name(&self, k: usize) -> Basic {
        let n = self.cols.len();
        if k < n {
            Basic::Column(self.cols[k].0, self.cols[k].1)
        } else if k == n {
            Basic::Peak
        } else if k - n - 1 < 10 {
            Basic::ElementSlack(k - n - 1)
        } else {
            Basic::BinSlack(self.row_bin[k - n - 1 - 10])
        }
    }
}

/// The inverse of the basis matrix of `basis` (row-major), by Gauss-Jordan elimination with
/// partial pivoting, or None if it is singular.
fn basis_inverse(lp: &WarmLp, basis: &[usize]) -> Option<Vec<f64>> {
    let m = lp.rows();
    // [B | I], row-major, 2m wide.
    let w = 2 * m;
    let mut t = vec![0.0; m * w];
    let mut col = vec![0.0; m];
    for (p, &k) in basis.iter().enumerate() {
        lp.column(k, &mut col);
        for i in 0..m {
            t[i * w + p] = col[i];
        }
    }
    for i in 0..m {
        t[i * w + m + i] = 1.0;
    }
    let mut nz: Vec<usize> = Vec::with_capacity(w);
    for c in 0..m {
        let (r, big) = (c..m)
            .map(|i| (i, t[i * w + c].abs()))
            .fold((c, -1.0), |a, b| if b.1 > a.1 { b } else { a });
        if big <= 1e-12 {
            return None;
        }
        if r != c {
            for j in 0..w {
                t.swap(r * w + j, c * w + j);
            }
        }
        let piv = t[c * w + c];
        for j in c..w {
            t[c * w + j] /= piv;
        }
        let (before, rest) = t.split_at_mut(c * w);
        let (row_c, after) = rest.split_at_mut(w);
        // The basis columns are sparse (a column's y has 11 entries in some 34 rows, a slack
        // one), and so is the pivot row for most of the elimination: the updates run over its
        // non-zero entries only (subtracting f x for x = 0 leaves the entry as it is).
        nz.clear();
        nz.extend((c..w).filter(|&j| row_c[j] != 0.0));
        for row in before.chunks_exact_mut(w).chain(after.chunks_exact_mut(w)) {
            let f = row[c];
            if f != 0.0 {
                for &j in &nz {
                    row[j] -= f * row_c[j];
                }
            }
        }
    }
    let mut out = Vec::with_capacity(m * m);
    for i in 0..m {
        out.extend_from_slice(&t[i * w + m..(i + 1) * w]);
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The peak s, the optimal basis (variable indices) and the (bin, candidate) pairs it flies.
type WarmOptimum = (f64, Vec<usize>, Vec<(usize, usize)>);

/// [`smallest_sail_on`]'s whole LP by the revised simplex method (Chvatal, ch. 7 and 10;
/// Nocedal & Wright, ch. 13) from the basis `start`: the primal method when that basis is
/// feasible, the dual method when its reduced costs are (the target moved the right-hand
/// sides), and None when it is neither, is singular, or the iterations run out (the caller
/// solves cold). At the end the basis is factorised afresh and both its feasibility and
/// its reduced costs on every variable are checked, which certifies the optimum of the
/// whole LP. Returns s and the optimal basis.
fn warm_revised(lp: &WarmLp, start: &[usize]) -> Option<WarmOptimum> {
    let m = lp.rows();
    let nv = lp.vars();
    if start.len() != m {
        return None;
    }
    let mut basis = start.to_vec();
    let mut is_basic = vec![false; nv];
    for &k in &basis {
        if is_basic[k] {
            return None;
        }
        is_basic[k] = true;
    }
    let bmax = lp.rhs.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    let p_tol = 1e-9 * bmax;
    let mut binv = basis_inverse(lp, &basis)?;
    let solve_xb = |binv: &[f64]| -> Vec<f64> {
        (0..m)
            .map(|i| (0..m).map(|j| binv[i * m + j] * lp.rhs[j]).sum())
            .collect()
    };
    let mut xb = solve_xb(&binv);
    let mut y = vec![0.0; m];
    let mut d = vec![0.0; nv];
    let mut alpha = vec![0.0; m];
    let mut col = vec![0.0; m];
    let mut row = vec![0.0; m];
    // The pivot row over every variable, for the dual method's pivots only (made then).
    let mut row_a = Vec::new();
    // The duals y = c_B B^-1 and the reduced costs c_k - y . a_k of the non-basic variables.
    let price = |binv: &[f64], basis: &[usize], is_basic: &[bool], y: &mut [f64], d: &mut [f64]| {
        y.fill(0.0);
        for (p, &k) in basis.iter().enumerate() {
            let c = lp.cost(k);
            if c != 0.0 {
                for i in 0..m {
                    y[i] += c * binv[p * m + i];
                }
            }
        }
        lp.dots(y, d);
        for k in 0..nv {
            d[k] = if is_basic[k] { 0.0 } else { lp.cost(k) - d[k] };
        }
    };
    let max_iter = 2 * m + 20;
    let mut done = false;
    let mut pivots = 0;
    for _ in 0..max_iter {
        price(&binv, &basis, &is_basic, &mut y, &mut d);
        let (q_min, d_min) =
            d.iter().enumerate().fold(
                (0, 0.0),
                |acc, (k, &v)| if v < acc.1 { (k, v) } else { acc },
            );
        let (p_min, x_min) =
            xb.iter().enumerate().fold(
                (0, 0.0),
                |acc, (p, &v)| if v < acc.1 { (p, v) } else { acc },
            );
        let primal_ok = x_min >= -p_tol;
        let dual_ok = d_min >= -WARM_COST_TOL;
        let (p, q) = if primal_ok && dual_ok {
            done = true;
            break;
        } else if primal_ok {
            // Primal: q enters; the ratio test picks the row that leaves.
            let q = q_min;
            lp.column(q, &mut col);
            for i in 0..m {
                alpha[i] = (0..m).map(|j| binv[i * m + j] * col[j]).sum();
            }
            let mut leave: Option<(usize, f64, f64)> = None;
            for i in 0..m {
                if alpha[i] > WARM_PIVOT_TOL {
                    let ratio = xb[i].max(0.0) / alpha[i];
                    let better = match leave {
                        None => true,
                        Some((_, r, a)) => {
                            if (ratio - r).abs() <= 1e-12 * (1.0 + r) {
                                alpha[i] > a
                            } else {
                                ratio < r
                            }
                        }
                    };
                    if better {
                        leave = Some((i, ratio, alpha[i]));
                    }
                }
            }
            (leave?.0, q)
        } else if dual_ok {
            // Dual: the most negative basic variable leaves; the ratio test on its row
            // picks the variable that enters.
            let p = p_min;
            row.copy_from_slice(&binv[p * m..(p + 1) * m]);
            row_a.resize(nv, 0.0);
            lp.dots(&row, &mut row_a);
            let mut enter: Option<(usize, f64, f64)> = None;
            for k in 0..nv {
                if is_basic[k] {
                    continue;
                }
                let a = row_a[k];
                if a < -WARM_PIVOT_TOL {
                    let ratio = d[k].max(0.0) / -a;
                    let better = match enter {
                        None => true,
                        Some((_, r, ak)) => {
                            if (ratio - r).abs() <= 1e-12 * (1.0 + r) {
                                -a > ak
                            } else {
                                ratio < r
                            }
                        }
                    };
                    if better {
                        enter = Some((k, ratio, -a));
                    }
                }
            }
            // No entering variable: the LP is infeasible; the cold path says so.
            let q = enter?.0;
            lp.column(q, &mut col);
            for i in 0..m {
                alpha[i] = (0..m).map(|j| binv[i * m + j] * col[j]).sum();
            }
            if alpha[p].abs() <= WARM_PIVOT_TOL {
                return None;
            }
            (p, q)
        } else {
            return None;
        };
        // The pivot on (p, q): B^-1 and x_B updated.
        let piv = alpha[p];
        for j in 0..m {
            binv[p * m + j] /= piv;
        }
        xb[p] /= piv;
        for i in 0..m {
            let f = alpha[i];
            if i != p && f != 0.0 {
                for j in 0..m {
                    binv[i * m + j] -= f * binv[p * m + j];
                }
                xb[i] -= f * xb[p];
            }
        }
        is_basic[basis[p]] = false;
        is_basic[q] = true;
        basis[p] = q;
        pivots += 1;
    }
    if !done {
        return None;
    }
    if pivots > 0 {
        // The certificate, on a fresh factorisation (without pivots, the loop's last test
        // was made on one).
        let binv = basis_inverse(lp, &basis)?;
        xb = solve_xb(&binv);
        if xb.iter().any(|v| *v < -p_tol) {
            return None;
        }
        price(&binv, &basis, &is_basic, &mut y, &mut d);
        if d.iter().any(|v| *v < -PRICE_TOL) {
            return None;
        }
    }
    // And the rows themselves, at the solution: the basic variables' values (the others
    // are zero), in the basis's order.
    let x: Vec<f64> = xb.iter().map(|v| v.max(0.0)).collect();
    let mut ax = vec![0.0; m];
    for (&k, &xk) in basis.iter().zip(&x) {
        if k <= lp.cols.len() && xk > 0.0 {
            lp.column(k, &mut col);
            for i in 0..m {
                ax[i] += xk * col[i];
            }
        }
    }
    if ax.iter().zip(&lp.rhs).any(|(a, b)| *a > b + 1e-8 * bmax) {
        return None;
    }
    let mut used: Vec<(usize, usize)> = basis
        .iter()
        .zip(&x)
        .filter(|&(&k, &xk)| k < lp.cols.len() && xk > 0.0)
        .map(|(&k, _)| (lp.cols[k].0, lp.cols[k].1))
        .collect();
    used.sort_unstable();
    let peak = basis
        .iter()
        .zip(&x)
        .find(|&(&k, _)| k == lp.cols.len())
        .map_or(0.0, |(_, &xk)| xk);
    Some((peak, basis, used))
}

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
    sizing_cold(
        cols,
        area_to_mass,
        bins,
        wts,
        target,
        tol_m,
        warm,
        &mut Vec::new(),
    )
}

/// [`smallest_sail_on`], which also writes the optimum's basis into `basis` (cleared when
/// the solve that ends it does not give one).
#[expect(
    clippy::too_many_arguments,
    reason = "smallest_sail_on's inputs and the basis it returns"
)]
fn sizing_cold(
    cols: &[(usize, usize, [f64; 5])],
    area_to_mass: f64,
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    tol_m: f64,
    warm: &mut Vec<(usize, usize)>,
    basis: &mut Vec<Basic>,
) -> Result<Option<f64>, LpError> {
    basis.clear();
    if area_to_mass.is_nan() || area_to_mass <= 0.0 || cols.is_empty() {
        return Ok(None);
    }
    // The basis of an LP on the columns `idx` (rows as lp_rows builds them).
    let name = |b: &[BasicVar], idx: &[usize], lp: &LpRows, out: &mut Vec<Basic>| {
        out.clear();
        for v in b {
            out.push(match *v {
                BasicVar::Column(j) if j < idx.len() => {
                    Basic::Column(cols[idx[j]].0, cols[idx[j]].1)
                }
                BasicVar::Column(_) => Basic::Peak,
                BasicVar::Slack(i) if i < 10 => Basic::ElementSlack(i),
                BasicVar::Slack(i) => Basic::BinSlack(
                    lp.bin_row
                        .iter()
                        .position(|r| *r == i)
                        .expect("a bin's row"),
                ),
            });
        }
    };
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
            let (Outcome::Optimal(x), Some(y), b) =
                solve_with_basis(&lp.c, &lp.a, &lp.kind, &lp.rhs)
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
                if let Some(b) = b {
                    name(&b, &idx, &lp, basis);
                }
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
    let (outcome, _, b) = solve_with_basis(&lp.c, &lp.a, &lp.kind, &lp.rhs);
    match outcome {
        Outcome::Optimal(x) => {
            if let Some(b) = b {
                let all: Vec<usize> = (0..cols.len()).collect();
                name(&b, &all, &lp, basis);
            }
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

/// [`smallest_sail_on`] from the last revolution's optimal basis (`warm`, updated here).
///
/// The LP changes little from one revolution to the next: its columns move with the
/// geometry and its right-hand sides with the target. So the last optimum's basis, found
/// again among this revolution's variables by name (a bin's row that it lacks keeps its
/// slack), starts the revised simplex method on the whole LP ([`warm_revised`]), primal or
/// dual as the basis allows, and usually needs a few pivots where a cold solve needs some
/// forty. Its answer is certified optimal for the whole LP (a feasible basis whose reduced
/// costs are all non-negative), the same optimum as [`smallest_sail_on`]'s to the solvers'
/// tolerances; when the warm start cannot be used, [`smallest_sail_on`] solves it.
///
/// # Errors
/// As [`smallest_sail_on`].
pub(crate) fn smallest_sail_warm(
    cols: &[(usize, usize, [f64; 5])],
    area_to_mass: f64,
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    tol_m: f64,
    warm: &mut SizingWarm,
) -> Result<Option<f64>, LpError> {
    if area_to_mass.is_nan() || area_to_mass <= 0.0 || cols.is_empty() {
        warm.basis.clear();
        return Ok(None);
    }
    if !warm.basis.is_empty() {
        let lp = WarmLp::new(cols, area_to_mass, bins, wts, target, tol_m);
        if let Some((s, basis, used)) = lp.start(&warm.basis).and_then(|b| warm_revised(&lp, &b)) {
            warm.basis = basis.iter().map(|&k| lp.name(k)).collect();
            warm.columns = used;
            return Ok(Some(s.max(0.0)));
        }
    }
    sizing_cold(
        cols,
        area_to_mass,
        bins,
        wts,
        target,
        tol_m,
        &mut warm.columns,
        &mut warm.basis,
    )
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
        let mut rnd = crate::control::test_uniform(12345);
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

    /// The revised simplex method from the last optimum's basis against the whole LP by
    /// Clarabel's interior-point method at 1e-11 (an independent solver) and against the cold
    /// column generation, over a sequence of slowly changing LPs as the closed loop asks them
    /// (columns turning and a target moving a little from one to the next, 8 bins of 40
    /// normals): each warm start is taken (not left to the cold path) and gives the same
    /// peak.
    /// The basis inverse (Gauss-Jordan over the pivot row's non-zero entries) against its
    /// definition: B^-1 B = I to round-off, for bases of structural columns, the peak and
    /// slacks of an LP on deterministic pseudo-random columns (8 bins of 10 normals).
    #[test]
    fn the_basis_inverse_inverts_the_basis() {
        let mut rnd = crate::control::test_uniform(1234567);
        let cols: Vec<(usize, usize, [f64; 5])> = (0..8)
            .flat_map(|b| (0..10).map(move |c| (b, c)))
            .map(|(b, c)| (b, c, std::array::from_fn(|_| rnd())))
            .collect();
        let lp = WarmLp::new(&cols, 7.0, 8, &[1.0, 2.0, 0.5, 1.5, 1.0], &[0.1; 5], 0.01);
        let (m, n) = (lp.rows(), cols.len());
        for pick in 0..6 {
            // Five structural columns, the peak, and slacks for the rest of the rows (a
            // structural column's bin row keeps no slack; the element rows not covered do).
            let ys: Vec<usize> = (0..5).map(|k| (k * 17 + pick * 7) % n).collect();
            let mut basis: Vec<usize> = ys.clone();
            basis.push(n);
            for r in 0..m {
                if basis.len() < m && r != 10 + cols[ys[0]].0 {
                    basis.push(n + 1 + r);
                }
            }
            let Some(binv) = basis_inverse(&lp, &basis) else {
                continue;
            };
            let mut col = vec![0.0; m];
            for (q, &k) in basis.iter().enumerate() {
                lp.column(k, &mut col);
                for i in 0..m {
                    let v: f64 = (0..m).map(|j| binv[i * m + j] * col[j]).sum();
                    let want = if i == q { 1.0 } else { 0.0 };
                    assert!((v - want).abs() < 1e-12, "pick {pick}: ({i}, {q}) {v}");
                }
            }
        }
    }

    #[test]
    fn the_warm_basis_gives_the_cold_optimum() {
        let (bins, cands) = (8, 40);
        let mut rnd = crate::control::test_uniform(987654321);
        // Each column and the rate at which it turns.
        let mut base: Vec<(usize, usize, [f64; 5], [f64; 5])> = Vec::new();
        for b in 0..bins {
            for c in 0..cands {
                let g = std::array::from_fn(|_| rnd());
                base.push((b, c, g, std::array::from_fn(|_| rnd())));
            }
        }
        let wts = [1.0, 2.0, 0.5, 1.5, 1.0];
        let area_to_mass = 7.0;
        let mut warm = SizingWarm::default();
        let mut taken = 0;
        for step in 0..12 {
            let t = 0.02 * step as f64;
            let cols: Vec<(usize, usize, [f64; 5])> = base
                .iter()
                .map(|(b, c, g, dg)| (*b, *c, std::array::from_fn(|e| g[e] + t * dg[e])))
                .collect();
            let mut target = [0.0; 5];
            for (j, (_, c, g)) in cols.iter().enumerate() {
                if c % 11 == 0 && j % 3 != 0 {
                    for e in 0..5 {
                        target[e] += (0.1 + 0.01 * step as f64) * g[e];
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
            if !warm.basis.is_empty() {
                let lp = WarmLp::new(&cols, area_to_mass, bins, &wts, &target, 0.01);
                if let Some((s, _, _)) = lp.start(&warm.basis).and_then(|b| warm_revised(&lp, &b)) {
                    assert!(
                        (s - want).abs() <= 1e-7 * want,
                        "step {step}: {s} vs {want}"
                    );
                    taken += 1;
                }
            }
            let got = smallest_sail_warm(&cols, area_to_mass, bins, &wts, &target, 0.01, &mut warm)
                .unwrap()
                .unwrap();
            assert!(
                (got - want).abs() <= 1e-7 * want,
                "step {step}: {got} vs {want}"
            );
            assert_eq!(warm.basis.len(), 10 + bins);
            // The same LP from its own optimal basis: optimal as it stands (no pivot), the
            // same peak.
            let lp = WarmLp::new(&cols, area_to_mass, bins, &wts, &target, 0.01);
            let start = lp.start(&warm.basis).expect("the optimum's own variables");
            let (again, basis, _) = warm_revised(&lp, &start).expect("optimal as it stands");
            assert_eq!(basis, start);
            assert!(
                (again - want).abs() <= 1e-7 * want,
                "step {step}: {again} vs {want}"
            );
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
            assert!(
                (got - cold).abs() <= 1e-9 * cold,
                "step {step}: {got} vs {cold}"
            );
        }
        assert!(taken >= 9, "the warm start was taken {taken} times of 11");
    }
}
