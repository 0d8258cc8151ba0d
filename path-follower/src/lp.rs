//! A small dense linear-programming solver (two-phase simplex on a tableau) for the reference
//! line's one optimisation at initialization: a few hundred variables and rows at most, solved
//! once per course and car, so a dependency-free textbook method is enough.
//!
//! Pivoting: Dantzig's rule (the most negative reduced cost), falling back to Bland's rule
//! (the lowest index), which cannot cycle, after a run of pivots that do not improve the
//! objective.
#![forbid(unsafe_code)]

/// How a constraint's left side relates to its right side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relation {
    Le,
    Ge,
    Eq,
}

/// coefficients . x (relation) rhs.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    pub coefficients: Vec<f64>,
    pub relation: Relation,
    pub rhs: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    Infeasible,
    Unbounded,
    /// More pivots than any problem of this size needs: numerical trouble.
    TooManyPivots,
}

/// Pivot elements and reduced costs smaller than this are zero.
const EPS: f64 = 1e-10;
/// Pivots without improvement before Bland's rule takes over.
const STALL: usize = 50;

struct Tableau {
    /// rows x width, the right-hand side in the last column.
    a: Vec<f64>,
    rows: usize,
    width: usize,
    basis: Vec<usize>,
}

impl Tableau {
    fn at(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.width + j]
    }

    fn pivot(&mut self, r: usize, c: usize, cost: &mut [f64]) {
        let w = self.width;
        let p = self.at(r, c);
        for v in &mut self.a[r * w..(r + 1) * w] {
            *v /= p;
        }
        let pivot_row: Vec<f64> = self.a[r * w..(r + 1) * w].to_vec();
        for i in 0..self.rows {
            if i == r {
                continue;
            }
            let f = self.at(i, c);
            if f != 0.0 {
                for (v, pv) in self.a[i * w..(i + 1) * w].iter_mut().zip(&pivot_row) {
                    *v -= f * pv;
                }
            }
        }
        let f = cost[c];
        if f != 0.0 {
            for (v, pv) in cost.iter_mut().zip(&pivot_row) {
                *v -= f * pv;
            }
        }
        self.basis[r] = c;
    }

    /// Turns `cost` (the costs of the columns) into reduced costs: minus, for every row, the
    /// cost of its basic variable times the row, in the columns `priced` selects.
    fn price(&self, cost: &mut [f64], basic_cost: impl Fn(usize) -> f64, priced: impl Fn(usize) -> bool) {
        for i in 0..self.rows {
            let cb = basic_cost(self.basis[i]);
            if cb != 0.0 {
                for (j, c) in cost.iter_mut().enumerate() {
                    if priced(j) {
                        *c -= cb * self.at(i, j);
                    }
                }
            }
        }
    }

    /// Minimises over the columns below `allowed`; `cost` is the reduced-cost row (its last
    /// entry minus the objective's value).
    fn run(&mut self, cost: &mut [f64], allowed: usize) -> Result<(), Failure> {
        let rhs = self.width - 1;
        let (mut best, mut stalled) = (f64::INFINITY, 0);
        for _ in 0..100 * (self.rows + self.width) {
            let bland = stalled >= STALL;
            let mut enter = None;
            for (j, &d) in cost.iter().enumerate().take(allowed) {
                if d < -EPS && (enter.is_none() || (!bland && d < cost[enter.unwrap()])) {
                    enter = Some(j);
                    if bland {
                        break;
                    }
                }
            }
            let Some(c) = enter else { return Ok(()) };
            let mut leave: Option<(usize, f64)> = None;
            for i in 0..self.rows {
                let aic = self.at(i, c);
                if aic > EPS {
                    let ratio = self.at(i, rhs) / aic;
                    let better = match leave {
                        None => true,
                        Some((l, lr)) => ratio < lr - 1e-12 || (ratio <= lr + 1e-12 && self.basis[i] < self.basis[l]),
                    };
                    if better {
                        leave = Some((i, ratio));
                    }
                }
            }
            let Some((r, _)) = leave else { return Err(Failure::Unbounded) };
            self.pivot(r, c, cost);
            let value = -cost[rhs];
            if value < best - 1e-12 * best.abs().max(1.0) {
                best = value;
                stalled = 0;
            } else {
                stalled += 1;
            }
        }
        Err(Failure::TooManyPivots)
    }
}

/// -1 when the row is negated: a negative right side, so that every basic variable starts
/// non-negative, and a >= row with a zero right side, so that its slack can start basic.
fn flip(c: &Constraint) -> f64 {
    if c.rhs < 0.0 || (c.rhs == 0.0 && c.relation == Relation::Ge) {
        -1.0
    } else {
        1.0
    }
}

/// The sign of the row's slack once flipped (None for an equality); only a +1 slack can start
/// in the basis, the other rows need an artificial variable.
fn slack_sign(c: &Constraint) -> Option<f64> {
    match c.relation {
        Relation::Le => Some(flip(c)),
        Relation::Ge => Some(-flip(c)),
        Relation::Eq => None,
    }
}

/// The x >= 0 that minimises objective . x under the constraints.
pub fn minimize(objective: &[f64], constraints: &[Constraint]) -> Result<Vec<f64>, Failure> {
    let n = objective.len();
    let rows = constraints.len();
    let slacks = constraints.iter().filter(|c| c.relation != Relation::Eq).count();
    let artificials = constraints.iter().filter(|c| slack_sign(c) != Some(1.0)).count();
    let width = n + slacks + artificials + 1;
    let mut t = Tableau { a: vec![0.0; rows * width], rows, width, basis: vec![0; rows] };
    let (mut s, mut art) = (n, n + slacks);
    for (i, c) in constraints.iter().enumerate() {
        debug_assert_eq!(c.coefficients.len(), n);
        let sign = flip(c);
        let row = &mut t.a[i * width..(i + 1) * width];
        for (v, a) in row.iter_mut().zip(&c.coefficients) {
            *v = sign * a;
        }
        row[width - 1] = sign * c.rhs;
        let slack = slack_sign(c);
        if let Some(v) = slack {
            row[s] = v;
            s += 1;
        }
        if slack == Some(1.0) {
            t.basis[i] = s - 1;
        } else {
            row[art] = 1.0;
            t.basis[i] = art;
            art += 1;
        }
    }
    // Phase 1: drive the artificial variables to zero.
    let first_artificial = n + slacks;
    let mut cost = vec![0.0; width];
    // (The artificials' own reduced costs stay 0: they are the basis.)
    t.price(&mut cost, |b| if b >= first_artificial { 1.0 } else { 0.0 }, |j| j < first_artificial || j == width - 1);
    t.run(&mut cost, width - 1)?;
    let scale = constraints.iter().map(|c| c.rhs.abs()).fold(1.0, f64::max);
    if -cost[width - 1] > 1e-9 * scale {
        return Err(Failure::Infeasible);
    }
    // Artificials still basic (at zero) leave for any structural or slack column they can.
    for i in 0..rows {
        if t.basis[i] >= first_artificial {
            if let Some(c) = (0..first_artificial).find(|&j| t.at(i, j).abs() > 1e-9) {
                t.pivot(i, c, &mut vec![0.0; width]);
            }
        }
    }
    // Phase 2: the objective, artificials barred from entering.
    let mut cost = vec![0.0; width];
    cost[..n].copy_from_slice(objective);
    t.price(&mut cost, |b| if b < n { objective[b] } else { 0.0 }, |_| true);
    t.run(&mut cost, first_artificial)?;
    let mut x = vec![0.0; n];
    for i in 0..rows {
        if t.basis[i] < n {
            x[t.basis[i]] = t.at(i, width - 1);
        }
    }
    Ok(x)
}
