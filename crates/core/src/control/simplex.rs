//! A dense two-phase simplex method for the requirement's small linear programmes
//! (docs/method.md, sec. 8.4): a few dozen rows and up to a few hundred columns, where an
//! interior-point solver spends most of its time setting up and factorising KKT systems.
//!
//! The textbook tableau method (Chvatal, *Linear Programming*, Freeman 1983, ch. 2-3 and 8;
//! Nocedal & Wright, *Numerical Optimization*, ch. 13): phase 1 minimises the sum of the
//! artificial variables of the rows that the slack basis does not satisfy, phase 2 the
//! objective; Dantzig's rule (the most negative reduced cost) chooses the entering column and
//! the ratio test the leaving row (ties to the largest pivot), with Bland's smallest-index rule
//! after a run of degenerate pivots so that the method cannot cycle. Rows are scaled to a
//! largest coefficient of 1 first. The answer is checked against the original constraints;
//! a solve that stops on its iteration limit or misses them is [`Outcome::Failed`], and the
//! caller solves again by another method.

/// A constraint row: `a x = b` or `a x <= b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Row {
    /// Equality.
    Eq,
    /// At most.
    Le,
}

/// The result of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outcome {
    /// An optimal x (every component >= 0).
    Optimal(Vec<f64>),
    /// No x satisfies the constraints.
    Infeasible,
    /// The objective is unbounded below, the iteration limit was reached, or the answer
    /// missed the constraints: solve it another way.
    Failed,
}

/// Pivots no smaller than this (on rows scaled to a largest coefficient of 1).
const PIVOT_TOL: f64 = 1e-9;
/// Reduced costs above -this are optimal.
const COST_TOL: f64 = 1e-11;
/// Consecutive degenerate pivots before Bland's rule.
const DEGENERATE_RUN: usize = 25;

struct Tableau {
    /// Row-major, `rows + 1` rows (the last: reduced costs) of `width` (the last column: the
    /// right-hand side).
    t: Vec<f64>,
    width: usize,
    rows: usize,
    basis: Vec<usize>,
    /// Rows found redundant after phase 1 (no longer pivoted on).
    dead: Vec<bool>,
}

impl Tableau {
    fn at(&self, i: usize, j: usize) -> f64 {
        self.t[i * self.width + j]
    }

    fn pivot(&mut self, r: usize, q: usize) {
        let w = self.width;
        let p = self.t[r * w + q];
        let (before, rest) = self.t.split_at_mut(r * w);
        let (row_r, after) = rest.split_at_mut(w);
        for v in row_r.iter_mut() {
            *v /= p;
        }
        row_r[q] = 1.0;
        for row in before.chunks_exact_mut(w).chain(after.chunks_exact_mut(w)) {
            let f = row[q];
            if f != 0.0 {
                for (v, &x) in row.iter_mut().zip(row_r.iter()) {
                    *v -= f * x;
                }
                row[q] = 0.0;
            }
        }
        self.basis[r] = q;
    }

    /// Iterates to optimality of the reduced costs in the last row, columns `< allowed`
    /// entering; false on the iteration limit or an unbounded direction.
    fn optimise(&mut self, allowed: usize, max_iter: usize) -> bool {
        let w = self.width;
        let obj = self.rows * w;
        let mut degenerate = 0;
        for _ in 0..max_iter {
            let bland = degenerate >= DEGENERATE_RUN;
            let costs = &self.t[obj..obj + allowed];
            let entering = if bland {
                costs.iter().position(|&d| d < -COST_TOL)
            } else {
                let mut best = None;
                let mut most = -COST_TOL;
                for (j, &d) in costs.iter().enumerate() {
                    if d < most {
                        most = d;
                        best = Some(j);
                    }
                }
                best
            };
            let Some(q) = entering else {
                return true;
            };
            let mut leave: Option<(usize, f64, f64)> = None;
            for i in 0..self.rows {
                if self.dead[i] {
                    continue;
                }
                let a = self.at(i, q);
                if a <= PIVOT_TOL {
                    continue;
                }
                let ratio = self.at(i, w - 1).max(0.0) / a;
                leave = match leave {
                    None => Some((i, ratio, a)),
                    Some((k, best, ak)) => {
                        let tie = (ratio - best).abs() <= 1e-12 * (1.0 + best);
                        let better = if tie {
                            if bland {
                                self.basis[i] < self.basis[k]
                            } else {
                                a > ak
                            }
                        } else {
                            ratio < best
                        };
                        if better {
                            Some((i, ratio, a))
                        } else {
                            Some((k, best, ak))
                        }
                    }
                };
            }
            let Some((r, ratio, _)) = leave else {
                return false; // unbounded
            };
            degenerate = if ratio == 0.0 { degenerate + 1 } else { 0 };
            self.pivot(r, q);
        }
        false
    }
}

/// Minimises `c . x` over x >= 0 with `a x (= or <=) b` row by row (`a` row-major, `kind.len()`
/// rows of `c.len()` columns).
pub(crate) fn solve(c: &[f64], a: &[f64], kind: &[Row], b: &[f64]) -> Outcome {
    solve_with_duals(c, a, kind, b).0
}

/// [`solve`], and at an optimum the dual y of each row (`kind.len()` values; y = c_B B^-1 of
/// the final basis, read off the reduced costs of the rows' slack or artificial columns, so
/// that c_j - y . a_j >= 0 on every column): a certificate with which a column left out of
/// the problem can be priced. None when a row was found redundant (its dual is not read).
pub(crate) fn solve_with_duals(
    c: &[f64],
    a: &[f64],
    kind: &[Row],
    b: &[f64],
) -> (Outcome, Option<Vec<f64>>) {
    let (outcome, duals, _) = solve_with_basis(c, a, kind, b);
    (outcome, duals)
}

/// A variable of a final basis: a column of `a`, or the slack of a `<=` row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BasicVar {
    /// Column j of `a`.
    Column(usize),
    /// The slack of row i (a `<=` row).
    Slack(usize),
}

/// [`solve_with_duals`], and at an optimum the final basis (one variable per row); None when
/// a row was found redundant or an artificial variable is left in it.
pub(crate) fn solve_with_basis(
    c: &[f64],
    a: &[f64],
    kind: &[Row],
    b: &[f64],
) -> (Outcome, Option<Vec<f64>>, Option<Vec<BasicVar>>) {
    let n = c.len();
    let m = kind.len();
    debug_assert_eq!(a.len(), m * n);
    debug_assert_eq!(b.len(), m);
    // Scale each row to a largest coefficient of 1; flip rows with b < 0.
    let mut rows: Vec<(usize, f64, f64, Row)> = Vec::with_capacity(m); // (row, factor, b, kind)
    let mut bmax: f64 = 1.0;
    for i in 0..m {
        let big = a[i * n..(i + 1) * n]
            .iter()
            .fold(0.0_f64, |acc, v| acc.max(v.abs()));
        if big == 0.0 {
            let ok = match kind[i] {
                Row::Eq => b[i] == 0.0,
                Row::Le => b[i] >= 0.0,
            };
            if !ok {
                return (Outcome::Infeasible, None, None);
            }
            continue;
        }
        let sign = if b[i] < 0.0 { -1.0 } else { 1.0 };
        let f = sign / big;
        bmax = bmax.max((b[i] * f).abs());
        rows.push((i, f, b[i] * f, kind[i]));
    }
    let mr = rows.len();
    let ns = rows.iter().filter(|r| r.3 == Row::Le).count();
    // Artificials where the slack basis cannot start: equalities, and <= rows flipped.
    let na = rows.iter().filter(|r| r.3 == Row::Eq || r.1 < 0.0).count();
    let width = n + ns + na + 1;
    let mut tab = Tableau {
        t: vec![0.0; (mr + 1) * width],
        width,
        rows: mr,
        basis: vec![0; mr],
        dead: vec![false; mr],
    };
    let (mut slack, mut art) = (n, n + ns);
    // Each row's column of the starting identity (its slack, or its artificial).
    let mut identity = vec![0; mr];
    for (k, &(i, f, bi, kd)) in rows.iter().enumerate() {
        let row = &mut tab.t[k * width..(k + 1) * width];
        for (v, &x) in row[..n].iter_mut().zip(&a[i * n..(i + 1) * n]) {
            *v = x * f;
        }
        row[width - 1] = bi;
        if kd == Row::Le {
            row[slack] = f.signum();
            if f > 0.0 {
                tab.basis[k] = slack;
                identity[k] = slack;
            }
            slack += 1;
        }
        if kd == Row::Eq || f < 0.0 {
            row[art] = 1.0;
            tab.basis[k] = art;
            identity[k] = art;
            art += 1;
        }
    }
    let max_iter = 50 * (mr + width);
    let obj = mr * width;
    if na > 0 {
        // Phase 1: minimise the sum of the artificials (reduced costs -sum of their rows).
        for k in 0..mr {
            if tab.basis[k] >= n + ns {
                for j in 0..width {
                    if !(n + ns..n + ns + na).contains(&j) {
                        tab.t[obj + j] -= tab.t[k * width + j];
                    }
                }
            }
        }
        if !tab.optimise(width - 1, max_iter) {
            return (Outcome::Failed, None, None);
        }
        let infeasibility = -tab.t[obj + width - 1];
        if infeasibility > 1e-9 * bmax {
            return (Outcome::Infeasible, None, None);
        }
        // Artificials left in the basis (at zero): pivot them out, or drop their rows.
        for k in 0..mr {
            if tab.basis[k] < n + ns {
                continue;
            }
            let row = &tab.t[k * width..k * width + n + ns];
            let (j, v) = row.iter().enumerate().fold((0, 0.0_f64), |acc, (j, &v)| {
                if v.abs() > acc.1 { (j, v.abs()) } else { acc }
            });
            if v > PIVOT_TOL {
                tab.pivot(k, j);
            } else {
                tab.dead[k] = true;
            }
        }
    }
    // Phase 2: the reduced costs of c, artificials barred from entering.
    let mut cost = vec![0.0; width];
    cost[..n].copy_from_slice(c);
    for j in 0..width {
        let mut d = cost[j];
        for k in 0..mr {
            if !tab.dead[k] {
                let cb = cost.get(tab.basis[k]).copied().unwrap_or(0.0);
                if cb != 0.0 {
                    d -= cb * tab.t[k * width + j];
                }
            }
        }
        tab.t[obj + j] = d;
    }
    if !tab.optimise(n + ns, max_iter) {
        return (Outcome::Failed, None, None);
    }
    let mut x = vec![0.0; n];
    for k in 0..mr {
        let j = tab.basis[k];
        if j < n && !tab.dead[k] {
            x[j] = tab.t[k * width + width - 1].max(0.0);
        }
    }
    // Check the answer against the scaled original rows.
    let tol = 1e-8 * bmax;
    for &(i, f, bi, kd) in &rows {
        let ax: f64 = a[i * n..(i + 1) * n]
            .iter()
            .zip(&x)
            .map(|(v, xj)| v * f * xj)
            .sum();
        let ok = match (kd, f > 0.0) {
            (Row::Eq, _) => (ax - bi).abs() <= tol,
            (Row::Le, true) => ax <= bi + tol,
            (Row::Le, false) => ax >= bi - tol,
        };
        if !ok {
            return (Outcome::Failed, None, None);
        }
    }
    let duals = (!tab.dead.contains(&true)).then(|| {
        let mut y = vec![0.0; m];
        for (k, &(i, f, _, _)) in rows.iter().enumerate() {
            // y of the scaled row is minus the reduced cost of its identity column; the
            // original row is the scaled one divided by f.
            y[i] = -tab.t[obj + identity[k]] * f;
        }
        y
    });
    // Every row has a basic variable; rows without a column (all-zero rows, skipped above)
    // keep their slack. The k-th scaled row's slack column is n + (its rank among the Le
    // rows).
    let basis = (m == mr && !tab.dead.contains(&true))
        .then(|| {
            let mut slack_row = Vec::with_capacity(ns);
            for &(i, _, _, kd) in &rows {
                if kd == Row::Le {
                    slack_row.push(i);
                }
            }
            tab.basis
                .iter()
                .map(|&j| {
                    if j < n {
                        Some(BasicVar::Column(j))
                    } else if j < n + ns {
                        Some(BasicVar::Slack(slack_row[j - n]))
                    } else {
                        None
                    }
                })
                .collect::<Option<Vec<_>>>()
        })
        .flatten();
    (Outcome::Optimal(x), duals, basis)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_textbook_lp() {
        // Chvatal, ch. 2: max 5x1 + 4x2 + 3x3 s.t. 2x1 + 3x2 + x3 <= 5, 4x1 + x2 + 2x3 <= 11,
        // 3x1 + 4x2 + 2x3 <= 8: optimum x = (2, 0, 1), value 13.
        let a = [2.0, 3.0, 1.0, 4.0, 1.0, 2.0, 3.0, 4.0, 2.0];
        let Outcome::Optimal(x) = solve(&[-5.0, -4.0, -3.0], &a, &[Row::Le; 3], &[5.0, 11.0, 8.0])
        else {
            panic!()
        };
        for (got, want) in x.iter().zip([2.0, 0.0, 1.0]) {
            assert!((got - want).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn the_duals_certify_the_optimum() {
        // The same LP: its dual (Chvatal, ch. 5) is y = (-1, 0, -1) for this minimisation,
        // and any y with c - y A >= 0 and y . b equal to the optimum proves it optimal
        // (weak duality); both are checked, on the Le rows and on an equality with a negative
        // right-hand side (a flipped row): min x1 + x2 s.t. x1 - x2 = -1, x1 + 2 x2 <= 4,
        // optimum 1 at (0, 1), duals (-1, 0) by inspection (x2 = 1 + x1).
        let a = [2.0, 3.0, 1.0, 4.0, 1.0, 2.0, 3.0, 4.0, 2.0];
        let c = [-5.0, -4.0, -3.0];
        let (Outcome::Optimal(_), Some(y)) =
            solve_with_duals(&c, &a, &[Row::Le; 3], &[5.0, 11.0, 8.0])
        else {
            panic!()
        };
        for (got, want) in y.iter().zip([-1.0, 0.0, -1.0]) {
            assert!((got - want).abs() < 1e-12, "{y:?}");
        }
        let (Outcome::Optimal(x), Some(y)) = solve_with_duals(
            &[1.0, 1.0],
            &[1.0, -1.0, 1.0, 2.0],
            &[Row::Eq, Row::Le],
            &[-1.0, 4.0],
        ) else {
            panic!()
        };
        assert!(x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12, "{x:?}");
        let value = -y[0] + 4.0 * y[1];
        assert!((value - 1.0).abs() < 1e-12, "{y:?}");
        for (j, cj) in [1.0, 1.0].iter().enumerate() {
            let d = cj - y[0] * [1.0, -1.0][j] - y[1] * [1.0, 2.0][j];
            assert!(d > -1e-12, "{y:?}");
        }
    }

    #[test]
    fn equalities_negative_right_hand_sides_and_infeasibility() {
        // min x1 + x2 s.t. x1 - x2 = 1, -x1 <= -2 (x1 >= 2): x = (2, 1) by inspection.
        let Outcome::Optimal(x) = solve(
            &[1.0, 1.0],
            &[1.0, -1.0, -1.0, 0.0],
            &[Row::Eq, Row::Le],
            &[1.0, -2.0],
        ) else {
            panic!()
        };
        assert!(
            (x[0] - 2.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12,
            "{x:?}"
        );
        // x1 + x2 <= 1 and x1 + x2 = 2: no x.
        let out = solve(
            &[1.0, 1.0],
            &[1.0, 1.0, 1.0, 1.0],
            &[Row::Le, Row::Eq],
            &[1.0, 2.0],
        );
        assert_eq!(out, Outcome::Infeasible);
        // A redundant equality (twice the same row) is dropped, not refused.
        let Outcome::Optimal(x) = solve(
            &[1.0, 2.0],
            &[1.0, 1.0, 2.0, 2.0],
            &[Row::Eq, Row::Eq],
            &[3.0, 6.0],
        ) else {
            panic!()
        };
        assert!((x[0] - 3.0).abs() < 1e-12 && x[1].abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn a_degenerate_lp_does_not_cycle() {
        // Beale's example (Chvatal, ch. 3), which cycles under Dantzig's rule without an
        // anti-cycling rule: min -3/4 x4 + 20 x5 - 1/2 x6 + 6 x7 s.t. two rows with zero
        // right-hand sides and x6 <= 1; its optimum is -5/4, at x4 = x6 = 1.
        let c = [-0.75, 20.0, -0.5, 6.0];
        let a = [
            0.25, -8.0, -1.0, 9.0, //
            0.5, -12.0, -0.5, 3.0, //
            0.0, 0.0, 1.0, 0.0,
        ];
        let Outcome::Optimal(x) = solve(&c, &a, &[Row::Le; 3], &[0.0, 0.0, 1.0]) else {
            panic!()
        };
        let value: f64 = c.iter().zip(&x).map(|(c, x)| c * x).sum();
        assert!((value + 1.25).abs() < 1e-12, "{value} at {x:?}");
    }
}
