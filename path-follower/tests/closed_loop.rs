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
    let run = drive(&DEFAULT, &path, Car { x: 0.0, y: 1.0, yaw: 0.0, v: V100 }, 10.0);
    let after = |t: f64| run.iter().filter(move |s| s.t >= t);
    let overshoot = run.iter().map(|s| -s.car.y).fold(0.0, f64::max);
    let settled = after(4.0).map(|s| s.car.y.abs()).fold(0.0, f64::max);
    let end = run.last().unwrap();
    println!("straight line, 1 m offset at 100 km/h: overshoot {overshoot:.4} m, |y| after 4 s <= {settled:.2e} m");
    assert!(overshoot < 0.1, "overshoot {overshoot} m beyond the line");
    assert!(settled < 1e-3, "not settled after 4 s: {settled} m");
    assert!(end.car.y.abs() < 1e-6 && end.car.yaw.abs() < 1e-6, "{end:?}");
    // Moving towards the line all the way in: the error never grows back past its start.
    assert!(run.iter().all(|s| s.car.y <= 1.0 + 1e-12));
}

#[test]
fn converges_at_low_speed_too() {
    let path = Path::new(vec![[0.0, 0.0], [2000.0, 0.0]]).unwrap();
    let run = drive(&DEFAULT, &path, Car { x: 0.0, y: 0.5, yaw: 0.0, v: 5.0 }, 20.0);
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
    // MacAdam's law sees the path over vx T ahead and nothing beyond: a car on the straight,
    // at rest in its lane, with the arc further ahead than that, holds the wheel straight
    // (exactly: every previewed point is on the line the car drives along); once the arc is
    // inside the preview it steers into it, to the left.
    let path = straight_then_arc();
    let v = 10.0;
    let reach = v * DEFAULT.preview_time;
    let at = |x: f64| Pose { x, y: 0.0, yaw: 0.0, vx: v, vy: 0.0, yaw_rate: 0.0 };
    assert_eq!(driver::command(&DEFAULT, &path, &at(100.0 - reach - 0.5), 0.0), 0.0);
    assert!(driver::command(&DEFAULT, &path, &at(100.0 - reach / 2.0), 0.0) > 0.0);
}

/// A car nearly without tyre compliance (cornering stiffnesses 1e7 N/rad): the internal
/// model's response to a command held from rest is then the kinematic one, worked out here:
/// the wheel delta = u (1 - exp(-t / tau)), yaw rate vx delta / l, lateral velocity of O
/// b r, so the lateral position is Y(t) = (vx / l) (vx I2(t) + b I1(t)) u with
/// I1 = t - tau (1 - exp(-t / tau)), I2 = t^2 / 2 - tau t + tau^2 (1 - exp(-t / tau)).
const STIFF: Params = Params { model: driver::CarModel { caf: 1e9, car: 1e9, ..DEFAULT.model }, ..DEFAULT };

#[test]
fn the_command_is_macadams_optimum_for_an_offset() {
    // The car 0.5 m left of a straight path, along it, at rest in its lane: every previewed
    // point is 0.5 m to its right, and the optimal constant command is
    // -0.5 sum h_j / sum h_j^2 over the 20 preview points (MacAdam 1981), h_j = Y(t_j) / u.
    let path = Path::new(vec![[0.0, 0.0], [2000.0, 0.0]]).unwrap();
    let (v, e0) = (20.0, 0.5);
    let (m, tau, t) = (STIFF.model, STIFF.neuromuscular_lag, STIFF.preview_time);
    let l = m.a + m.b;
    let h = |t: f64| {
        let decay = 1.0 - (-t / tau).exp();
        let (i1, i2) = (t - tau * decay, t * t / 2.0 - tau * t + tau * tau * decay);
        v / l * (v * i2 + m.b * i1)
    };
    let hs: Vec<f64> = (1..=driver::PREVIEW_POINTS).map(|j| h(t * j as f64 / driver::PREVIEW_POINTS as f64)).collect();
    let expected = -e0 * hs.iter().sum::<f64>() / hs.iter().map(|x| x * x).sum::<f64>();
    let pose = Pose { x: 500.0, y: e0, yaw: 0.0, vx: v, vy: 0.0, yaw_rate: 0.0 };
    let u = driver::command(&STIFF, &path, &pose, 0.0);
    println!("offset {e0} m at {v} m/s: command {u:.6e} rad, closed form {expected:.6e} rad");
    assert!((u / expected - 1.0).abs() < 5e-4, "{u} against {expected}");
}

#[test]
fn on_an_arc_in_the_steady_state_the_command_is_the_steady_steer() {
    // The internal model in its own steady state on an arc of radius R: the front wheel angle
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
    assert!((u / steer - 1.0).abs() < 3e-3, "{u} against {steer}");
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

/// The defaults' previewTime (0.8 s, tuned on the chassis at 100 km/h on mu 0.8, where a
/// shorter one spins it) makes MacAdam's command, held over the whole interval in the
/// prediction, cut the bends: this car, which follows its steer at once, clears ISO 3888-1 at
/// 60 km/h and touches from 80 km/h with the defaults, from 90 km/h with a driver that knows
/// it (README, "ISO 3888-2", the table by speed).
#[test]
fn drives_iso_3888_1_at_60_kmh_without_touching_a_cone_and_stays_in_its_lanes_at_100() {
    for (name, p) in [("driver knowing the car", KNOWS_THE_CAR), ("defaults", DEFAULT)] {
        for (kmh, least) in [(60.0, 0.0), (100.0, -0.3)] {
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
            // At 100 km/h: cut bends, not a lost car (that would be metres off).
            assert!(r.clearance > least, "{name}, {kmh} km/h: clearance {} m", r.clearance);
        }
    }
}

/// What issue 12's ISO 3888-2 results lacked: a car with no tyres at all, driven with the
/// shipped defaults (whose internal model is the chassis, not this car) at low speed, clears
/// every cone of the obstacle avoidance course. With the earlier law (a kinematic feed-forward
/// anticipated by a fixed leadTime of 0.15 s) it did not from 30 km/h: its left side touched
/// the entry lane's last left cone (x = 12 m), where a car exactly on the reference line
/// passes at 0.065 m (0.122 m on the minimum-jerk line now). Now it clears at 20 and 30 km/h
/// (+0.124 m, +0.050 m) and touches from 40 km/h (-0.054 m): the defaults' previewTime, tuned
/// on the chassis, cuts the bend.
#[test]
fn a_car_without_tyres_clears_iso_3888_2_at_low_speed() {
    for kmh in [20.0, 30.0] {
        let r = course_run(Standard::Iso3888_2, &DEFAULT, kmh / 3.6);
        println!("ISO 3888-2 at {kmh} km/h, kinematic car, defaults: smallest cone clearance {:.3} m", r.clearance);
        assert!(r.done);
        assert!(r.clearance > 0.0, "{kmh} km/h: a cone was touched, clearance {} m", r.clearance);
    }
}

/// Not an acceptance test: previewTime was chosen on ISO 3888-1 at 100 km/h only; this prints
/// what they give on the obstacle avoidance course.
#[test]
fn reports_iso_3888_2() {
    for kmh in [40.0, 60.0, 80.0] {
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
    // The clearance must be able to fail: a driver whose wheel turns at 5 deg/s cannot
    // change lanes at 100 km/h.
    let slow = Params { steering_rate_max: 5f64.to_radians(), ..DEFAULT };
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
/// printed for the README (about 2 minutes: the nearly rigid internal model is stiff).
#[test]
#[ignore = "a report, about 2 minutes: run with --ignored --nocapture"]
fn reports_the_clearance_by_speed() {
    for (course, speeds) in
        [(Standard::Iso3888_2, [20.0, 30.0, 40.0, 50.0, 60.0]), (Standard::Iso3888_1, [60.0, 80.0, 90.0, 100.0, 120.0])]
    {
        for (name, p) in [("defaults", DEFAULT), ("knowing the car", KNOWS_THE_CAR)] {
            let row: Vec<String> = speeds
                .iter()
                .map(|&kmh| format!("{kmh} km/h {:+.3} m", course_run(course, &p, kmh / 3.6).clearance))
                .collect();
            println!("{course:?}, kinematic car, {name}: {}", row.join(", "));
        }
    }
}
