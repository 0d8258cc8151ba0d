//! The reference line (src/line.rs): a car exactly on it keeps the margin from every cone, on
//! both courses and for cars 1.6 to 2.0 m wide; it is C2; its peak curvature is below that of
//! the lane centres joined by minimum-jerk quintics (the line before it), worked out here from
//! the quintic's closed form; and the physical speed bound sqrt(mu g / kappa_max) it implies.

use path_follower::course::{Standard, Track};
use path_follower::driver::{cone_clearance, Pose};
use path_follower::line::{reference_line, Line, LINE_MARGIN_DEFAULT};

const LENGTH: f64 = 4.7;
const G: f64 = 9.81;

/// The smallest clearance of a `width` x LENGTH car driven exactly along `line`, heading along
/// its tangent (central differences here, not the line's own slope), every cm from 10 m before
/// the entry line to 10 m past the exit line.
fn clearance_on(line: &Line, track: &Track, width: f64) -> f64 {
    let cones = track.cones();
    let n = ((track.length() + 20.0) * 100.0) as usize;
    (0..=n)
        .map(|i| i as f64 / 100.0 - 10.0)
        .map(|x| {
            let e = 1e-4;
            let slope = (line.y(x + e) - line.y(x - e)) / (2.0 * e);
            let pose = Pose { x, y: line.y(x), yaw: slope.atan(), ..Pose::default() };
            cone_clearance(LENGTH, width, &pose, &cones).unwrap()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The peak curvature of the line this one replaced: the lane centres joined across each gap
/// plus a car length by y0 + dy (10 u^3 - 15 u^4 + 6 u^5), whose peak |y''| is
/// 10 sqrt(3) / 3 dy / D^2 (at u = 1/2 -+ sqrt(3)/6).
fn centre_line_peak(track: &Track) -> f64 {
    let l = &track.lanes;
    (0..2)
        .map(|k| {
            let dy = (l[k + 1].centre - l[k].centre).abs();
            let d = l[k + 1].start - l[k].end() + LENGTH;
            10.0 * 3f64.sqrt() / 3.0 * dy / (d * d)
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_car_exactly_on_the_line_keeps_the_margin_from_every_cone() {
    for standard in [Standard::Iso3888_1, Standard::Iso3888_2] {
        for width in [1.6, 1.7, 1.8, 1.9, 2.0] {
            let track = Track::new(standard, width);
            let line = reference_line(&track, width, LENGTH, LINE_MARGIN_DEFAULT).unwrap();
            let c = clearance_on(&line, &track, width);
            // ... inside the lanes, not beside them: O on the near side of every cone.
            for ([xc, yc], side) in track.sided_cones() {
                assert!(side * (yc - line.y(xc)) > width / 2.0, "{standard:?}, b = {width} m: cone ({xc}, {yc})");
            }
            println!("{standard:?}, b = {width} m: least clearance on the line {c:.4} m");
            assert!(c >= LINE_MARGIN_DEFAULT - 1e-6, "{standard:?}, b = {width} m: {c} m");
        }
    }
}

#[test]
fn the_margin_is_what_keeps_the_car_off_the_cones() {
    // The check can fail: a line with no margin lets the footprint touch (its clearance is
    // about 0), and a line for a car 1.6 m wide sends a 2.0 m car into a cone.
    for standard in [Standard::Iso3888_1, Standard::Iso3888_2] {
        let track = Track::new(standard, 1.8);
        let bare = reference_line(&track, 1.8, LENGTH, 0.0).unwrap();
        let c = clearance_on(&bare, &track, 1.8);
        assert!((0.0..0.01).contains(&c), "{standard:?}: {c} m");
        let narrow = reference_line(&Track::new(standard, 2.0), 1.6, LENGTH, LINE_MARGIN_DEFAULT).unwrap();
        assert!(clearance_on(&narrow, &Track::new(standard, 2.0), 2.0) < 0.0, "{standard:?}");
    }
}

#[test]
fn a_margin_the_lanes_cannot_leave_is_an_error() {
    // ISO 3888-2's entry lane leaves 0.215 m either side of a 1.8 m car.
    let track = Track::new(Standard::Iso3888_2, 1.8);
    let e = reference_line(&track, 1.8, LENGTH, 0.25).unwrap_err();
    assert!(e.contains("lineMargin = 0.25"), "{e}");
}

#[test]
fn the_line_is_c2_straight_outside_the_course_and_below_the_old_peak_curvature() {
    for standard in [Standard::Iso3888_1, Standard::Iso3888_2] {
        let track = Track::new(standard, 1.8);
        let line = reference_line(&track, 1.8, LENGTH, LINE_MARGIN_DEFAULT).unwrap();
        // Straight along the entry lane's centre before the entry line and straight past the
        // exit line, inside the exit lane.
        for x in [-30.0, -1.0, 0.0] {
            assert_eq!((line.y(x), line.slope(x), line.curvature(x)), (0.0, 0.0, 0.0), "{standard:?} x = {x}");
        }
        let end = track.length();
        let exit = track.lanes[2];
        for x in [end, end + 1.0, end + 50.0] {
            assert!(line.slope(x).abs() < 1e-12 && line.curvature(x).abs() < 1e-12, "{standard:?} x = {x}");
            assert!((line.y(x) - line.y(end)).abs() < 1e-12);
        }
        assert!(exit.right_edge() + 0.9 < line.y(end) && line.y(end) < exit.left_edge() - 0.9);
        // C2: y, the heading and the curvature continuous everywhere (a jump would show as a
        // step between x - e and x + e far larger than their slopes times 2e).
        let e = 1e-9;
        let n = ((end + 2.0) * 100.0) as usize;
        let mut rate = 0.0f64;
        for i in 0..=n {
            let x = i as f64 / 100.0 - 1.0;
            for (f, tol) in [
                (&(|x| line.y(x)) as &dyn Fn(f64) -> f64, 1e-8),
                (&|x| line.slope(x), 1e-9),
                (&|x| line.curvature(x), 1e-9),
            ] {
                assert!((f(x + e) - f(x - e)).abs() < tol, "{standard:?}: a step at x = {x}");
            }
            rate = rate.max(((line.curvature(x + 0.005) - line.curvature(x - 0.005)) / 0.01).abs());
        }
        let peak = line.peak_curvature();
        let old = centre_line_peak(&track);
        // The smoothness the line minimises also bounds how fast its curvature changes: about
        // its peak per car length.
        assert!(rate * LENGTH < 1.1 * peak, "{standard:?}: curvature rate {rate} 1/m2, peak {peak} 1/m");
        let bound = |kappa: f64, mu: f64| (mu * G / kappa).sqrt() * 3.6;
        println!(
            "{standard:?}, b = 1.8 m: peak curvature {peak:.5} 1/m (lane centres + quintics {old:.5} 1/m); \
             speed bound sqrt(mu g / kappa): mu 0.8 {:.1} km/h (old {:.1}), mu 1.0 {:.1} km/h (old {:.1})",
            bound(peak, 0.8),
            bound(old, 0.8),
            bound(peak, 1.0),
            bound(old, 1.0)
        );
        assert!(peak < old, "{standard:?}: {peak} against {old}");
    }
}

#[test]
fn before_the_entry_line_the_path_is_the_entry_lane_centre_line() {
    // The FMU's path (the line as a polyline, continued straight beyond its ends): a car far
    // before the entry line is exactly its offset from y = 0 off it.
    use path_follower::follower_fmu::Geometry;
    for standard in [Standard::Iso3888_1, Standard::Iso3888_2] {
        let g = Geometry::iso(standard, 1.8, LENGTH, LINE_MARGIN_DEFAULT, 0.0).unwrap();
        for (x, y) in [(-200.0, 0.5), (-20.0, -3.0), (-0.1, 0.2)] {
            let p = g.path.project([x, y]);
            assert!((p.lateral - y).abs() < 1e-12 && p.heading == 0.0, "{standard:?} ({x}, {y}): {p:?}");
        }
    }
}
