//! The parameters of the nonlinear chassis that the paper does not give (model-spec
//! section 8), with the typical values of a 1570 kg saloon and where each comes from.

use std::f64::consts::PI;

use crate::model::params::Violations;

const DEG: f64 = PI / 180.0;

/// Everything the nonlinear mode adds to [`crate::model::Params`], in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearParams {
    /// Height of the centre of mass above the ground (m). 0.50 m: Gillespie, "Fundamentals of
    /// Vehicle Dynamics", passenger cars about 0.5-0.6 m; an EV with an underfloor pack sits at
    /// the low end.
    pub cg_height: f64,
    /// Front track width (m). 1.55 m: Milliken & Milliken RCVD ch. 18 example saloons 1.45-1.6 m.
    pub track_front: f64,
    /// Rear track width (m), as the front.
    pub track_rear: f64,
    /// Front axle's share of the total roll stiffness, (0, 1). 0.6: RCVD ch. 18, road cars
    /// 0.55-0.65 front share for stable understeer.
    pub roll_stiffness_front_share: f64,
    /// Magic Formula shape factor C of the lateral force, front and rear axle. 1.3: Pacejka,
    /// "Tire and Vehicle Dynamics" 3rd ed., ch. 4 (side force C about 1.3).
    pub mf_shape: [f64; 2],
    /// Magic Formula curvature factor E, front and rear, <= 1. -1.0: Pacejka 3rd ed., the
    /// example car tyre of its appendix has pEy1 of about -1 (a gradual fall past the peak).
    pub mf_curvature: [f64; 2],
    /// Degression of the cornering stiffness with load, eps in
    /// K(Fz) = K0 (Fz/Fz0) (1 - eps (Fz/Fz0 - 1)), 0 <= eps < 1. 0.3: a passenger tyre at twice
    /// its nominal load gives 1.2-1.4 times the nominal stiffness (Pacejka 3rd ed. ch. 4 pKy1/pKy2
    /// curve of the example tyre: about 1.25 -> eps 0.37; Gillespie fig. 6.5: about 1.4 -> 0.3).
    pub load_sensitivity: f64,
    /// Lateral relaxation length of the front / rear tyres (m). 0.5 m: Pacejka 3rd ed. ch. 7,
    /// of the order of the wheel radius, 0.3-0.7 m for car tyres at nominal load.
    pub relaxation_front: f64,
    pub relaxation_rear: f64,
    /// Time constant of the lateral load transfer behind the lateral force (s) (the roll
    /// dynamics the single-track model does not carry). 0.05 s: roll mode 1.5-2 Hz with
    /// damping ratio 0.3-0.5 (Gillespie ch. 7; RCVD ch. 16) lags by 2 zeta / omega_n of about
    /// 0.07 s, of which the geometric (roll-centre) part is instantaneous.
    pub load_transfer_lag: f64,
    /// Rotational stiffness of the pack's end stop past the stroke [N m/rad]. 5e6: the pack
    /// (Izb = 328 kg m2) rings at about 20 Hz on it, a stiff rubber bump stop.
    pub stop_stiffness: f64,
    /// Rotational damping of the end stop at full engagement [N m s/rad]. 2.5e4: damping ratio
    /// about 0.3 on the stop (rubber bump stops are lightly damped).
    pub stop_damping: f64,
    /// Penetration over which the stop's damping engages (rad); keeps the stop moment continuous
    /// at contact (a damper that switches on at contact would jump by c * rate). 0.05 deg.
    pub stop_damping_onset: f64,
}

impl Default for NonlinearParams {
    fn default() -> Self {
        NonlinearParams {
            cg_height: 0.50,
            track_front: 1.55,
            track_rear: 1.55,
            roll_stiffness_front_share: 0.6,
            mf_shape: [1.3, 1.3],
            mf_curvature: [-1.0, -1.0],
            load_sensitivity: 0.3,
            relaxation_front: 0.5,
            relaxation_rear: 0.5,
            load_transfer_lag: 0.05,
            stop_stiffness: 5.0e6,
            stop_damping: 2.5e4,
            stop_damping_onset: 0.05 * DEG,
        }
    }
}

/// Road friction of the paper's step steers as fitted by `examples/nonlinear_study.rs`
/// (choice M, as printed); an input of the model, not a parameter.
pub const TABLE7_FIT_ROAD_MU: f64 = 0.8331;

impl NonlinearParams {
    /// The defaults with the four values fitted by `examples/nonlinear_study.rs` to the fixed
    /// chassis of the paper's Table 7 (choice M: front relaxation length, road mu, Magic Formula
    /// E front and rear; as printed), to be driven with road mu [`TABLE7_FIT_ROAD_MU`]. Within the
    /// study's stated bounds; sigma_f sits at the top of its bound (1 m, which stands in for the
    /// steering-system compliance an ADAMS/Car front axle has and a tyre alone does not).
    pub fn table7_fit() -> Self {
        NonlinearParams { relaxation_front: 0.9934, mf_curvature: [0.1712, 0.8425], ..NonlinearParams::default() }
    }

    /// Checks the parameters; returns every violation, as [`crate::model::Params::validate`].
    pub fn validate(&self) -> Result<(), Vec<String>> {
        let mut problems = Violations::of_non_finite(&self.named_reals());
        problems.require(self.cg_height >= 0.0, &|| format!("cgHeight = {} m must not be negative", self.cg_height));
        for (name, value) in [("trackFront", self.track_front), ("trackRear", self.track_rear)] {
            problems.require(value > 0.0, &|| format!("{name} = {value} m must be positive"));
        }
        let share = self.roll_stiffness_front_share;
        problems
            .require((0.0..=1.0).contains(&share), &|| format!("rollStiffnessFrontShare = {share} must lie in [0, 1]"));
        for (axle, (c, e)) in ["front", "rear"].iter().zip(self.mf_shape.into_iter().zip(self.mf_curvature)) {
            // C in (0, 2) keeps sin(C atan(.)) from turning over before 90 deg of slip, so the
            // force keeps its sign; E <= 1 keeps the Magic Formula monotonic up to its peak.
            problems.require(c > 0.0 && c < 2.0, &|| {
                format!("Magic Formula C of the {axle} tyres = {c} must lie in (0, 2)")
            });
            problems.require(e <= 1.0, &|| format!("Magic Formula E of the {axle} tyres = {e} must not exceed 1"));
        }
        let eps = self.load_sensitivity;
        problems.require((0.0..1.0).contains(&eps), &|| format!("loadSensitivity = {eps} must lie in [0, 1)"));
        for (name, value) in [("relaxationFront", self.relaxation_front), ("relaxationRear", self.relaxation_rear)] {
            problems.require(value > 0.0, &|| format!("{name} = {value} m must be positive"));
        }
        problems.require(self.load_transfer_lag > 0.0, &|| {
            format!("loadTransferLag = {} s must be positive", self.load_transfer_lag)
        });
        problems.require(self.stop_stiffness >= 0.0, &|| {
            format!("stopStiffness = {} N.m/rad must not be negative", self.stop_stiffness)
        });
        problems.require(self.stop_damping >= 0.0, &|| {
            format!("stopDamping = {} N.m.s/rad must not be negative", self.stop_damping)
        });
        problems.require(self.stop_damping_onset > 0.0, &|| {
            format!("stopDampingOnset = {} rad must be positive", self.stop_damping_onset)
        });
        problems.into_result()
    }

    fn named_reals(&self) -> [(&'static str, f64); 15] {
        [
            ("cgHeight", self.cg_height),
            ("trackFront", self.track_front),
            ("trackRear", self.track_rear),
            ("rollStiffnessFrontShare", self.roll_stiffness_front_share),
            ("mfShapeFront", self.mf_shape[0]),
            ("mfShapeRear", self.mf_shape[1]),
            ("mfCurvatureFront", self.mf_curvature[0]),
            ("mfCurvatureRear", self.mf_curvature[1]),
            ("loadSensitivity", self.load_sensitivity),
            ("relaxationFront", self.relaxation_front),
            ("relaxationRear", self.relaxation_rear),
            ("loadTransferLag", self.load_transfer_lag),
            ("stopStiffness", self.stop_stiffness),
            ("stopDamping", self.stop_damping),
            ("stopDampingOnset", self.stop_damping_onset),
        ]
    }
}
