//! The reference line through an ISO 3888 course: the smoothest line whose footprint keeps a
//! fixed margin from every cone, computed once from the geometry (the course, the car's length
//! and width, the margin), independent of any chassis or driver.
//!
//! The line is y(x) in the course frame, straight along the entry lane's centre up to the
//! entry line (y = y' = y'' = 0 at x = 0: the car enters on the centre line, heading along
//! it), straight again from the exit line on (y' = y'' = 0 there), and in between a cubic
//! spline: y'' piecewise linear between knots KNOT_SPACING apart, so y, the heading and the
//! curvature are continuous (C2), and so is the steer a car needs to follow it.
//!
//! What it minimises, the smoothness measure: the peak over the line of
//! max(|y''|, ramp |y'''|), ramp = the car's length. |y''| is the curvature to within
//! (1 + y'^2)^(3/2) (4 % at the steepest slope of these courses, 0.16 rad); the second term
//! keeps the curvature from building up from zero to its peak in less than one car length,
//! which a line of least peak curvature alone would do (its curvature jumps from +peak to
//! -peak at a point: a steer step). Of the lines with that least peak, a weight of
//! TOTAL_CURVATURE_WEIGHT on the mean |y''| picks the one that turns least (the LP's optimum
//! is otherwise not unique where the cones leave room), at the cost of at most that fraction
//! of the peak.
//!
//! The constraint: the footprint (length x width, centred at O, along the line's heading, as
//! `driver::cone_clearance` computes it) keeps `margin` from every cone. For a cone at
//! (xc, yc) on a lane edge that must stay on side s of the car (+1 left), with O at
//! (x, y(x)) and the heading atan y'(x), the cone's distance from the car's centre line,
//! across it, is cos(psi) ((yc - y) - y' (xc - x)); beside the car it must be at least
//! width / 2 + margin:
//!
//! s ((yc - y(x)) - y'(x) (xc - x)) >= (width / 2 + margin) sqrt(1 + y'(x)^2),
//!
//! linear in the spline's y'' values once the square root is taken from the line of the round
//! before. So the line is a linear programme, solved by cutting planes: solve with the
//! constraints found so far, measure the exact footprint clearance of the result every
//! SAMPLE_SPACING along the course near every cone, add each cone's closest approaches that
//! come nearer than the margin, solve again, until none does.
#![forbid(unsafe_code)]

use crate::course::Track;
use crate::driver::rectangle_distance;
use crate::lp::{self, Constraint, Relation};

/// m: the default margin between the footprint and every cone. Chosen from the geometry
/// before any closed-loop run: half the room the ISO 3888-2 entry lane leaves either side of
/// a 1.8 m car (0.215 m), so the driver has the other half to follow the line.
pub const LINE_MARGIN_DEFAULT: f64 = 0.1;

/// m: the longest spacing of the spline's knots (the course's length is divided evenly).
const KNOT_SPACING: f64 = 2.0;

/// m: the spacing of the positions of O at which the clearance is measured.
const SAMPLE_SPACING: f64 = 0.1;

/// m: the constraints ask for this much more than the margin, so that the clearance between
/// the samples and after the last update of the heading stays above the margin.
const SLACK: f64 = 0.002;

/// 1/m: the unit of y'' in the LP (its variables are then of the order of 1).
const UNIT: f64 = 0.01;

/// The weight of the mean |y''| against its peak in the LP's objective.
const TOTAL_CURVATURE_WEIGHT: f64 = 1e-3;

/// Rounds of the cutting-plane loop before giving up (a few suffice).
const ROUNDS: usize = 60;

/// The line y(x) from x = 0 (the entry line) to `end()`, straight beyond both.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    spacing: f64,
    /// y'' at the knots x_j = j spacing, 1/m; 0 at both ends.
    ypp: Vec<f64>,
    /// y and y' at the knots.
    y: Vec<f64>,
    yp: Vec<f64>,
}

impl Line {
    /// The spline through y(0) = y'(0) = 0 with y'' = `ypp` at the knots, linear between.
    fn new(spacing: f64, ypp: Vec<f64>) -> Line {
        let (mut y, mut yp) = (vec![0.0; ypp.len()], vec![0.0; ypp.len()]);
        for j in 1..ypp.len() {
            let (k0, k1, h) = (ypp[j - 1], ypp[j], spacing);
            yp[j] = yp[j - 1] + (k0 + k1) * h / 2.0;
            y[j] = y[j - 1] + yp[j - 1] * h + (2.0 * k0 + k1) * h * h / 6.0;
        }
        Line { spacing, ypp, y, yp }
    }

    /// x of the last knot: from there on the line is straight.
    pub fn end(&self) -> f64 {
        self.spacing * (self.ypp.len() - 1) as f64
    }

    /// (y, y', y'') at x.
    fn eval(&self, x: f64) -> [f64; 3] {
        if x <= 0.0 {
            return [0.0; 3];
        }
        let last = self.ypp.len() - 1;
        let j = ((x / self.spacing).floor() as usize).min(last);
        let h = x - j as f64 * self.spacing;
        let k0 = self.ypp[j];
        // Beyond the last knot y'' stays 0.
        let dk = if j < last { (self.ypp[j + 1] - k0) / self.spacing } else { 0.0 };
        let (k0, dk) = if j < last { (k0, dk) } else { (0.0, 0.0) };
        [
            self.y[j] + self.yp[j] * h + k0 * h * h / 2.0 + dk * h * h * h / 6.0,
            self.yp[j] + k0 * h + dk * h * h / 2.0,
            k0 + dk * h,
        ]
    }

    pub fn y(&self, x: f64) -> f64 {
        self.eval(x)[0]
    }

    pub fn slope(&self, x: f64) -> f64 {
        self.eval(x)[1]
    }

    /// The curvature, 1/m, positive turning left.
    pub fn curvature(&self, x: f64) -> f64 {
        let [_, yp, ypp] = self.eval(x);
        ypp / (1.0 + yp * yp).powf(1.5)
    }

    /// The largest |curvature|, sampled every cm.
    pub fn peak_curvature(&self) -> f64 {
        let n = (self.end() * 100.0).ceil() as usize;
        (0..=n).map(|i| self.curvature(i as f64 / 100.0).abs()).fold(0.0, f64::max)
    }

    /// Points every `spacing` m from x = 0 to the end and at every knot, shifted by `start_x`,
    /// and one `spacing` before the entry line: a polyline continues straight along its first
    /// segment, which is then the entry lane's centre line exactly (the spline's first chord
    /// is not: its slope, about 1e-5, put a car 200 m before the entry line 3 mm off).
    pub fn points(&self, start_x: f64, spacing: f64) -> Vec<[f64; 2]> {
        let n = (self.end() / spacing).ceil() as usize;
        let mut xs: Vec<f64> = (0..=n).map(|k| (k as f64 * spacing).min(self.end())).collect();
        xs.push(-spacing);
        xs.extend((0..self.ypp.len()).map(|j| j as f64 * self.spacing));
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        xs.into_iter().map(|x| [start_x + x, self.y(x)]).collect()
    }
}

/// Where O is when the footprint is measured against a cone, and the cone.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Contact {
    x: f64,
    cone: [f64; 2],
    side: f64,
}

/// The double integral of the hat function of knot `j` (1 at x_j, 0 at the knots beside),
/// and its integral, at x: the response of y and y' to y'' = 1 at that knot.
fn basis(j: usize, spacing: f64, x: f64) -> (f64, f64) {
    let xj = j as f64 * spacing;
    let (mut f, mut fp) = (0.0, 0.0);
    for (k, w) in [(-1.0, 1.0), (0.0, -2.0), (1.0, 1.0)] {
        let d = (x - xj - k * spacing).max(0.0);
        f += w * d * d * d;
        fp += w * d * d;
    }
    (f / (6.0 * spacing), fp / (2.0 * spacing))
}

/// The reference line through `track` for a car `length` x `width` whose footprint keeps
/// `margin` from every cone; an error if no line does (the lanes too narrow for the car and
/// the margin).
pub fn reference_line(track: &Track, width: f64, length: f64, margin: f64) -> Result<Line, String> {
    let knots = (track.length() / KNOT_SPACING).ceil() as usize;
    let spacing = track.length() / knots as f64;
    // Variables: y''+ and y''- at the interior knots 1..knots-1 (y'' = UNIT (plus - minus)),
    // then the peak t.
    let inner = knots - 1;
    let nv = 2 * inner + 1;
    let t = nv - 1;
    let mut fixed = Vec::new();
    let row = |entries: &[(usize, f64)], relation: Relation, rhs: f64| {
        let mut coefficients = vec![0.0; nv];
        for &(i, v) in entries {
            coefficients[i] += v;
        }
        Constraint { coefficients, relation, rhs }
    };
    // |y''_j| <= plus + minus <= t.
    for i in 0..inner {
        fixed.push(row(&[(i, 1.0), (inner + i, 1.0), (t, -1.0)], Relation::Le, 0.0));
    }
    // length |y''_{j+1} - y''_j| / spacing <= t, y'' = 0 at both ends.
    let ramp = spacing / length;
    for j in 0..knots {
        for sign in [1.0, -1.0] {
            let mut e = vec![(t, -ramp)];
            for (knot, w) in [(j + 1, sign), (j, -sign)] {
                if (1..knots).contains(&knot) {
                    e.extend([(knot - 1, w), (inner + knot - 1, -w)]);
                }
            }
            fixed.push(row(&e, Relation::Le, 0.0));
        }
    }
    // y' = 0 at the exit line: the hats' areas, spacing each, sum to zero.
    let e: Vec<(usize, f64)> = (0..inner).flat_map(|i| [(i, 1.0), (inner + i, -1.0)]).collect();
    fixed.push(row(&e, Relation::Eq, 0.0));
    let mut objective = vec![0.0; nv];
    objective[t] = 1.0;
    for v in &mut objective[..2 * inner] {
        *v = TOTAL_CURVATURE_WEIGHT / inner as f64;
    }

    let cones = track.sided_cones();
    let reach = length / 2.0 + margin + 1.5;
    // The footprint's distance to the cone, and, while the cone is beside the car, its
    // distance across on the side it must be: a car passing a lane on the wrong side of its
    // cones clears them too, but is not in the lane.
    let clearance = |line: &Line, c: &Contact| {
        let [y, yp, _] = line.eval(c.x);
        let psi = yp.atan();
        let (ex, ey) = (c.cone[0] - c.x, c.cone[1] - y);
        let (along, across) = (psi.cos() * ex + psi.sin() * ey, -psi.sin() * ex + psi.cos() * ey);
        let d = rectangle_distance(length, width, [c.x, y], psi, c.cone);
        if along.abs() <= length / 2.0 {
            d.min(c.side * across - width / 2.0)
        } else {
            d
        }
    };
    let mut line = Line::new(spacing, vec![0.0; knots + 1]);
    let mut contacts: Vec<Contact> = Vec::new();
    for _ in 0..ROUNDS {
        // Each cone's closest approaches (local minima of the clearance along x) nearer than
        // the margin.
        let mut added = false;
        let mut violated = false;
        for &(cone, side) in &cones {
            let n = (2.0 * reach / SAMPLE_SPACING).ceil() as usize;
            let at: Vec<Contact> =
                (0..=n).map(|i| Contact { x: cone[0] - reach + i as f64 * SAMPLE_SPACING, cone, side }).collect();
            let d: Vec<f64> = at.iter().map(|c| clearance(&line, c)).collect();
            for i in 0..at.len() {
                let left = i == 0 || d[i] <= d[i - 1];
                let right = i + 1 == at.len() || d[i] < d[i + 1];
                if d[i] < margin {
                    violated = true;
                    if left && right && !contacts.contains(&at[i]) {
                        contacts.push(at[i]);
                        added = true;
                    }
                }
            }
        }
        if !violated {
            return Ok(line);
        }
        // (Nothing added: only the headings moved since the last solve; solve with the new ones.)
        let _ = added;
        let mut rows = fixed.clone();
        for c in &contacts {
            let [_, yp, _] = line.eval(c.x);
            let need = (width / 2.0 + margin + SLACK) * (1.0 + yp * yp).sqrt();
            // s sum_j y''_j (phi_j(x) + phi'_j(x) (xc - x)) <= s yc - need.
            let e: Vec<(usize, f64)> = (1..knots)
                .flat_map(|j| {
                    let (f, fp) = basis(j, spacing, c.x);
                    let a = c.side * UNIT * (f + fp * (c.cone[0] - c.x));
                    [(j - 1, a), (inner + j - 1, -a)]
                })
                .filter(|&(_, a)| a != 0.0)
                .collect();
            if e.is_empty() {
                // O before the entry line, where the line is fixed: nothing to choose.
                continue;
            }
            rows.push(row(&e, Relation::Le, c.side * c.cone[1] - need));
        }
        let solution = lp::minimize(&objective, &rows).map_err(|f| {
            format!(
                "no reference line keeps lineMargin = {margin} m from the cones for a car {length} m x {width} m \
                 (the linear programme: {f:?})"
            )
        })?;
        let mut ypp = vec![0.0; knots + 1];
        for i in 0..inner {
            ypp[i + 1] = UNIT * (solution[i] - solution[inner + i]);
        }
        line = Line::new(spacing, ypp);
    }
    Err(format!(
        "the reference line for a car {length} m x {width} m with lineMargin = {margin} m did not settle in {ROUNDS} rounds"
    ))
}
