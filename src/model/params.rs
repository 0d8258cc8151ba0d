//! Vehicle and pack parameters (model-spec section 2), their validation and derived quantities.

use std::f64::consts::PI;

/// Degrees to radians; the paper gives the pack stiffness, damping and stroke per degree.
const DEG: f64 = PI / 180.0;

/// Every parameter of the paper, in SI units (rad, not deg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Total vehicle mass, pack included [kg].
    pub m: f64,
    /// Pack mass [kg].
    pub mb: f64,
    /// Body yaw inertia about O plus the pack's own yaw inertia about its centre [kg m2].
    pub iz: f64,
    /// Pack yaw inertia about its own centre [kg m2].
    pub izb: f64,
    /// O to front axle [m].
    pub a: f64,
    /// O to rear axle [m].
    pub b: f64,
    /// Front axle cornering stiffness, positive [N/rad].
    pub caf: f64,
    /// Rear axle cornering stiffness, positive [N/rad].
    pub car: f64,
    /// Pack rotation stiffness [N m/rad].
    pub kb: f64,
    /// Pack rotation damping [N m s/rad].
    pub cb: f64,
    /// Moment arm of the two linear spring-damper sets [m].
    pub lc: f64,
    /// Pack bearing Orb ahead of O [m].
    pub e1: f64,
    /// Pack centre of mass ahead of Orb [m].
    pub e2: f64,
    /// Design limit of the pack angle (space in the cavity) [rad].
    pub pack_stroke_max: f64,
    /// Pack bolted to the body: the conventional (fixed-pack) chassis.
    pub pack_locked: bool,
    /// Below this speed the tyre slip uses it as denominator (model-spec section 6) [m/s].
    pub vx_low: f64,
    /// Lateral acceleration beyond which linear tyres stop being credible [m/s2].
    pub ay_linear_max: f64,
    /// The largest torque the pack's actuator applies; a larger command is clipped [N m].
    pub pack_torque_max: f64,
}

impl Default for Params {
    /// The paper's vehicle (Tables 1 and 2, Section 4).
    fn default() -> Self {
        Params {
            m: 1570.0,
            mb: 597.0,
            iz: 2230.0,
            izb: 328.0,
            a: 1.25,
            b: 1.31,
            caf: 124_896.0,
            car: 197_736.0,
            kb: 25.0 / DEG,
            cb: 18.0 / DEG,
            lc: 1.28,
            e1: 0.0,
            e2: 0.0,
            pack_stroke_max: 8.0 * DEG,
            pack_locked: false,
            vx_low: 0.5,
            ay_linear_max: 4.0,
            // 2.5 times the spring moment at the 8 deg stroke (Kb 8 deg = 200 N m): a limit that a
            // yaw-rate tracking law at 100 km/h reaches only in hard transients.
            pack_torque_max: 500.0,
        }
    }
}

impl Params {
    /// Wheelbase l = a + b [m].
    pub fn wheelbase(&self) -> f64 {
        self.a + self.b
    }

    /// Stiffness of each of the two linear springs, kb = Kb / (2 lc^2) (paper Eq. 3) [N/m].
    pub fn spring_stiffness(&self) -> f64 {
        self.kb / (2.0 * self.lc * self.lc)
    }

    /// Coefficient of each of the two linear dampers, cb = Cb / (2 lc^2) (paper Eq. 3) [N s/m].
    pub fn damper_coefficient(&self) -> f64 {
        self.cb / (2.0 * self.lc * self.lc)
    }

    /// Damping ratio of the pack on a body held still, Cb / (2 sqrt(Kb Izb)).
    pub fn pack_damping_ratio(&self) -> f64 {
        self.cb / (2.0 * (self.kb * self.izb).sqrt())
    }

    /// Undamped natural frequency of the pack on a body held still [Hz].
    pub fn pack_natural_frequency(&self) -> f64 {
        (self.kb / self.izb).sqrt() / (2.0 * PI)
    }

    /// Understeer gradient K_us = m / l^2 (b/Caf - a/Car) [s2/m2], exact for e1 = e2 = 0:
    /// the steady yaw-rate gain is vx / (l (1 + K_us vx^2)).
    pub fn understeer_gradient(&self) -> f64 {
        let l = self.wheelbase();
        self.m / (l * l) * (self.b / self.caf - self.a / self.car)
    }

    /// Checks that the parameters describe a physical vehicle, so the mass matrix P is
    /// positive definite and the equations are defined. Returns every violation, not just the
    /// first, so a user fixes them in one go.
    pub fn validate(&self) -> Result<(), Vec<String>> {
        let mut problems = Violations::of_non_finite(&self.named_reals());
        problems.require(self.m > 0.0, &|| format!("m = {} kg must be positive", self.m));
        problems.require(self.mb > 0.0, &|| format!("mb = {} kg must be positive", self.mb));
        problems.require(self.mb < self.m, &|| {
            format!("mb = {} kg must be less than the total mass m = {} kg", self.mb, self.m)
        });
        problems.require(self.iz > 0.0, &|| format!("Iz = {} kg.m2 must be positive", self.iz));
        problems.require(self.izb > 0.0, &|| format!("Izb = {} kg.m2 must be positive", self.izb));
        problems.require(self.izb < self.iz, &|| {
            format!("Izb = {} kg.m2 must be less than Iz = {} kg.m2, which includes it", self.izb, self.iz)
        });
        problems
            .require(self.wheelbase() > 0.0, &|| format!("wheelbase a + b = {} m must be positive", self.wheelbase()));
        for (name, value) in [("Caf", self.caf), ("Car", self.car)] {
            problems.require(value > 0.0, &|| {
                format!(
                    "{name} = {value} N/rad must be positive (the paper prints cornering \
                     stiffnesses as negative numbers; this FMU takes their magnitude)"
                )
            });
        }
        problems.require(self.kb >= 0.0, &|| format!("Kb = {} N.m/rad must not be negative", self.kb));
        problems.require(self.cb >= 0.0, &|| format!("Cb = {} N.m.s/rad must not be negative", self.cb));
        problems.require(self.lc > 0.0, &|| format!("lc = {} m must be positive", self.lc));
        problems.require(self.pack_stroke_max > 0.0, &|| {
            format!("packStrokeMax = {} rad must be positive", self.pack_stroke_max)
        });
        problems.require(self.vx_low > 0.0, &|| format!("vxLow = {} m/s must be positive", self.vx_low));
        problems.require(self.ay_linear_max > 0.0, &|| {
            format!("ayLinearMax = {} m/s2 must be positive", self.ay_linear_max)
        });
        problems.require(self.pack_torque_max >= 0.0, &|| {
            format!("packTorqueMax = {} N.m must not be negative", self.pack_torque_max)
        });
        problems.into_result()
    }

    /// The torque the actuator applies for the command `tau` [N m], and whether the limit
    /// clipped it. A locked pack cannot turn against the body, so the torque does nothing.
    /// The command must be finite (the FMU refuses any other).
    pub fn applied_pack_torque(&self, tau: f64) -> (f64, bool) {
        if self.pack_locked {
            return (0.0, false);
        }
        let max = self.pack_torque_max;
        if tau.abs() > max {
            (max.copysign(tau), true)
        } else {
            (tau, false)
        }
    }

    fn named_reals(&self) -> [(&'static str, f64); 17] {
        [
            ("m", self.m),
            ("mb", self.mb),
            ("Iz", self.iz),
            ("Izb", self.izb),
            ("a", self.a),
            ("b", self.b),
            ("Caf", self.caf),
            ("Car", self.car),
            ("Kb", self.kb),
            ("Cb", self.cb),
            ("lc", self.lc),
            ("e1", self.e1),
            ("e2", self.e2),
            ("packStrokeMax", self.pack_stroke_max),
            ("vxLow", self.vx_low),
            ("ayLinearMax", self.ay_linear_max),
            ("packTorqueMax", self.pack_torque_max),
        ]
    }
}

/// The violations a validation finds, each message built only where its check fails:
/// validation runs at every initialization and every tunable change, and nearly always passes.
pub(crate) struct Violations(Vec<String>);

impl Violations {
    /// One violation for every value of `named` that is not a finite number.
    pub(crate) fn of_non_finite(named: &[(&str, f64)]) -> Self {
        let mut problems = Violations(Vec::new());
        for &(name, value) in named {
            problems.require(value.is_finite(), &|| format!("{name} = {value} is not a finite number"));
        }
        problems
    }

    pub(crate) fn require(&mut self, ok: bool, what: &dyn Fn() -> String) {
        if !ok {
            self.0.push(what());
        }
    }

    /// Every violation, in the order of the checks.
    pub(crate) fn into_result(self) -> Result<(), Vec<String>> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_pack_design_figures() {
        // Paper Section 4: kb = 437.13 N/m, cb = 314.74 N s/m, damping ratio 0.75.
        let p = Params::default();
        assert!((p.spring_stiffness() - 437.13).abs() < 0.005, "{}", p.spring_stiffness());
        assert!((p.damper_coefficient() - 314.74).abs() < 0.005, "{}", p.damper_coefficient());
        assert!((p.pack_damping_ratio() - 0.75).abs() < 0.005, "{}", p.pack_damping_ratio());
    }

    #[test]
    fn paper_vehicle_is_valid() {
        assert_eq!(Params::default().validate(), Ok(()));
    }

    #[test]
    fn every_violation_is_reported() {
        let p = Params { m: -1.0, izb: 3000.0, caf: -124_896.0, kb: f64::NAN, ..Params::default() };
        let problems = p.validate().unwrap_err();
        let text = problems.join("\n");
        for needle in ["m = -1", "Izb = 3000", "Caf = -124896", "Kb = NaN"] {
            assert!(text.contains(needle), "missing {needle:?} in {text}");
        }
    }

    #[test]
    fn pack_heavier_than_vehicle_is_refused() {
        let p = Params { mb: 1570.0, ..Params::default() };
        assert!(p.validate().is_err());
    }
}
