//! The driver: LQ preview control on the driver's internal model of the car, behind a
//! first-order neuromuscular lag and a steering-wheel rate limit; and the clearance of the
//! car's footprint to the cones.
//!
//! The law is R. S. Sharp, D. Casanova and P. Symonds' (*A mathematical model for driver
//! steering control, with design, tuning and performance results*, Vehicle System Dynamics
//! 33(5), 2000, 289-326; D. J. Cole, A. J. Pick and A. M. C. Odhams, *Predictive and linear
//! quadratic methods for potential application to modelling driver steering control*, VSD
//! 44(3), 2006, 259-284): the driver holds an internal linear model of the car, sampled at
//! LQ_STEP, z+ = A z + B u, and the path ahead as a shift register of its lateral positions
//! w_1..w_N at the places the car will be 1..N steps on; the command minimises
//! sum_k (Y_k - w_0,k)^2 + steeringWeight u_k^2 over an infinite horizon. Unlike MacAdam's
//! optimal preview (the law before: one command held over the whole preview in the
//! prediction), the optimal future commands vary over the preview, so the car is not turned
//! into a bend early. The gains (`Gains`) come from the DARE of the model alone and the
//! closed loop's transpose powers (Tomizuka's preview regulator); they depend only on the
//! parameters and vx, so they are computed once per speed. The internal model is the linear
//! single-track model of docs/model-spec.md with the hands' lag in front of it, in the frame
//! of the car at t (X ahead, Y to the left, small angles):
//!
//! dY/dt = vx psi + vy,  dpsi/dt = r,
//! m (dvy/dt + vx r) = Fyf + Fyr,  Iz dr/dt = a Fyf - b Fyr,
//! Fyf = Caf (delta - (vy + a r) / vx),  Fyr = -Car (vy - b r) / vx,
//! d delta / dt = (u - delta) / neuromuscularLag,
//!
//! z(t) = (0, 0, vy, r, delta) from what the driver perceives (the car's lateral velocity and
//! yaw rate, and where the wheel is), w_j the lateral position, in that frame, of the path point
//! vx j LQ_STEP ahead (the small-angle problem is invariant under the change of frame). The
//! model's parameters are the driver's belief about the car, set once to the fixed chassis's
//! nominal linear values and never per chassis.
//!
//! The hands. The steering-wheel angle sw follows steeringRatio u through the first-order lag
//! of time constant `neuromuscularLag` (the neuromuscular lag of McRuer's crossover model, of
//! the order of 0.1 s), its rate limited to `steeringRateMax`:
//! d sw / dt = clamp((steeringRatio u - sw) / neuromuscularLag, -steeringRateMax, steeringRateMax).
//! In co-simulation the command is held over a step (the inputs are), and `advance` solves
//! this exactly; the rate limit is not in the internal model (the driver plans as if the hands
//! could follow).
#![forbid(unsafe_code)]

use crate::path::Path;

/// The driver's parameters, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// s: the preview horizon T of the LQ preview control (N = T / LQ_STEP points).
    pub preview_time: f64,
    /// rad^-2 per m^-2: the LQ cost's weight on the squared front-wheel command against the
    /// squared lateral error.
    pub steering_weight: f64,
    /// m: the shortest preview distance (at low speed the interval is this over vx).
    pub preview_distance_min: f64,
    /// The driver's internal model of the car.
    pub model: CarModel,
    /// Steering-wheel angle per front wheel angle.
    pub steering_ratio: f64,
    /// rad/s: the fastest the driver turns the wheel.
    pub steering_rate_max: f64,
    /// s: time constant of the neuromuscular lag.
    pub neuromuscular_lag: f64,
}

/// The linear single-track model the driver believes the car to be (docs/model-spec.md,
/// the fixed chassis: pack bolted, e1 = e2 = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarModel {
    /// kg
    pub mass: f64,
    /// kg m2, about O
    pub yaw_inertia: f64,
    /// m, O to the front axle
    pub a: f64,
    /// m, O to the rear axle
    pub b: f64,
    /// N/rad, front axle (positive)
    pub caf: f64,
    /// N/rad, rear axle (positive)
    pub car: f64,
}

/// m/s: the internal model's tyre slip angles are taken at no less than this speed (the
/// single-track model is singular at standstill; below it the model is nearly kinematic).
pub const MODEL_SPEED_MIN: f64 = 5.0;

/// m/s: the speed below which the preview interval stops growing (previewDistanceMin / this).
const PREVIEW_SPEED_MIN: f64 = 1.0;

/// Largest |eigenvalue| h of one Runge-Kutta step of the prediction: well inside RK4's
/// stability region, with an error far below what a driver's model could claim.
const RK4_REACH: f64 = 0.5;

/// The defaults. previewTime is tuned once on the FIXED chassis (packLocked, nonlinear mode) in
/// the ISO 3888-1 lane change at 100 km/h on mu 0.8 and never per chassis (demo/tune_driver.py);
/// the internal model is the fixed chassis's nominal linear single-track model
/// (docs/model-spec.md, Table 1 of the paper), the same for both chassis; the hands (lag,
/// rate limit) are human values, not tuned. See the README's "Defaults".
pub const DEFAULT: Params = Params {
    preview_time: 4.0,
    steering_weight: 0.1334,
    preview_distance_min: 1.0,
    model: CarModel { mass: 1570.0, yaw_inertia: 2230.0, a: 1.25, b: 1.31, caf: 124_896.0, car: 197_736.0 },
    steering_ratio: 16.9,
    steering_rate_max: 800.0 * std::f64::consts::PI / 180.0,
    neuromuscular_lag: 0.1,
};

impl Params {
    /// What is wrong with these parameters, for the user. (NaN never gets this far: the FMU
    /// refuses non-finite values when they are set.)
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let m = &self.model;
        for (name, v) in [
            ("previewTime", self.preview_time),
            ("previewDistanceMin", self.preview_distance_min),
            ("steeringWeight", self.steering_weight),
            ("modelMass", m.mass),
            ("modelYawInertia", m.yaw_inertia),
            ("modelFrontAxleDistance", m.a),
            ("modelRearAxleDistance", m.b),
            ("modelCorneringStiffnessFront", m.caf),
            ("modelCorneringStiffnessRear", m.car),
            ("steeringRatio", self.steering_ratio),
            ("steeringRateMax", self.steering_rate_max),
            ("neuromuscularLag", self.neuromuscular_lag),
        ] {
            if v <= 0.0 {
                out.push(format!("{name} = {v} must be > 0"));
            }
        }
        out
    }
}

/// What the driver sees of the car: the pose of O and its motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub vx: f64,
    /// Lateral velocity of O in the car's frame (the direction of travel the driver sees).
    pub vy: f64,
    pub yaw_rate: f64,
}

/// The angle wrapped into [-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w.is_finite() {
        w
    } else {
        0.0
    }
}

/// The internal model's state (Y, psi, vy, r, delta) in the car's frame at t.
type State = [f64; 5];

/// The internal model at one speed: dz/dt = F z + g u.
struct Internal {
    f: [[f64; 5]; 5],
    g: State,
}

impl Internal {
    /// At the speed `vx`, the slip angles taken at no less than MODEL_SPEED_MIN.
    fn new(m: &CarModel, vx: f64, tau: f64) -> Internal {
        let CarModel { mass, yaw_inertia: iz, a, b, caf, car } = *m;
        let vs = vx.max(MODEL_SPEED_MIN);
        Internal {
            f: [
                [0.0, vx, 1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, -(caf + car) / (mass * vs), -(a * caf - b * car) / (mass * vs) - vx, caf / mass],
                [0.0, 0.0, -(a * caf - b * car) / (iz * vs), -(a * a * caf + b * b * car) / (iz * vs), a * caf / iz],
                [0.0, 0.0, 0.0, 0.0, -1.0 / tau],
            ],
            g: [0.0, 0.0, 0.0, 0.0, 1.0 / tau],
        }
    }

    fn rate(&self, z: &State, u: f64) -> State {
        std::array::from_fn(|i| self.f[i].iter().zip(z).map(|(fi, zi)| fi * zi).sum::<f64>() + self.g[i] * u)
    }

    /// The model's spectral radius, 1/s: its matrix is block triangular, so its eigenvalues
    /// are those of the (vy, r) block, 0 twice and -1 / neuromuscularLag.
    fn fastest(&self) -> f64 {
        let (p, q, r, t) = (self.f[2][2], self.f[2][3], self.f[3][2], self.f[3][3]);
        let (half_trace, det) = ((p + t) / 2.0, p * t - q * r);
        let disc = half_trace * half_trace - det;
        let tyres = if disc >= 0.0 { half_trace.abs() + disc.sqrt() } else { det.sqrt() };
        tyres.max(-self.f[4][4])
    }

    fn rk4(&self, z: &State, u: f64, h: f64) -> State {
        let add = |z: &State, k: &State, c: f64| -> State { std::array::from_fn(|i| z[i] + c * k[i]) };
        let k1 = self.rate(z, u);
        let k2 = self.rate(&add(z, &k1, h / 2.0), u);
        let k3 = self.rate(&add(z, &k2, h / 2.0), u);
        let k4 = self.rate(&add(z, &k3, h), u);
        std::array::from_fn(|i| z[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }
}

/// s: the sampling period of the LQ design and the spacing in time of the preview points.
pub const LQ_STEP: f64 = 0.02;

/// The most preview points (a preview of 20 s at LQ_STEP): only previewDistanceMin at a
/// crawl asks for more, and the gains have long decayed by then.
const PREVIEW_POINTS_MAX: usize = 1000;

/// Riccati iterations before the DARE is taken as settled (it settles in a few hundred at
/// the speeds of the manoeuvres).
const DARE_ITERATIONS: usize = 200_000;

/// The LQ preview controller at one speed: u = -k . (vy, r, delta) + sum_j preview_j f_j.
/// It depends only on the parameters and vx: computed once per speed (`Gains::new`), then a
/// command costs the path points and a dot product.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    /// The speed and parameters these gains are for.
    pub vx: f64,
    pub params: Params,
    /// Feedback on the internal model's (vy, r, delta) (Y and psi are 0 in the car's frame).
    pub state: [f64; 3],
    /// Feed-forward on the path's lateral position at vx j LQ_STEP ahead, j = 1..N.
    pub preview: Vec<f64>,
}

type Matrix = [[f64; 5]; 5];

fn mat_mul(a: &Matrix, b: &Matrix) -> Matrix {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..5).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &Matrix) -> Matrix {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

fn mat_vec(a: &Matrix, v: &State) -> State {
    std::array::from_fn(|i| (0..5).map(|k| a[i][k] * v[k]).sum())
}

fn dot(a: &State, b: &State) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Gains {
    /// Sharp, Casanova and Symonds' LQ preview control (the discrete-time preview regulator of
    /// Tomizuka): the internal model sampled at LQ_STEP (z+ = A z + B u), the path ahead as a
    /// shift register w_1..w_N of lateral positions where the car will be j steps on, the
    /// cost sum_k (Y_k - w_0,k)^2 + steeringWeight (u_k - delta_k)^2. Its solution separates: the
    /// feedback k = (r + B'PB)^-1 B'PA from the DARE of the model alone (Q = C'C, C = e_Y),
    /// and the preview gains preview_j = (r + B'PB)^-1 B' (A - B k)'^(j-1) C'.
    pub fn new(p: &Params, vx: f64) -> Gains {
        let vx = vx.max(0.0);
        // The model cannot move Y at rest: the design speed has a floor (the preview too).
        let vd = vx.max(PREVIEW_SPEED_MIN);
        let model = Internal::new(&p.model, vd, p.neuromuscular_lag);
        let substeps = (LQ_STEP * model.fastest() / RK4_REACH).ceil().clamp(1.0, 1e4) as usize;
        let h = LQ_STEP / substeps as f64;
        let sample = |mut z: State, u: f64| {
            for _ in 0..substeps {
                z = model.rk4(&z, u, h);
            }
            z
        };
        // A's columns: the free responses from the unit states; B: from rest under u = 1.
        let columns: [State; 5] = std::array::from_fn(|j| sample(std::array::from_fn(|i| (i == j) as u8 as f64), 0.0));
        let b = sample([0.0; 5], 1.0);
        // The input of the design is the hands' rate, v = u - delta (u = v + delta): holding
        // the wheel still costs nothing, so a steady bend is followed without a bias (a weight
        // on u itself pulls the car inside every bend by the steer it saves).
        let a: Matrix =
            std::array::from_fn(|i| std::array::from_fn(|j| columns[j][i] + if j == 4 { b[i] } else { 0.0 }));
        let r = p.steering_weight;
        let mut q: Matrix = [[0.0; 5]; 5];
        q[0][0] = 1.0;
        let at = transpose(&a);
        let mut pm = q;
        let mut k = [0.0; 5];
        let mut bpb = 0.0;
        for _ in 0..DARE_ITERATIONS {
            let pb = mat_vec(&pm, &b);
            bpb = dot(&b, &pb);
            // k = B'PA / (r + B'PB): the row B'P A.
            let bpa: State = std::array::from_fn(|j| (0..5).map(|i| pb[i] * a[i][j]).sum());
            k = bpa.map(|v| v / (r + bpb));
            let apa = mat_mul(&at, &mat_mul(&pm, &a));
            let next: Matrix =
                std::array::from_fn(|i| std::array::from_fn(|j| q[i][j] + apa[i][j] - bpa[i] * bpa[j] / (r + bpb)));
            let change = (0..25).map(|n| (next[n / 5][n % 5] - pm[n / 5][n % 5]).abs()).fold(0.0, f64::max);
            let size = (0..25).map(|n| next[n / 5][n % 5].abs()).fold(0.0, f64::max);
            pm = next;
            if change <= 1e-13 * size || !size.is_finite() {
                break;
            }
        }
        let horizon = p.preview_time.max(p.preview_distance_min / vd);
        let n = ((horizon / LQ_STEP).round() as usize).clamp(1, PREVIEW_POINTS_MAX);
        let closed: Matrix = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] - b[i] * k[j]));
        let closed_t = transpose(&closed);
        let mut v: State = [1.0, 0.0, 0.0, 0.0, 0.0];
        let mut preview = Vec::with_capacity(n);
        for _ in 0..n {
            preview.push(dot(&b, &v) / (r + bpb));
            v = mat_vec(&closed_t, &v);
        }
        Gains { vx, params: *p, state: [k[2], k[3], k[4] - 1.0], preview }
    }
}

/// The front wheel angle the law commands (rad), with the gains for the pose's speed; the
/// command on the steering wheel is steeringRatio times it. `delta` is the front wheel angle
/// now (steeringWheelAngle / steeringRatio).
pub fn command(p: &Params, path: &Path, pose: &Pose, delta: f64) -> f64 {
    command_with(&Gains::new(p, pose.vx), path, pose, delta)
}

/// The command with gains computed before (for this speed: `gains.vx` should be `pose.vx`).
pub fn command_with(gains: &Gains, path: &Path, pose: &Pose, delta: f64) -> f64 {
    let vx = gains.vx.max(PREVIEW_SPEED_MIN);
    let s0 = path.project([pose.x, pose.y]).s;
    let (c, s) = (pose.yaw.cos(), pose.yaw.sin());
    let mut u = -(gains.state[0] * pose.vy + gains.state[1] * pose.yaw_rate + gains.state[2] * delta);
    let mut segment = path.segment_at(s0);
    for (j, gj) in gains.preview.iter().enumerate() {
        // The path point where the car will be j + 1 steps on, along the path (for the small
        // angles of the design the same as ahead along X; unlike a point found by its X, it
        // exists however far the path turns within the preview).
        let q = path.point_near(s0 + vx * LQ_STEP * (j + 1) as f64, &mut segment);
        let (ex, ey) = (q[0] - pose.x, q[1] - pose.y);
        let lateral = -s * ex + c * ey;
        u += gj * lateral;
    }
    u
}

/// d sw / dt for the command `u` at the steering-wheel angle `sw`.
pub fn steering_rate(p: &Params, u: f64, sw: f64) -> f64 {
    ((u - sw) / p.neuromuscular_lag).clamp(-p.steering_rate_max, p.steering_rate_max)
}

/// The steering-wheel angle `h` after `sw` with the command `u` held: at the rate limit until
/// the lag's own rate falls below it, then exponentially; exact.
pub fn advance(p: &Params, u: f64, sw: f64, h: f64) -> f64 {
    let (tau, rmax) = (p.neuromuscular_lag, p.steering_rate_max);
    let e = u - sw;
    let band = rmax * tau;
    if e.abs() <= band {
        return u - e * (-h / tau).exp();
    }
    let ramp = (e.abs() - band) / rmax;
    if h <= ramp {
        return sw + rmax.copysign(e) * h;
    }
    u - band.copysign(e) * (-(h - ramp) / tau).exp()
}

/// Signed distance from the point (px, py) to the rectangle `length` x `width` centred at
/// (cx, cy) along `yaw`: positive outside, zero on the edge, negative inside (minus the
/// depth to the nearest edge).
pub fn rectangle_distance(length: f64, width: f64, centre: [f64; 2], yaw: f64, point: [f64; 2]) -> f64 {
    let (c, s) = (yaw.cos(), yaw.sin());
    let (ex, ey) = (point[0] - centre[0], point[1] - centre[1]);
    let (dx, dy) = (c * ex + s * ey, -s * ex + c * ey);
    let qx = dx.abs() - length / 2.0;
    let qy = dy.abs() - width / 2.0;
    if qx > 0.0 || qy > 0.0 {
        qx.max(0.0).hypot(qy.max(0.0))
    } else {
        qx.max(qy)
    }
}

/// The smallest distance from the footprint to any cone (points); `None` without cones.
pub fn cone_clearance(length: f64, width: f64, pose: &Pose, cones: &[[f64; 2]]) -> Option<f64> {
    cones.iter().map(|&k| rectangle_distance(length, width, [pose.x, pose.y], pose.yaw, k)).reduce(f64::min)
}
