//! The ISO 3888 test tracks: ISO 3888-1 (double lane change, 1999, confirmed in the 2018
//! edition) and ISO 3888-2 (obstacle avoidance, "moose test", 2011).
//!
//! Sources. The standards themselves are not public; their dimensions are taken as public
//! sources describe them: the BSI abstract of BS ISO 3888-2:2011 (section lengths fixed, lane
//! widths functions of the vehicle width, total length 61 m, cones with the track limits
//! tangential to their base circles) and the ISO 3888 helper of Project Chrono's
//! `demo_VEH_HMMWV_DoubleLaneChange.cpp` (section lengths, width formulas, offsets, cone
//! points); the ISO 3888-1 exit lane of 30 m (sections 5 and 6 of 15 m each, total 125 m) as in
//! MathWorks' Simscape Vehicle Templates (`sm_car_trajectory_double_lane_change_iso3888.m`).
//!
//! | | ISO 3888-1 | ISO 3888-2 |
//! |---|---|---|
//! | section 1 (entry lane) | 15 m, 1.1 b + 0.25 m | 12 m, 1.1 b + 0.25 m |
//! | section 2 (lane change) | 30 m | 13.5 m |
//! | section 3 (offset lane) | 25 m, 1.2 b + 0.25 m | 11 m, b + 1 m |
//! | section 4 (lane change back) | 25 m | 12.5 m |
//! | sections 5 (+ 6) (exit lane) | 15 + 15 m, 1.3 b + 0.25 m | 12 m, 1.3 b + 0.25 m, at least 3 m |
//! | lateral offset | 3.5 m, right edge of section 1 to right edge of section 3 | 1 m, left edge of section 1 to right edge of section 3 |
//! | exit lane | right edge in line with section 1's | right edge in line with section 1's |
//!
//! (b: vehicle width.) Readings differ on where the 3.5 m of ISO 3888-1 is measured: here
//! between the right lane edges of sections 1 and 3 (Chrono measures it from the entry lane's
//! centre line; the centre of section 3 then lies 1.115 m further left for b = 1.8 m). Course
//! frame: x along the course from the entry line, y to the left, the entry lane's centre at
//! y = 0; the manoeuvre turns left first.
//!
//! Cones are points on the lane edges (the track limits), at the start, middle and end of each
//! lane section (of both 15 m sections of the ISO 3888-1 exit lane), as in Chrono's helper:
//! a footprint that reaches a cone point has touched the cone's base circle, whose edge is
//! the track limit.
#![forbid(unsafe_code)]

/// Which standard's track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standard {
    /// ISO 3888-1, double lane change.
    Iso3888_1,
    /// ISO 3888-2, obstacle avoidance.
    Iso3888_2,
}

/// A section of the track bounded by cones: a straight lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lane {
    /// x of the lane's start, from the entry line.
    pub start: f64,
    pub length: f64,
    pub width: f64,
    /// y of the lane's centre line.
    pub centre: f64,
    /// Number of equal parts the cones divide each edge into (two per standard section).
    pub cone_intervals: usize,
}

impl Lane {
    pub fn end(&self) -> f64 {
        self.start + self.length
    }

    pub fn left_edge(&self) -> f64 {
        self.centre + self.width / 2.0
    }

    pub fn right_edge(&self) -> f64 {
        self.centre - self.width / 2.0
    }
}

/// A track: its three lanes in order along x; the lane changes lie between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    pub lanes: [Lane; 3],
}

/// Lateral offset of ISO 3888-1: right edge of section 1 to right edge of section 3.
pub const ISO3888_1_OFFSET: f64 = 3.5;
/// Lateral offset of ISO 3888-2: left edge of section 1 to right edge of section 3.
pub const ISO3888_2_OFFSET: f64 = 1.0;
/// ISO 3888-2: the exit lane is never narrower than this.
pub const ISO3888_2_EXIT_WIDTH_MIN: f64 = 3.0;

impl Track {
    /// The track for a vehicle `vehicle_width` wide (m).
    pub fn new(standard: Standard, vehicle_width: f64) -> Track {
        let b = vehicle_width;
        match standard {
            Standard::Iso3888_1 => {
                let (w1, w3, w5) = (1.1 * b + 0.25, 1.2 * b + 0.25, 1.3 * b + 0.25);
                let right = -w1 / 2.0;
                Track {
                    lanes: [
                        Lane { start: 0.0, length: 15.0, width: w1, centre: 0.0, cone_intervals: 2 },
                        Lane {
                            start: 45.0,
                            length: 25.0,
                            width: w3,
                            centre: right + ISO3888_1_OFFSET + w3 / 2.0,
                            cone_intervals: 2,
                        },
                        Lane { start: 95.0, length: 30.0, width: w5, centre: right + w5 / 2.0, cone_intervals: 4 },
                    ],
                }
            }
            Standard::Iso3888_2 => {
                let (w1, w3) = (1.1 * b + 0.25, b + 1.0);
                let w5 = (1.3 * b + 0.25).max(ISO3888_2_EXIT_WIDTH_MIN);
                Track {
                    lanes: [
                        Lane { start: 0.0, length: 12.0, width: w1, centre: 0.0, cone_intervals: 2 },
                        Lane {
                            start: 25.5,
                            length: 11.0,
                            width: w3,
                            centre: w1 / 2.0 + ISO3888_2_OFFSET + w3 / 2.0,
                            cone_intervals: 2,
                        },
                        Lane { start: 49.0, length: 12.0, width: w5, centre: -w1 / 2.0 + w5 / 2.0, cone_intervals: 2 },
                    ],
                }
            }
        }
    }

    /// From the entry line to the exit line.
    pub fn length(&self) -> f64 {
        self.lanes[2].end()
    }

    /// The cone points (x, y), left edge then right edge of each lane, in order along x.
    pub fn cones(&self) -> Vec<[f64; 2]> {
        self.sided_cones().into_iter().map(|(c, _)| c).collect()
    }

    /// The cones as `cones` lists them, each with the side of the car it must stay on: +1 for a
    /// lane's left edge (the cone left of the car), -1 for its right edge.
    pub fn sided_cones(&self) -> Vec<([f64; 2], f64)> {
        let mut out = Vec::new();
        for lane in &self.lanes {
            for (edge, side) in [(lane.left_edge(), 1.0), (lane.right_edge(), -1.0)] {
                for k in 0..=lane.cone_intervals {
                    out.push(([lane.start + lane.length * k as f64 / lane.cone_intervals as f64, edge], side));
                }
            }
        }
        out
    }
}

/// The cones as CSV: header `x,y`, one cone per line, m, in the course frame.
pub fn cones_csv(track: &Track) -> String {
    let mut out = String::from("x,y\n");
    for [x, y] in track.cones() {
        out.push_str(&format!("{x},{y}\n"));
    }
    out
}
