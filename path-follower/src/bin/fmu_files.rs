//! Prints a file generated from the variable table, for `cargo xtask fmu` (which runs
//! `<package>-files` of every FMU package); and `cones <iso3888_1|iso3888_2> <vehicleWidth_m>`,
//! the cone points of a course as CSV, for plots (the geometry lives only in this crate).
use std::process::ExitCode;

use path_follower::course::{cones_csv, Standard, Track};

fn cones(args: &[String]) -> Result<String, String> {
    let usage = "usage: path-follower-files cones <iso3888_1|iso3888_2> <vehicleWidth_m>";
    let [course, width] = args else { return Err(usage.into()) };
    let standard = match course.as_str() {
        "iso3888_1" => Standard::Iso3888_1,
        "iso3888_2" => Standard::Iso3888_2,
        other => return Err(format!("{other:?} is not a course with cones; {usage}")),
    };
    let b: f64 = width.parse().map_err(|_| format!("vehicle width {width:?} is not a number; {usage}"))?;
    if !(b.is_finite() && b > 0.0) {
        return Err(format!("vehicle width {b} m must be > 0"));
    }
    Ok(cones_csv(&Track::new(standard, b)))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("cones") {
        return match cones(&args[1..]) {
            Ok(csv) => {
                print!("{csv}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("{e}");
                ExitCode::FAILURE
            }
        };
    }
    fmu_export::files::main::<path_follower::ExportedModel>()
}
