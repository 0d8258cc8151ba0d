//! A path on the ground as a polyline: arc length, the projection of a point onto it, the point
//! a given arc length along it; and the path file (CSV of x, y in m).
#![forbid(unsafe_code)]

use std::fmt::Write as _;

/// m: half the chord over which `Path::direction_at` takes the polyline's direction.
pub const CURVATURE_WINDOW: f64 = 1.0;

/// A polyline of at least two points whose arc length strictly increases. Beyond its ends it
/// continues straight along its first and last segments, so a car before the start or past the
/// end still has a lateral error and a preview point.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    points: Vec<[f64; 2]>,
    /// Arc length at each point, from 0.
    s: Vec<f64>,
    /// The bounding box (x min, y min, x max, y max) of each run of CHUNK segments: the
    /// projection skips the runs that cannot hold the nearest point.
    boxes: Vec<[f64; 4]>,
}

/// Segments per bounding box of `Path::project`.
const CHUNK: usize = 16;

/// Where a point lies relative to the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the nearest point of the path (negative before the start, beyond the
    /// length past the end).
    pub s: f64,
    /// Signed distance to the path, positive to the left of its direction.
    pub lateral: f64,
    /// Direction of the path there, rad from the x axis.
    pub heading: f64,
}

/// The largest coordinate of a path point, m. Ten times a UTM northing's range: any path on
/// the ground fits, and the geometry of a path within it (arc lengths, a preview or a
/// projection far beyond its ends) stays finite, which a path near f64::MAX does not (found
/// by the `path_file` fuzz target: points at 1e308 m gave an infinite preview point).
pub const COORDINATE_MAX: f64 = 1e8;

impl Path {
    /// Refuses fewer than two points, a non-finite coordinate or one beyond COORDINATE_MAX,
    /// and two consecutive points that coincide (the arc length would not strictly increase);
    /// the error names the point, counted from 1.
    pub fn new(points: Vec<[f64; 2]>) -> Result<Path, String> {
        if points.len() < 2 {
            return Err(format!("a path needs at least 2 points, this one has {}", points.len()));
        }
        let mut s = Vec::with_capacity(points.len());
        s.push(0.0);
        for (i, p) in points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(format!("point {} ({}, {}) is not finite", i + 1, p[0], p[1]));
            }
            if p[0].abs().max(p[1].abs()) > COORDINATE_MAX {
                return Err(format!(
                    "point {} ({}, {}) is more than {COORDINATE_MAX:e} m from the origin in x or y: not a path on the ground",
                    i + 1,
                    p[0],
                    p[1]
                ));
            }
            if i > 0 {
                let d = (p[0] - points[i - 1][0]).hypot(p[1] - points[i - 1][1]);
                let next = s[i - 1] + d;
                if d <= 0.0 || next <= s[i - 1] || !next.is_finite() {
                    return Err(format!(
                        "point {} ({}, {}) does not move on from point {}: the arc length must strictly increase",
                        i + 1,
                        p[0],
                        p[1],
                        i
                    ));
                }
                s.push(next);
            }
        }
        let boxes = (0..points.len() - 1)
            .step_by(CHUNK)
            .map(|i| {
                points[i..(i + CHUNK + 1).min(points.len())]
                    .iter()
                    .fold([f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY], |b, p| {
                        [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])]
                    })
            })
            .collect();
        Ok(Path { points, s, boxes })
    }

    pub fn length(&self) -> f64 {
        *self.s.last().expect("at least two points")
    }

    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    fn segment(&self, i: usize) -> ([f64; 2], [f64; 2], f64) {
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.s[i + 1] - self.s[i];
        (a, [(b[0] - a[0]) / len, (b[1] - a[1]) / len], len)
    }

    /// The nearest point of the path (extended straight beyond its ends) to `p`; of equally
    /// near points, the first along the path. The same as trying every segment in order: the
    /// runs of segments whose bounding box is farther than a distance already reached are
    /// skipped (the first and last runs never: their end segments extend beyond the box).
    pub fn project(&self, p: [f64; 2]) -> Projection {
        let gap2 = |b: &[f64; 4]| {
            let dx = (b[0] - p[0]).max(p[0] - b[2]).max(0.0);
            let dy = (b[1] - p[1]).max(p[1] - b[3]).max(0.0);
            dx * dx + dy * dy
        };
        // A distance reached: that of the run whose box is nearest, tried first.
        let nearest = (0..self.boxes.len()).min_by(|&a, &b| gap2(&self.boxes[a]).total_cmp(&gap2(&self.boxes[b])));
        let reached = self.project_runs(p, nearest.into_iter()).map_or(f64::INFINITY, |(d2, _)| d2);
        let last = self.boxes.len() - 1;
        let runs = (0..self.boxes.len()).filter(|&k| k == 0 || k == last || gap2(&self.boxes[k]) <= reached);
        self.project_runs(p, runs).expect("at least one segment").1
    }

    /// The nearest point over the segments of the runs `runs`, in that order, and its squared
    /// distance; of equally near points, the first tried.
    fn project_runs(&self, p: [f64; 2], runs: impl Iterator<Item = usize>) -> Option<(f64, Projection)> {
        let last = self.points.len() - 2;
        let mut best: Option<(f64, Projection)> = None;
        for k in runs {
            for i in k * CHUNK..((k + 1) * CHUNK).min(last + 1) {
                let (a, u, len) = self.segment(i);
                let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
                let along = dx * u[0] + dy * u[1];
                let t = match (i == 0, i == last) {
                    (true, true) => along,
                    (true, false) => along.min(len),
                    (false, true) => along.max(0.0),
                    (false, false) => along.clamp(0.0, len),
                };
                let (ex, ey) = (dx - t * u[0], dy - t * u[1]);
                let d2 = ex * ex + ey * ey;
                if best.is_none_or(|(b, _)| d2 < b) {
                    let side = u[0] * dy - u[1] * dx;
                    let lateral = (d2.sqrt()).copysign(if side == 0.0 { 1.0 } else { side });
                    best = Some((d2, Projection { s: self.s[i] + t, lateral, heading: u[1].atan2(u[0]) }));
                }
            }
        }
        best
    }

    /// The segment that holds arc length `s` (the first or last beyond the ends).
    pub fn segment_at(&self, s: f64) -> usize {
        match self.s.partition_point(|&si| si <= s) {
            0 => 0,
            k => (k - 1).min(self.points.len() - 2),
        }
    }

    /// The point at arc length `s` (straight on beyond the ends).
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let i = self.segment_at(s);
        let (a, u, _) = self.segment(i);
        let t = s - self.s[i];
        [a[0] + t * u[0], a[1] + t * u[1]]
    }

    /// The point at arc length `s`, as `point_at`, its segment searched from `segment` on (and
    /// left there): arc lengths visited in order cost a step or two each, not a bisection.
    pub fn point_near(&self, s: f64, segment: &mut usize) -> [f64; 2] {
        let last = self.points.len() - 2;
        let mut i = (*segment).min(last);
        while i > 0 && self.s[i] > s {
            i -= 1;
        }
        while i < last && self.s[i + 1] <= s {
            i += 1;
        }
        *segment = i;
        let (a, u, _) = self.segment(i);
        let t = s - self.s[i];
        [a[0] + t * u[0], a[1] + t * u[1]]
    }

    /// Direction of the path at arc length `s`, rad from the x axis: of the chord over
    /// [s - CURVATURE_WINDOW, s + CURVATURE_WINDOW]. Continuous in `s` (a segment's heading
    /// steps at every point); on a straight, and beyond the ends, the segment's.
    pub fn direction_at(&self, s: f64) -> f64 {
        let (a, b) = (self.point_at(s - CURVATURE_WINDOW), self.point_at(s + CURVATURE_WINDOW));
        (b[1] - a[1]).atan2(b[0] - a[0])
    }
}

/// Reads a path file: one point per line, `x,y` in m (spaces around the numbers allowed, a
/// semicolon or tab also separates); a first line that is not two numbers is a header; empty
/// lines are skipped. Errors give the line number, from 1.
pub fn parse_csv(text: &str) -> Result<Path, String> {
    let mut points = Vec::new();
    let mut lines = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split([',', ';', '\t']).map(str::trim).collect();
        let numbers: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        let header = points.is_empty() && lines.is_empty() && numbers.iter().all(Option::is_none);
        if header {
            lines.push(0);
            continue;
        }
        if fields.len() != 2 {
            return Err(format!("line {}: {} fields ({line:?}), a point is two: x,y", n + 1, fields.len()));
        }
        let mut xy = [0.0; 2];
        for (k, (field, number)) in fields.iter().zip(&numbers).enumerate() {
            match number {
                Some(v) if v.is_finite() => xy[k] = *v,
                Some(v) => return Err(format!("line {}: {} is {v}, not a finite number", n + 1, ["x", "y"][k])),
                None => return Err(format!("line {}: {} {field:?} is not a number", n + 1, ["x", "y"][k])),
            }
        }
        points.push(xy);
        lines.push(n + 1);
    }
    let data_lines: Vec<usize> = lines.into_iter().filter(|&l| l > 0).collect();
    if points.is_empty() {
        return Err("no points: the file has no line x,y".into());
    }
    Path::new(points).map_err(|e| {
        // Path counts points; the user counts lines.
        let mut msg = e.clone();
        if let Some(k) =
            e.strip_prefix("point ").and_then(|r| r.split(' ').next()).and_then(|k| k.parse::<usize>().ok())
        {
            if let Some(line) = data_lines.get(k - 1) {
                msg = String::new();
                let _ = write!(msg, "line {line}: {e}");
            }
        }
        msg
    })
}

/// Reads and parses the path file at `file`.
pub fn read_file(file: &std::path::Path) -> Result<Path, String> {
    let text =
        std::fs::read_to_string(file).map_err(|e| format!("cannot read the path file {}: {e}", file.display()))?;
    parse_csv(&text).map_err(|e| format!("the path file {}: {e}", file.display()))
}
