//! What one steering command costs: the LQ preview law with its gains computed once per speed
//! (as the FMU holds them), against computing the gains every time, and the one-off costs of
//! the gains and of the reference line, and the projection of O a command starts with. `cargo bench -p path-follower --bench command`.

use std::hint::black_box;

use criterion::Criterion;
use path_follower::course::{Standard, Track};
use path_follower::driver::{command, command_with, Gains, Pose, DEFAULT};
use path_follower::follower_fmu::Geometry;
use path_follower::line::{reference_line, LINE_MARGIN_DEFAULT};

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let v = 100.0 / 3.6;
    let g = Geometry::iso(Standard::Iso3888_1, 1.8, 4.7, LINE_MARGIN_DEFAULT, 0.0).unwrap();
    // In the first lane change, 0.1 m off the line, turning.
    let pose = Pose { x: 25.0, y: 0.6, yaw: 0.05, vx: v, vy: -0.05, yaw_rate: 0.1 };
    let gains = Gains::new(&DEFAULT, v);
    c.bench_function("command, gains cached", |b| {
        b.iter(|| command_with(black_box(&gains), &g.path, black_box(&pose), black_box(0.01)))
    });
    c.bench_function("command, gains computed each time", |b| {
        b.iter(|| command(black_box(&DEFAULT), &g.path, black_box(&pose), black_box(0.01)))
    });
    c.bench_function("projection of O on the line", |b| b.iter(|| g.path.project(black_box([pose.x, pose.y]))));
    c.bench_function("gains at one speed", |b| b.iter(|| Gains::new(black_box(&DEFAULT), black_box(v))));
    for (name, standard) in [("ISO 3888-1", Standard::Iso3888_1), ("ISO 3888-2", Standard::Iso3888_2)] {
        let track = Track::new(standard, 1.8);
        c.bench_function(&format!("reference line, {name}"), |b| {
            b.iter(|| reference_line(black_box(&track), 1.8, 4.7, LINE_MARGIN_DEFAULT).unwrap())
        });
    }
    c.final_summary();
}
