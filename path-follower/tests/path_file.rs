//! The path file reader and the polyline: good files, and bad ones refused with the line.

use path_follower::path::{parse_csv, read_file, Path};

use path_follower::course::Standard;
use path_follower::follower_fmu::Geometry;
use path_follower::line::LINE_MARGIN_DEFAULT;

#[test]
fn good_files_with_and_without_header() {
    let p = parse_csv("x,y\n0,0\n3,4\n3,10\n").unwrap();
    assert_eq!(p.points().len(), 3);
    assert_eq!(p.length(), 11.0);
    let q = parse_csv("0, 0\n\n 3 ; 4 \r\n").unwrap();
    assert_eq!(q.length(), 5.0);
}

fn error(text: &str) -> String {
    parse_csv(text).expect_err(text)
}

#[test]
fn bad_files_are_refused_with_the_line() {
    assert!(error("").contains("no points"));
    assert!(error("x,y\n").contains("no points"));
    assert!(error("x,y\n1,2\n").contains("at least 2 points"));
    let e = error("x,y\n0,0\n1,abc\n");
    assert!(e.contains("line 3") && e.contains("abc"), "{e}");
    let e = error("x,y\n0,0\nNaN,1\n");
    assert!(e.contains("line 3") && e.contains("finite"), "{e}");
    let e = error("x,y\n0,0\n1,inf\n");
    assert!(e.contains("line 3") && e.contains("finite"), "{e}");
    let e = error("x,y\n0,0\n\n5,0\n5,0\n");
    assert!(e.contains("line 5") && e.contains("strictly increase"), "{e}");
    let e = error("0,0\n1,2,3\n");
    assert!(e.contains("line 2") && e.contains("3 fields"), "{e}");
    // A second header is not a header.
    let e = error("x,y\n0,0\nx,y\n");
    assert!(e.contains("line 3"), "{e}");
}

#[test]
fn coordinates_beyond_a_path_on_the_ground_are_refused() {
    // The input the path_file fuzz target found: finite arc lengths, an infinite preview.
    let e = error(" 1.5e308,1\n1e308,0\n-3e108,1\n");
    assert!(e.contains("line 1") && e.contains("from the origin"), "{e}");
    let e = error("0,0\n1,-1.00000001e8\n");
    assert!(e.contains("line 2") && e.contains("1e8 m"), "{e}");
    // At the bound, and a preview far past the end, all finite.
    let p = parse_csv("-1e8,-1e8\n1e8,1e8\n-1e8,1e8\n").unwrap();
    let far = p.point_at(10.0 * p.length());
    assert!(far.iter().all(|v| v.is_finite()), "{far:?}");
    let q = p.project([1e8, -1e8]);
    assert!(q.s.is_finite() && q.lateral.is_finite(), "{q:?}");
}

#[test]
fn a_missing_file_names_itself() {
    let e = read_file(std::path::Path::new("/nonexistent/dir/path.csv")).unwrap_err();
    assert!(e.contains("/nonexistent/dir/path.csv") && e.contains("cannot read"), "{e}");
}

#[test]
fn projection_onto_a_polyline_and_beyond_its_ends() {
    // An L: (0,0) -> (10,0) -> (10,10).
    let p = Path::new(vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]).unwrap();
    let a = p.project([4.0, 1.5]);
    assert_eq!((a.s, a.lateral, a.heading), (4.0, 1.5, 0.0));
    let b = p.project([12.0, 6.0]);
    assert_eq!((b.s, b.lateral), (16.0, -2.0));
    assert!((b.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // Before the start and past the end, straight on.
    let c = p.project([-5.0, -1.0]);
    assert_eq!((c.s, c.lateral), (-5.0, -1.0));
    let d = p.project([9.0, 25.0]);
    assert_eq!((d.s, d.lateral), (35.0, 1.0));
    assert_eq!(p.point_at(-2.0), [-2.0, 0.0]);
    assert_eq!(p.point_at(13.0), [10.0, 3.0]);
    assert_eq!(p.point_at(24.0), [10.0, 14.0]);
}

/// The nearest point by trying every segment in order (the definition `Path::project` keeps
/// while skipping far runs of segments): (arc length, signed distance) of the first nearest.
fn brute_force(points: &[[f64; 2]], p: [f64; 2]) -> (f64, f64) {
    let last = points.len() - 2;
    let (mut best, mut s0) = (None::<(f64, f64, f64)>, 0.0);
    for i in 0..=last {
        let (a, b) = (points[i], points[i + 1]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let u = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
        let mut t = dx * u[0] + dy * u[1];
        if i > 0 {
            t = t.max(0.0);
        }
        if i < last {
            t = t.min(len);
        }
        let d2 = (dx - t * u[0]).powi(2) + (dy - t * u[1]).powi(2);
        if best.is_none_or(|(b2, _, _)| d2 < b2) {
            let side = u[0] * dy - u[1] * dx;
            best = Some((d2, s0 + t, d2.sqrt().copysign(if side == 0.0 { 1.0 } else { side })));
        }
        s0 += len;
    }
    let (_, s, lateral) = best.unwrap();
    (s, lateral)
}

#[test]
fn the_projection_is_the_nearest_point_over_every_segment() {
    // The ISO line, a spiral that passes near itself and a path of one segment, against the
    // brute force, at points spread over and around them (a fixed pseudo-random sequence).
    let iso = Geometry::iso(Standard::Iso3888_2, 1.8, 4.7, LINE_MARGIN_DEFAULT, 0.0).unwrap().path;
    let spiral: Vec<[f64; 2]> =
        (0..600).map(|k| k as f64 * 0.05).map(|a| [(5.0 + a) * a.cos(), (5.0 + a) * a.sin()]).collect();
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for points in [iso.points().to_vec(), spiral, vec![[0.0, 0.0], [3.0, 4.0]]] {
        let path = Path::new(points.clone()).unwrap();
        for _ in 0..3000 {
            let p = [next() * 120.0 - 40.0, next() * 80.0 - 40.0];
            let (s, lateral) = brute_force(&points, p);
            let q = path.project(p);
            assert!(
                (q.s - s).abs() < 1e-9 && (q.lateral - lateral).abs() < 1e-9,
                "{p:?}: {q:?} against ({s}, {lateral})"
            );
        }
    }
}
