//! The control law closing the loop on a kinematic single-track model written here (not the
//! chassis): dX/dt = v cos(psi), dY/dt = v sin(psi), dpsi/dt = v tan(delta) / l, integrated
//! by classical Runge-Kutta with the steering held over each 1 ms step, as a co-simulation
//! master holds it.

use path_follower::course::Standard;
use path_follower::driver::{self, Params, Pose, DEFAULT};
use path_follower::follower_fmu::Geometry;
use path_follower::line::LINE_MARGIN_DEFAULT;
use path_follower::path::Path;

/// The test car's wheelbase: the chassis's a + b.
const L: f64 = 2.56;
const H: f64 = 1e-3;
const V100: f64 = 100.0 / 3.6;

#[derive(Debug, Clone, Copy)]
struct Car {
    x: f64,
    y: f64,
    yaw: f64,
    v: f64,
}

impl Car {
    fn yaw_rate(&self, delta: f64) -> f64 {
        self.v * delta.tan() / L
    }

    fn rates(&self, delta: f64) -> [f64; 3] {
        [self.v * self.yaw.cos(), self.v * self.yaw.sin(), self.yaw_rate(delta)]
    }

    fn moved(&self, k: [f64; 3], h: f64) -> Car {
        Car { x: self.x + h * k[0], y: self.y + h * k[1], yaw: self.yaw + h * k[2], v: self.v }
    }

    fn step(&self, delta: f64, h: f64) -> Car {
        let k1 = self.rates(delta);
        let k2 = self.moved(k1, h / 2.0).rates(delta);
        let k3 = self.moved(k2, h / 2.0).rates(delta);
        let k4 = self.moved(k3, h).rates(delta);
        let k = [0, 1, 2].map(|i| (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0);
        self.moved(k, h)
    }
}

/// One closed-loop sample.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    car: Car,
    sw: f64,
    yaw_rate: f64,
}

/// Drives `car` along `path` with `p` for `duration` s, the driver's command from the pose at
/// the start of each step.
fn drive(p: &Params, path: &Path, mut car: Car, duration: f64) -> Vec<Sample> {
    let mut sw = 0.0;
    let mut out = Vec::new();
    let n = (duration / H).round() as usize;
    for k in 0..=n {
        let delta = sw / p.steering_ratio;
        let yaw_rate = car.yaw_rate(delta);
        out.push(Sample { t: k as f64 * H, car, sw, yaw_rate });
        let pose = Pose { x: car.x, y: car.y, yaw: car.yaw, vx: car.v, vy: 0.0, yaw_rate };
        let u = p.steering_ratio * driver::command(p, path, &pose, delta);
        car = car.step(delta, H);
        sw = driver::advance(p, u, sw, H);
    }
    out
}

#[test]
fn converges_onto_a_straight_line_from_an_offset() {
    let path = Path::new(vec![[0.0, 0.0], [2000.0, 0.0]]).unwrap();
    // (From 1 m off, the commands exceed what the rate limit lets the hands do, and the loop,
    // designed without it, swings the car away: README, "Control law".)
    let run = drive(&DEFAULT, &path, Car { x: 0.0, y: 0.2, yaw: 0.0, v: V100 }, 10.0);
    let after = |t: f64| run.iter().filter(move |s| s.t >= t);
    let overshoot = run.iter().map(|s| -s.car.y).fold(0.0, f64::max);
    let settled = after(4.0).map(|s| s.car.y.abs()).fold(0.0, f64::max);
    let end = run.last().unwrap();
    println!("straight line, 0.2 m offset at 100 km/h: overshoot {overshoot:.4} m, |y| after 4 s <= {settled:.2e} m");
    assert!(overshoot < 0.02, "overshoot {overshoot} m beyond the line");
    assert!(settled < 1e-3, "not settled after 4 s: {settled} m");
    assert!(end.car.y.abs() < 1e-6 && end.car.yaw.abs() < 1e-6, "{end:?}");
    // Moving towards the line all the way in: the error never grows back past its start.
    assert!(run.iter().all(|s| s.car.y <= 0.2 + 1e-12));
}

#[test]
fn converges_at_low_speed_too() {
    let path = Path::new(vec![[0.0, 0.0], [2000.0, 0.0]]).unwrap();
    let run = drive(&DEFAULT, &path, Car { x: 0.0, y: 0.1, yaw: 0.0, v: 5.0 }, 20.0);
    let end = run.last().unwrap();
    assert!(end.car.y.abs() < 1e-4, "{end:?}");
}

/// A straight along x to x = 100 m, then a left arc of radius 20 m, as points every 0.25 m.
fn straight_then_arc() -> Path {
    let r = 20.0;
    let mut points: Vec<[f64; 2]> = (0..=400).map(|k| [k as f64 * 0.25, 0.0]).collect();
    points.extend((1..=200).map(|k| {
        let a = k as f64 * 0.25 / r;
        [100.0 + r * a.sin(), r * (1.0 - a.cos())]
    }));
    Path::new(points).unwrap()
}

#[test]
fn no_steer_on_the_path_until_the_bend_is_within_the_preview() {
    // The LQ preview sees the path over vx T ahead and nothing beyond: a car on the straight,
    // at rest in its lane, with the arc further ahead than that, holds the wheel straight
    // (exactly: every previewed point is on the line the car drives along); once the arc is
    // near (0.1 s ahead) it steers into it, to the left. (Further ahead the sign is the preview
    // gains': they alternate as they decay along the preview.)
    let path = straight_then_arc();
    let v = 10.0;
    let reach = v * DEFAULT.preview_time;
    let at = |x: f64| Pose { x, y: 0.0, yaw: 0.0, vx: v, vy: 0.0, yaw_rate: 0.0 };
    assert_eq!(driver::command(&DEFAULT, &path, &at(100.0 - reach - 0.5), 0.0), 0.0);
    assert!(driver::command(&DEFAULT, &path, &at(100.0 - v * 0.1), 0.0) > 0.0);
}

/// The internal model's matrices, typed from the README's equations: dz/dt = F z + g u,
/// z = (Y, psi, vy, r, delta).
fn model_matrices(p: &Params, v: f64) -> ([[f64; 5]; 5], [f64; 5]) {
    let driver::CarModel { mass: m, yaw_inertia: iz, a, b, caf, car } = p.model;
    let tau = p.neuromuscular_lag;
    (
        [
            [0.0, v, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, -(caf + car) / (m * v), -v - (a * caf - b * car) / (m * v), caf / m],
            [0.0, 0.0, -(a * caf - b * car) / (iz * v), -(a * a * caf + b * b * car) / (iz * v), a * caf / iz],
            [0.0, 0.0, 0.0, 0.0, -1.0 / tau],
        ],
        [0.0, 0.0, 0.0, 0.0, 1.0 / tau],
    )
}

/// exp(M h) of the 6 x 6 matrix [[F, g], [0, 0]] (Van Loan): exp(F h) and int_0^h exp(F s) g,
/// by squaring a Taylor series.
fn sampled(f: &[[f64; 5]; 5], g: &[f64; 5], h: f64) -> ([[f64; 5]; 5], [f64; 5]) {
    let mut m = [[0.0; 6]; 6];
    for i in 0..5 {
        m[i][..5].copy_from_slice(&f[i]);
        m[i][5] = g[i];
    }
    let squarings = 12;
    let hs = h / f64::from(1 << squarings);
    let mul = |a: &[[f64; 6]; 6], b: &[[f64; 6]; 6]| -> [[f64; 6]; 6] {
        std::array::from_fn(|i| std::array::from_fn(|j| (0..6).map(|k| a[i][k] * b[k][j]).sum()))
    };
    let mut e: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| (i == j) as u8 as f64));
    let mut term = e;
    for n in 1..20 {
        term = mul(&term, &m).map(|row| row.map(|x| x * hs / n as f64));
        for i in 0..6 {
            for j in 0..6 {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        e = mul(&e, &e);
    }
    (std::array::from_fn(|i| std::array::from_fn(|j| e[i][j])), std::array::from_fn(|i| e[i][5]))
}

#[test]
fn the_command_is_the_first_of_the_optimal_sequence() {
    // A second solution of the LQ preview problem: the car (perceived vy, r, delta) 0.5 m left
    // of a straight path, the cost sum_k (Y_k - w_k)^2 + steeringWeight (u_k - delta_k)^2
    // over 8 s of steps of LQ_STEP, the path's lateral position w_k = -0.5 m over the preview
    // and 0 beyond it (the LQ design takes the unseen road as the line the car is on), solved
    // as one least-squares problem in the whole command sequence (normal equations). Its
    // first command is the law's.
    let (v, e0) = (20.0, 0.5);
    let p = DEFAULT;
    let (f, g) = model_matrices(&p, v);
    let (a, b) = sampled(&f, &g, driver::LQ_STEP);
    let n_preview = (p.preview_time / driver::LQ_STEP).round() as usize;
    let steps = 400;
    let z0 = [0.0, 0.0, 0.1, 0.05, 0.01];
    // z_k = A^k z0 + sum_{i<k} A^(k-1-i) B u_i: the free part and the columns of the forced part.
    let mut free = vec![z0];
    let mut forced = vec![vec![[0.0; 5]; steps]];
    let apply = |z: &[f64; 5]| -> [f64; 5] { std::array::from_fn(|i| (0..5).map(|k| a[i][k] * z[k]).sum()) };
    for k in 1..=steps {
        free.push(apply(&free[k - 1]));
        let mut cols: Vec<[f64; 5]> = forced[k - 1].iter().map(&apply).collect();
        cols[k - 1] = b;
        forced.push(cols);
    }
    // Residual rows r = M u - d: (Y_k - w_k) for k = 1..steps, sqrt(w) (u_k - delta_k) for k = 0..steps-1.
    let sw = p.steering_weight.sqrt();
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    for k in 1..=steps {
        let w = if k <= n_preview { -e0 } else { 0.0 };
        rows.push((forced[k].iter().map(|c| c[0]).collect(), w - free[k][0]));
    }
    for k in 0..steps {
        let mut row: Vec<f64> = forced[k].iter().map(|c| -sw * c[4]).collect();
        row[k] += sw;
        rows.push((row, sw * free[k][4]));
    }
    let mut normal = vec![vec![0.0; steps + 1]; steps];
    for (row, d) in &rows {
        for i in 0..steps {
            if row[i] != 0.0 {
                for j in 0..steps {
                    normal[i][j] += row[i] * row[j];
                }
                normal[i][steps] += row[i] * d;
            }
        }
    }
    // Gaussian elimination (the matrix is symmetric positive definite: no pivoting needed).
    for c in 0..steps {
        for r in c + 1..steps {
            let f = normal[r][c] / normal[c][c];
            if f != 0.0 {
                let pivot = normal[c].clone();
                for (v, p) in normal[r][c..].iter_mut().zip(&pivot[c..]) {
                    *v -= f * p;
                }
            }
        }
    }
    let mut u = vec![0.0; steps];
    for r in (0..steps).rev() {
        let sum: f64 = (r + 1..steps).map(|j| normal[r][j] * u[j]).sum();
        u[r] = (normal[r][steps] - sum) / normal[r][r];
    }
    let path = Path::new(vec![[0.0, 0.0], [2000.0, 0.0]]).unwrap();
    let pose = Pose { x: 500.0, y: e0, yaw: 0.0, vx: v, vy: z0[2], yaw_rate: z0[3] };
    let law = driver::command(&p, &path, &pose, z0[4]);
    println!("offset {e0} m at {v} m/s: command {law:.6e} rad, first of the optimal sequence {:.6e} rad", u[0]);
    assert!((law / u[0] - 1.0).abs() < 1e-5, "{law} against {}", u[0]);
}

#[test]
fn on_an_arc_in_the_steady_state_the_command_is_the_steady_steer() {
    // The internal model in its own steady state on an arc of radius R (the cost weighs the
    // hands' rate, so holding the steer costs nothing): the front wheel angle
    // of the linear single-track model, l / R + (m / l) (b / Caf - a / Car) v^2 / R, the yaw
    // rate v / R and the lateral velocity of O r (b - m a v^2 / (l Car)), O on the arc with
    // its velocity along it. Held, that state drives along the arc: the command holds it.
    let (r, v) = (400.0, 20.0);
    let m = DEFAULT.model;
    let l = m.a + m.b;
    let steer = l / r + m.mass / l * (m.b / m.caf - m.a / m.car) * v * v / r;
    let yaw_rate = v / r;
    let vy = yaw_rate * (m.b - m.mass * m.a * v * v / (l * m.car));
    let points: Vec<[f64; 2]> = (0..=4000)
        .map(|k| {
            let a = k as f64 * 0.25 / r;
            [r * a.sin(), r * (1.0 - a.cos())]
        })
        .collect();
    let path = Path::new(points).unwrap();
    let a: f64 = 200.0 / r;
    let yaw = a - (vy / v).atan();
    let pose = Pose { x: r * a.sin(), y: r * (1.0 - a.cos()), yaw, vx: v, vy, yaw_rate };
    let u = driver::command(&DEFAULT, &path, &pose, steer);
    println!("arc R {r} m at {v} m/s: command {u:.6e} rad, steady steer {steer:.6e} rad");
    // Not exact: the design samples the model every LQ_STEP and sees the arc only over the
    // preview (with a 1.5 s preview the command is 15 % off, 3 s 0.4 %, 4 s 0.3 %).
    assert!((u / steer - 1.0).abs() < 5e-3, "{u} against {steer}");
}

/// The figures of a run through an ISO course.
struct CourseRun {
    clearance: f64,
    sw_max: f64,
    rate_max: f64,
    ay_max: f64,
    done: bool,
}

fn course_run(standard: Standard, p: &Params, v: f64) -> CourseRun {
    let (b, length) = (1.8, 4.7);
    let g = Geometry::iso(standard, b, length, LINE_MARGIN_DEFAULT, 0.0).unwrap();
    let run = drive(p, &g.path, Car { x: -40.0, y: 0.0, yaw: 0.0, v }, (g.length + 50.0) / v);
    let mut clearance = f64::INFINITY;
    for s in &run {
        let pose = Pose { x: s.car.x, y: s.car.y, yaw: s.car.yaw, vx: v, vy: 0.0, yaw_rate: s.yaw_rate };
        clearance = clearance.min(driver::cone_clearance(length, b, &pose, &g.cones).unwrap());
    }
    let sw_max = run.iter().map(|s| s.sw.abs()).fold(0.0, f64::max);
    let rate_max = run.windows(2).map(|w| (w[1].sw - w[0].sw).abs() / H).fold(0.0, f64::max);
    let ay_max = run.iter().map(|s| (v * s.yaw_rate).abs()).fold(0.0, f64::max);
    let done = run.last().unwrap().car.x > g.length;
    CourseRun { clearance, sw_max, rate_max, ay_max, done }
}

/// A driver that knows this car: its internal model is this car (O on the rear axle, so
/// a = L, b = 0; tyres 1e7 N/rad, nearly rigid: the internal model is then nearly kinematic),
/// not the chassis the defaults believe in.
const KNOWS_THE_CAR: Params =
    Params { model: driver::CarModel { caf: 1e7, car: 1e7, a: L, b: 0.0, ..DEFAULT.model }, ..DEFAULT };

/// The car without tyres, driven by the defaults (whose internal model is the chassis) and by
/// a driver that knows it, through ISO 3888-1 at 60 and 100 km/h: clear of every cone. With
/// MacAdam's law (the one before) on this line it touched at 60 km/h (-0.010 m): its command,
/// held over the preview in the prediction, cut the bends of a line that keeps only 0.1 m.
#[test]
fn drives_iso_3888_1_at_60_and_100_kmh_without_touching_a_cone() {
    for (name, p) in [("driver knowing the car", KNOWS_THE_CAR), ("defaults", DEFAULT)] {
        for kmh in [60.0, 100.0] {
            let r = course_run(Standard::Iso3888_1, &p, kmh / 3.6);
            println!(
                "ISO 3888-1 at {kmh} km/h, kinematic car, b = 1.8 m, 4.7 m long, {name}: smallest cone clearance {:.3} m, \
                 steering wheel peak {:.1} deg, rate peak {:.0} deg/s, v r peak {:.2} m/s2",
                r.clearance,
                r.sw_max.to_degrees(),
                r.rate_max.to_degrees(),
                r.ay_max
            );
            assert!(r.done, "{name}");
            assert!(r.rate_max <= p.steering_rate_max * (1.0 + 1e-9), "{name}");
            assert!(r.clearance > 0.0, "{name}, {kmh} km/h: clearance {} m", r.clearance);
        }
    }
}

/// What issue 12's ISO 3888-2 results lacked: a car with no tyres at all, driven with the
/// shipped defaults (whose internal model is the chassis, not this car), clears every cone of
/// the obstacle avoidance course, up to 60 km/h (the line's own bound on mu 0.8 is 60.5 km/h,
/// which this car, without tyres, does not have). With MacAdam's law on the lane centres it
/// touched from 40 km/h, on this line from 30 km/h.
#[test]
fn a_car_without_tyres_clears_iso_3888_2_up_to_60_kmh() {
    for kmh in [20.0, 40.0, 60.0] {
        let r = course_run(Standard::Iso3888_2, &DEFAULT, kmh / 3.6);
        println!("ISO 3888-2 at {kmh} km/h, kinematic car, defaults: smallest cone clearance {:.3} m", r.clearance);
        assert!(r.done);
        assert!(r.clearance > 0.0, "{kmh} km/h: a cone was touched, clearance {} m", r.clearance);
    }
}

/// Not an acceptance test: steeringWeight was chosen on ISO 3888-1 at 100 km/h only; this prints
/// what they give on the obstacle avoidance course.
#[test]
fn reports_iso_3888_2() {
    for kmh in [70.0, 80.0] {
        let r = course_run(Standard::Iso3888_2, &DEFAULT, kmh / 3.6);
        println!(
            "ISO 3888-2 at {kmh} km/h: smallest cone clearance {:.3} m, v r peak {:.2} m/s2",
            r.clearance, r.ay_max
        );
        assert!(r.done && r.clearance.is_finite());
    }
}

#[test]
fn a_slow_hand_touches_cones() {
    // The clearance must be able to fail: a driver whose wheel turns at 1 deg/s cannot
    // change lanes at 100 km/h.
    let slow = Params { steering_rate_max: 1f64.to_radians(), ..DEFAULT };
    let r = course_run(Standard::Iso3888_1, &slow, V100);
    assert!(r.clearance < 0.0, "clearance {}", r.clearance);
    assert!(r.rate_max <= slow.steering_rate_max * (1.0 + 1e-9), "rate {} deg/s", r.rate_max.to_degrees());
}

#[test]
fn the_steering_rate_limit_holds_and_the_lag_is_solved_exactly() {
    // A second solution of d sw/dt = clamp((u - sw)/tau, -R, R): explicit Euler with 1e-7 s steps.
    let p = DEFAULT;
    for (u, sw0, h) in [(3.0, 0.0, 0.05), (3.0, 0.0, 0.5), (-2.0, 1.0, 0.3), (0.5, 0.45, 0.2), (0.0, 0.0, 0.1)] {
        let exact = driver::advance(&p, u, sw0, h);
        let n = (h / 1e-7).round() as usize;
        let mut sw = sw0;
        for _ in 0..n {
            sw += 1e-7 * driver::steering_rate(&p, u, sw);
        }
        assert!((exact - sw).abs() < 1e-5, "u {u}, sw0 {sw0}, h {h}: exact {exact}, Euler {sw}");
        assert!((exact - sw0).abs() <= p.steering_rate_max * h * (1.0 + 1e-12), "rate limit broken");
    }
}

/// Not an acceptance test: the least cone clearance of this car on both courses with the
/// defaults (whose internal model is the chassis) and with a driver that knows this car,
/// printed for the README (about 15 s).
#[test]
#[ignore = "a report, about 15 s: run with --ignored --nocapture"]
fn reports_the_clearance_by_speed() {
    for (course, speeds) in [
        (Standard::Iso3888_2, [20.0, 40.0, 60.0, 70.0, 80.0]),
        (Standard::Iso3888_1, [60.0, 100.0, 120.0, 140.0, 160.0]),
    ] {
        for (name, p) in [("defaults", DEFAULT), ("knowing the car", KNOWS_THE_CAR)] {
            let row: Vec<String> = speeds
                .iter()
                .map(|&kmh| format!("{kmh} km/h {:+.3} m", course_run(course, &p, kmh / 3.6).clearance))
                .collect();
            println!("{course:?}, kinematic car, {name}: {}", row.join(", "));
        }
    }
}
