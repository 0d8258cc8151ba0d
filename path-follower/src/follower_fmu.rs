//! The driver as an FMU model: the variable table's parameters read from and written to the
//! driver, the course built from them, the steering state in both interfaces.
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use crate::course::{Standard, Track};
use crate::driver::{self, Gains, Params, Pose};
use crate::line::{reference_line, LINE_MARGIN_DEFAULT};
use crate::path::{self, Path};
use crate::variables::{Quantity, COURSE_FILE, COURSE_ISO3888_1, COURSE_ISO3888_2, TABLE, UNITS};
use fmu_export::fields::RealFields;
use fmu_export::{ByteReader, DefaultExperiment, FmuError, FmuModel, FmuResult, Notice, Table, Unit, Value};

/// coneClearance on a course without cones (a path file): farther than any car is long, so a
/// "no cone touched" test (clearance > 0) passes and a plot's axis shows it is not a distance.
pub const NO_CONES_CLEARANCE: f64 = 1000.0;

/// Spacing of the points of the ISO reference line, m: its chords depart from the spline by
/// less than 0.1 mm (curvature 0.02 1/m: 0.25^2 / 8 x 0.02 = 0.16 mm at the sharpest).
const ISO_POINT_SPACING: f64 = 0.25;

/// The path and cones the parameters describe.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    pub path: Path,
    /// Ground coordinates.
    pub cones: Vec<[f64; 2]>,
    pub length: f64,
}

impl Geometry {
    /// The ISO course `standard` for a car `vehicle_width` wide and `vehicle_length` long
    /// (the reference line depends on both: its footprint keeps `line_margin` from the cones),
    /// its entry line at `start_x`; an error if the lanes leave no room for that.
    pub fn iso(
        standard: Standard,
        vehicle_width: f64,
        vehicle_length: f64,
        line_margin: f64,
        start_x: f64,
    ) -> Result<Geometry, String> {
        let track = Track::new(standard, vehicle_width);
        let line = reference_line(&track, vehicle_width, vehicle_length, line_margin)?;
        let path = Path::new(line.points(start_x, ISO_POINT_SPACING))?;
        let cones = track.cones().into_iter().map(|[x, y]| [start_x + x, y]).collect();
        Ok(Geometry { path, cones, length: track.length() })
    }
}

/// The ISO geometries this process has built, newest last, by the bits of (vehicleWidth,
/// vehicleLength, lineMargin, courseStartX): the reference line is a linear programme solved in
/// tens of milliseconds (50 ms on ISO 3888-1), a pure function of these parameters, and masters
/// instantiate or reset the driver with the same ones for every run of a study (the boundary
/// tests' 2000 life cycles took 137 s of it).
type IsoKey = (Standard, [u64; 4]);
static ISO_GEOMETRIES: Mutex<Vec<(IsoKey, Arc<Geometry>)>> = Mutex::new(Vec::new());
/// Enough for both courses of a few vehicles; older ones are built again when asked for.
const ISO_GEOMETRIES_KEPT: usize = 8;

/// The ISO course of these parameters, from the process's memo or built (and kept) now.
fn iso_geometry(
    standard: Standard,
    width: f64,
    length: f64,
    margin: f64,
    start_x: f64,
) -> Result<Arc<Geometry>, String> {
    let key = (standard, [width, length, margin, start_x].map(f64::to_bits));
    // A panic elsewhere while the lock was held cannot leave the list half-written (push and
    // remove only), so a poisoned lock is still a good memo.
    let memo = || ISO_GEOMETRIES.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, g)) = memo().iter().find(|(k, _)| *k == key) {
        return Ok(g.clone());
    }
    // Built without the lock: other instances' lookups do not wait for the programme.
    let g = Arc::new(Geometry::iso(standard, width, length, margin, start_x)?);
    let mut kept = memo();
    if !kept.iter().any(|(k, _)| *k == key) {
        if kept.len() == ISO_GEOMETRIES_KEPT {
            kept.remove(0);
        }
        kept.push((key, g.clone()));
    }
    Ok(g)
}

#[derive(Debug, Clone)]
pub struct FollowerFmu {
    course: i32,
    path_file: String,
    vehicle_width: f64,
    vehicle_length: f64,
    course_start_x: f64,
    line_margin: f64,
    params: Params,
    pose: Pose,
    /// The steering-wheel angle, the one continuous state.
    steering_wheel_angle: f64,
    resources: PathBuf,
    /// Built from the parameters when first needed, dropped when one of them changes.
    geometry: Option<Arc<Geometry>>,
    /// The LQ gains for the last speed and parameters.
    gains: Option<Arc<Gains>>,
}

impl FollowerFmu {
    /// The course's path and cones, built (or the file read) if not yet.
    pub fn geometry(&mut self) -> FmuResult<Arc<Geometry>> {
        if let Some(g) = &self.geometry {
            return Ok(g.clone());
        }
        let g = match self.course {
            COURSE_ISO3888_1 | COURSE_ISO3888_2 => {
                let standard = if self.course == COURSE_ISO3888_1 { Standard::Iso3888_1 } else { Standard::Iso3888_2 };
                let (w, l, m) = (self.vehicle_width, self.vehicle_length, self.line_margin);
                iso_geometry(standard, w, l, m, self.course_start_x).map_err(FmuError::error)?
            }
            _ => {
                if self.path_file.is_empty() {
                    return Err("course = file needs a pathFile".into());
                }
                // An absolute pathFile stays as it is: join keeps it. Read again every time:
                // the file may have changed between runs.
                let file = self.resources.join(&self.path_file);
                let path = path::read_file(&file).map_err(FmuError::error)?;
                Arc::new(Geometry { length: path.length(), path, cones: Vec::new() })
            }
        };
        self.geometry = Some(g.clone());
        Ok(g)
    }

    fn command(&mut self) -> FmuResult<f64> {
        let g = self.geometry()?;
        let delta = self.steering_wheel_angle / self.params.steering_ratio;
        // The gains depend only on the parameters and vx (constant in a manoeuvre): computed
        // again only when one of them changes.
        let fresh = self.gains.as_ref().is_some_and(|k| k.vx == self.pose.vx.max(0.0) && k.params == self.params);
        if !fresh {
            self.gains = Some(Arc::new(Gains::new(&self.params, self.pose.vx)));
        }
        let gains = self.gains.as_ref().expect("just set");
        let u = self.params.steering_ratio * driver::command_with(gains, &g.path, &self.pose, delta);
        if u.is_finite() {
            Ok(u)
        } else {
            // The preview integrates the internal model at no more than 1e4 Runge-Kutta steps per
            // preview point: a model far stiffer than a car's (a neuromuscularLag of microseconds,
            // cornering stiffnesses of 1e12 N/rad) overflows instead of hanging the step.
            Err(format!(
                "the steering command is {u} for the pose {:?}: the internal model's prediction did not stay finite \
                 (is the model far stiffer than a car: neuromuscularLag, modelCorneringStiffnessFront/Rear?)",
                self.pose
            )
            .into())
        }
    }
}

/// The pose the inputs give and the parameters of the course and the driver are fields.
impl RealFields<Quantity> for FollowerFmu {
    fn real_field(&mut self, q: Quantity) -> Option<&mut f64> {
        let p = &mut self.params;
        Some(match q {
            Quantity::X => &mut self.pose.x,
            Quantity::Y => &mut self.pose.y,
            Quantity::Yaw => &mut self.pose.yaw,
            Quantity::Vx => &mut self.pose.vx,
            Quantity::Vy => &mut self.pose.vy,
            Quantity::YawRate => &mut self.pose.yaw_rate,
            Quantity::VehicleWidth => &mut self.vehicle_width,
            Quantity::VehicleLength => &mut self.vehicle_length,
            Quantity::CourseStartX => &mut self.course_start_x,
            Quantity::LineMargin => &mut self.line_margin,
            Quantity::PreviewTime => &mut p.preview_time,
            Quantity::SteeringWeight => &mut p.steering_weight,
            Quantity::PreviewDistanceMin => &mut p.preview_distance_min,
            Quantity::SteeringRatio => &mut p.steering_ratio,
            Quantity::SteeringRateMax => &mut p.steering_rate_max,
            Quantity::NeuromuscularLag => &mut p.neuromuscular_lag,
            Quantity::ModelMass => &mut p.model.mass,
            Quantity::ModelYawInertia => &mut p.model.yaw_inertia,
            Quantity::ModelFrontAxleDistance => &mut p.model.a,
            Quantity::ModelRearAxleDistance => &mut p.model.b,
            Quantity::ModelCorneringStiffnessFront => &mut p.model.caf,
            Quantity::ModelCorneringStiffnessRear => &mut p.model.car,
            _ => return None,
        })
    }
}

/// Whether a parameter shapes the path or the cones.
fn shapes_course(q: Quantity) -> bool {
    matches!(
        q,
        Quantity::Course
            | Quantity::PathFile
            | Quantity::VehicleWidth
            | Quantity::VehicleLength
            | Quantity::CourseStartX
            | Quantity::LineMargin
    )
}

impl FmuModel for FollowerFmu {
    type Key = Quantity;

    const MODEL_NAME: &'static str = "PathFollower";
    const MODEL_IDENTIFIER: &'static str = "PathFollower";
    const DESCRIPTION: &'static str =
        "Path-following driver (Sharp, Casanova and Symonds' LQ preview control on an internal linear single-track \
        model of the car, along the smoothest line whose footprint keeps lineMargin from the cones): neuromuscular \
        lag and steering-wheel rate limit; on the ISO 3888-1 or ISO 3888-2 course or a path file; steers the \
        front wheels and reports the clearance to the cones";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DOCUMENTATION: &'static str = include_str!("documentation.html");

    const TABLE: &'static Table<Quantity> = &TABLE;
    const UNITS: &'static [Unit] = &UNITS;

    fn default_experiment() -> DefaultExperiment {
        // The ISO 3888-1 course at 100 km/h with a run-up: about 6 s.
        DefaultExperiment { start_time: 0.0, stop_time: 8.0, step_size: 1e-3 }
    }

    fn new() -> Self {
        FollowerFmu {
            course: COURSE_ISO3888_1,
            path_file: String::new(),
            vehicle_width: 1.8,
            vehicle_length: 4.7,
            course_start_x: 0.0,
            line_margin: LINE_MARGIN_DEFAULT,
            params: driver::DEFAULT,
            pose: Pose::default(),
            steering_wheel_angle: 0.0,
            resources: PathBuf::new(),
            geometry: None,
            gains: None,
        }
    }

    fn set_resources(&mut self, dir: &std::path::Path) {
        self.resources = dir.to_path_buf();
        self.geometry = None;
    }

    fn get(&mut self, q: Quantity) -> FmuResult<Value> {
        let pose = self.pose;
        let real = |x: f64| Ok(Value::Real(x));
        match q {
            Quantity::Course => Ok(Value::Integer(self.course)),
            Quantity::PathFile => Ok(Value::String(self.path_file.clone())),
            Quantity::SteeringWheelAngle => real(self.steering_wheel_angle),
            Quantity::Delta => real(self.steering_wheel_angle / self.params.steering_ratio),
            Quantity::DerSteeringWheelAngle => {
                let u = self.command()?;
                real(driver::steering_rate(&self.params, u, self.steering_wheel_angle))
            }
            Quantity::LateralError => real(self.geometry()?.path.project([pose.x, pose.y]).lateral),
            Quantity::HeadingError => {
                real(driver::wrap(pose.yaw - self.geometry()?.path.project([pose.x, pose.y]).heading))
            }
            Quantity::ConeClearance => {
                let (l, w) = (self.vehicle_length, self.vehicle_width);
                real(driver::cone_clearance(l, w, &pose, &self.geometry()?.cones).unwrap_or(NO_CONES_CLEARANCE))
            }
            Quantity::CourseDone => {
                let g = self.geometry()?;
                Ok(Value::Boolean(g.path.project([pose.x, pose.y]).s >= g.path.length()))
            }
            Quantity::CourseLength => real(self.geometry()?.length),
            _ => self.get_field(q),
        }
    }

    fn set(&mut self, q: Quantity, value: Value) -> FmuResult {
        if shapes_course(q) {
            self.geometry = None;
        }
        match (q, value) {
            (Quantity::Course, Value::Integer(i)) => self.course = i,
            (Quantity::PathFile, Value::String(s)) => self.path_file = s,
            (_, v) => return self.set_field(q, v),
        }
        Ok(())
    }

    fn validate(&self) -> FmuResult {
        let mut problems = self.params.problems();
        if self.vehicle_width <= 0.0 {
            problems.push(format!("vehicleWidth = {} must be > 0", self.vehicle_width));
        }
        if self.vehicle_length <= 0.0 {
            problems.push(format!("vehicleLength = {} must be > 0", self.vehicle_length));
        }
        if self.line_margin < 0.0 {
            problems.push(format!("lineMargin = {} must be >= 0", self.line_margin));
        }
        if self.course == COURSE_FILE && self.path_file.is_empty() {
            problems.push("course = file needs a pathFile".into());
        }
        fmu_export::core::error::all_of(problems)
    }

    fn initialize(&mut self) -> FmuResult {
        // The path file is read here, so a missing or malformed file fails the initialization.
        self.geometry().map(|_| ())
    }

    fn do_step(&mut self, _time: f64, h: f64, _notify: &mut dyn FnMut(Notice)) -> FmuResult {
        let u = self.command()?;
        self.steering_wheel_angle = driver::advance(&self.params, u, self.steering_wheel_angle, h);
        Ok(())
    }

    fn write_internal_state(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.steering_wheel_angle.to_le_bytes());
    }

    fn read_internal_state(&mut self, bytes: &mut ByteReader) -> FmuResult {
        self.steering_wheel_angle = bytes.finite("steeringWheelAngle")?;
        Ok(())
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.steering_wheel_angle;
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> FmuResult {
        self.steering_wheel_angle = x[0];
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> FmuResult {
        let u = self.command()?;
        dx[0] = driver::steering_rate(&self.params, u, self.steering_wheel_angle);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo gives what building gives, for its own parameters only, and forgets the
    /// oldest past its size. (Start lines of -101 m and below: no other test asks for them.)
    #[test]
    fn iso_geometries_are_remembered_by_their_parameters() {
        let built = |w: f64, x: f64| Geometry::iso(Standard::Iso3888_2, w, 4.7, LINE_MARGIN_DEFAULT, x).unwrap();
        let first = iso_geometry(Standard::Iso3888_2, 1.8, 4.7, LINE_MARGIN_DEFAULT, -101.0).unwrap();
        assert_eq!(*first, built(1.8, -101.0));
        let again = iso_geometry(Standard::Iso3888_2, 1.8, 4.7, LINE_MARGIN_DEFAULT, -101.0).unwrap();
        assert!(Arc::ptr_eq(&first, &again), "the same parameters are built again");
        let narrower = iso_geometry(Standard::Iso3888_2, 1.7, 4.7, LINE_MARGIN_DEFAULT, -101.0).unwrap();
        assert_eq!(*narrower, built(1.7, -101.0));
        assert_ne!(*narrower, *first);
        let other_course = iso_geometry(Standard::Iso3888_1, 1.8, 4.7, LINE_MARGIN_DEFAULT, -101.0).unwrap();
        assert_ne!(other_course.length, first.length);
        for k in 0..ISO_GEOMETRIES_KEPT {
            iso_geometry(Standard::Iso3888_2, 1.8, 4.7, LINE_MARGIN_DEFAULT, -102.0 - k as f64).unwrap();
        }
        let rebuilt = iso_geometry(Standard::Iso3888_2, 1.8, 4.7, LINE_MARGIN_DEFAULT, -101.0).unwrap();
        assert!(!Arc::ptr_eq(&first, &rebuilt), "the memo keeps more than ISO_GEOMETRIES_KEPT");
        assert_eq!(*rebuilt, *first);
    }
}
