//! The ISO 3888 tracks against the standards' dimensions, typed here from the table in
//! src/course.rs's sources (not computed by the crate): section lengths, lane widths for a given
//! vehicle width, offsets, total length; the cones (the reference line: tests/line.rs).

use path_follower::course::{cones_csv, Standard, Track};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn iso_3888_1_for_a_car_1_8_m_wide() {
    let t = Track::new(Standard::Iso3888_1, 1.8);
    let [a, b, c] = t.lanes;
    // Widths 1.1 b + 0.25, 1.2 b + 0.25, 1.3 b + 0.25 for b = 1.8 m.
    assert!(close(a.width, 2.23) && close(b.width, 2.41) && close(c.width, 2.59), "{:?}", t.lanes);
    // Sections 15, 30, 25, 25, 15 + 15 m: 125 m.
    assert!(close(a.start, 0.0) && close(a.end(), 15.0));
    assert!(close(b.start, 45.0) && close(b.end(), 70.0));
    assert!(close(c.start, 95.0) && close(c.end(), 125.0));
    assert!(close(t.length(), 125.0));
    // Entry lane centred on y = 0; the offset lane's right edge 3.5 m left of the entry's.
    assert!(close(a.centre, 0.0) && close(a.right_edge(), -1.115));
    assert!(close(b.right_edge(), -1.115 + 3.5) && close(b.left_edge(), 2.385 + 2.41));
    assert!(close(c.right_edge(), -1.115) && close(c.left_edge(), -1.115 + 2.59));
}

#[test]
fn iso_3888_2_for_cars_1_8_and_2_2_m_wide() {
    let t = Track::new(Standard::Iso3888_2, 1.8);
    let [a, b, c] = t.lanes;
    // 1.1 b + 0.25 = 2.23, b + 1 = 2.8, 1.3 b + 0.25 = 2.59 < 3 so 3 m.
    assert!(close(a.width, 2.23) && close(b.width, 2.8) && close(c.width, 3.0), "{:?}", t.lanes);
    // Sections 12, 13.5, 11, 12.5, 12 m: 61 m.
    assert!(close(a.end(), 12.0) && close(b.start, 25.5) && close(b.end(), 36.5) && close(c.start, 49.0));
    assert!(close(t.length(), 61.0));
    // The offset lane's right edge 1 m left of the entry lane's left edge; the exit lane's right
    // edge on the entry lane's.
    assert!(close(b.right_edge(), 1.115 + 1.0));
    assert!(close(c.right_edge(), -1.115));
    // A wider car: the exit lane is 1.3 b + 0.25 = 3.11 m.
    let wide = Track::new(Standard::Iso3888_2, 2.2);
    assert!(close(wide.lanes[2].width, 3.11) && close(wide.lanes[1].width, 3.2));
}

#[test]
fn cones_stand_on_the_lane_edges_at_the_section_ends_and_middles() {
    let t = Track::new(Standard::Iso3888_1, 1.8);
    let cones = t.cones();
    assert_eq!(cones.len(), 2 * (3 + 3 + 5));
    for x in [0.0, 7.5, 15.0, 45.0, 57.5, 70.0, 95.0, 102.5, 110.0, 117.5, 125.0] {
        let here: Vec<f64> = cones.iter().filter(|c| close(c[0], x)).map(|c| c[1]).collect();
        assert_eq!(here.len(), 2, "x = {x}: {here:?}");
        assert!(close((here[0] - here[1]).abs(), t.lanes.iter().find(|l| l.start <= x && x <= l.end()).unwrap().width));
    }
    let csv = cones_csv(&Track::new(Standard::Iso3888_2, 1.8));
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("x,y"));
    assert_eq!(lines.count(), 18);
    assert!(csv.contains("\n25.5,4.915\n"), "{csv}"); // the offset lane's left edge, 2.115 + 2.8
}
