//! The steering signal as an FMU model: the variable table's parameters read from and written
//! to the signal, their checks, and the time at which `delta` is read.
#![forbid(unsafe_code)]

use crate::signal::Signal;
use crate::variables::{Quantity, TABLE, UNITS};
use fmu_export::fields::RealFields;
use fmu_export::{ByteReader, DefaultExperiment, FmuModel, FmuResult, Notice, Table, Unit, Value};

#[derive(Debug, Clone, PartialEq)]
pub struct GeneratorFmu {
    signal: Signal,
    /// The last communication point: where the last step ended. `delta` is the signal there,
    /// so a master that reads it after stepping to t gets exactly f(t), not a value held from
    /// the start of the step. Before the first step it is the experiment's start time, so the
    /// value read during initialization is f(startTime of fmi2SetupExperiment).
    time: f64,
}

/// Every parameter is a field of the signal.
impl RealFields<Quantity> for Signal {
    fn real_field(&mut self, q: Quantity) -> Option<&mut f64> {
        Some(match q {
            Quantity::Offset => &mut self.offset,
            Quantity::StartTime => &mut self.start_time,
            Quantity::StepAmplitude => &mut self.step_amplitude,
            Quantity::RampAmplitude => &mut self.ramp_amplitude,
            Quantity::RampDuration => &mut self.ramp_duration,
            Quantity::SineAmplitude => &mut self.sine_amplitude,
            Quantity::SineFrequency => &mut self.sine_frequency,
            Quantity::ChirpAmplitude => &mut self.chirp_amplitude,
            Quantity::ChirpStartFrequency => &mut self.chirp_start_frequency,
            Quantity::ChirpEndFrequency => &mut self.chirp_end_frequency,
            Quantity::ChirpDuration => &mut self.chirp_duration,
            Quantity::SineWithDwellAmplitude => &mut self.sine_with_dwell_amplitude,
            Quantity::SineWithDwellFrequency => &mut self.sine_with_dwell_frequency,
            Quantity::DwellTime => &mut self.dwell_time,
            Quantity::SteeringRatio => &mut self.steering_ratio,
            Quantity::Delta | Quantity::SteeringWheelAngle => return None,
        })
    }
}

impl GeneratorFmu {
    /// The signal this instance generates.
    pub fn signal(&self) -> &Signal {
        &self.signal
    }
}

impl FmuModel for GeneratorFmu {
    type Key = Quantity;

    const MODEL_NAME: &'static str = "SteeringGenerator";
    const MODEL_IDENTIFIER: &'static str = "SteeringGenerator";
    const DESCRIPTION: &'static str =
        "Steering signal generator: front wheel steer angle delta as a step, ramp, sine, linear \
        sine sweep or sine with dwell (or a sum of them) from startTime, plus an offset; exact at every communication point";
    const VERSION: &'static str = env!("CARGO_PKG_VERSION");
    const DOCUMENTATION: &'static str = "<h2>Signal</h2>\n<pre>\
tau = t - startTime; every term is 0 for tau &lt; 0
delta = offset + stepAmplitude + rampAmplitude min(tau / rampDuration, 1)
      + sineAmplitude sin(2 pi sineFrequency tau) + chirpAmplitude sin(phi(tau))
      + sineWithDwellAmplitude / steeringRatio d(tau)
steeringWheelAngle = delta steeringRatio
phi = 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)) for tau &lt;= T, then 2 pi ((f0 + f1) T / 2 + f1 (tau - T))
(f0, f1, T: chirpStartFrequency, chirpEndFrequency, chirpDuration)
d = sin(2 pi f tau) for tau &lt; 3P/4; -1 until 3P/4 + D; sin(2 pi f (tau - D)) until P + D; then 0
(f, D: sineWithDwellFrequency, dwellTime; P = 1 / f: the sine with dwell of FMVSS 126, UN R140
and ISO 19365, 0.7 Hz and 0.5 s by default; completion of steer at P + D after startTime)
</pre>
<p>delta read after a step to t is the signal at t exactly, not a value held from the start of the
step; during initialization it is the signal at the startTime of fmi2SetupExperiment.</p>
";

    const TABLE: &'static Table<Quantity> = &TABLE;
    const UNITS: &'static [Unit] = &UNITS;

    fn default_experiment() -> DefaultExperiment {
        // The chassis's: the two are meant to run together.
        DefaultExperiment { start_time: 0.0, stop_time: 5.0, step_size: 1e-3 }
    }

    fn new() -> Self {
        GeneratorFmu { signal: Signal::default(), time: 0.0 }
    }

    fn get(&mut self, q: Quantity) -> FmuResult<Value> {
        if matches!(q, Quantity::Delta | Quantity::SteeringWheelAngle) {
            let delta = self.signal.value(self.time);
            let value = if q == Quantity::Delta { delta } else { self.signal.steering_wheel_angle(delta) };
            // Finite parameters whose sum overflows (two amplitudes of 1e308): refuse rather
            // than hand out inf.
            if !value.is_finite() {
                return Err(format!("is {value}: the amplitudes and offset add up beyond the range of a double").into());
            }
            return Ok(Value::Real(value));
        }
        self.signal.get_field(q)
    }

    fn set(&mut self, q: Quantity, value: Value) -> FmuResult {
        self.signal.set_field(q, value)
    }

    fn validate(&self) -> FmuResult {
        let problems = self.signal.problems();
        fmu_export::core::error::all_of(problems)
    }

    fn setup_experiment(&mut self, start_time: f64, _tolerance: Option<f64>) -> FmuResult {
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, time: f64, h: f64, _notify: &mut dyn FnMut(Notice)) -> FmuResult {
        // Nothing to integrate: the output is a function of the time at the step's end. The
        // boundary's own time is computed the same way (time + h), so the two never differ.
        self.time = time + h;
        Ok(())
    }

    fn write_internal_state(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.time.to_le_bytes());
    }

    fn read_internal_state(&mut self, bytes: &mut ByteReader) -> FmuResult {
        self.time = bytes.finite("time")?;
        Ok(())
    }

    fn check_restored(&self, time: f64, _before_start: bool) -> FmuResult {
        // Kept equal to the boundary's time by setup_experiment and do_step (the same time + h).
        if self.time.to_bits() == time.to_bits() {
            Ok(())
        } else {
            Err(format!("the generator's time {} s is not the instance's time {time} s", self.time).into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::VARIABLES;

    fn key(name: &str) -> Quantity {
        VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no {name}")).key
    }

    /// A fresh generator with the parameters of `parameters`, by name, set.
    fn with(parameters: &[(&str, f64)]) -> GeneratorFmu {
        let mut m = GeneratorFmu::new();
        for &(name, x) in parameters {
            m.set(key(name), Value::Real(x)).unwrap();
        }
        m
    }

    fn delta(m: &mut GeneratorFmu) -> f64 {
        match m.get(Quantity::Delta).unwrap() {
            Value::Real(x) => x,
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn every_parameter_reads_back_what_was_set() {
        let mut m = GeneratorFmu::new();
        for (i, v) in VARIABLES.iter().filter(|v| v.is_settable()).enumerate() {
            let x = 0.125 + i as f64;
            m.set(v.key, Value::Real(x)).unwrap();
            assert_eq!(m.get(v.key).unwrap(), Value::Real(x), "{}", v.name);
        }
    }

    #[test]
    fn delta_is_the_signal_at_the_end_of_the_last_step() {
        let mut m = with(&[("sineAmplitude", 0.1), ("startTime", 0.0)]);
        assert_eq!(delta(&mut m), 0.0, "before the first step: the signal at t = 0");
        let h = 0.01;
        for k in 0..200 {
            m.do_step(k as f64 * h, h, &mut |_| ()).unwrap();
            let t = k as f64 * h + h;
            assert_eq!(delta(&mut m), 0.1 * (2.0 * std::f64::consts::PI * t).sin(), "t = {t}");
        }
    }

    #[test]
    fn steering_wheel_angle_is_delta_times_the_ratio() {
        let mut m = with(&[("sineWithDwellAmplitude", 1.69), ("startTime", 0.0)]);
        // A quarter period of 0.7 Hz in: the crest, 1.69 rad at the wheel over 16.9 at the road.
        m.do_step(0.0, 5.0 / 14.0, &mut |_| ()).unwrap();
        assert!((delta(&mut m) - 0.1).abs() < 1e-15);
        let Value::Real(swa) = m.get(key("steeringWheelAngle")).unwrap() else { panic!() };
        assert!((swa - 1.69).abs() < 1e-14, "{swa}");
    }

    #[test]
    fn non_finite_values_are_refused_and_the_old_value_kept() {
        let mut m = GeneratorFmu::new();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(m.set(key("offset"), Value::Real(bad)).is_err());
        }
        assert_eq!(m.get(key("offset")).unwrap(), Value::Real(0.0));
        assert!(m.set(key("offset"), Value::Boolean(true)).is_err());
        assert!(m.set(Quantity::Delta, Value::Real(1.0)).is_err(), "the output is not settable");
        assert!(m.set(Quantity::SteeringWheelAngle, Value::Real(1.0)).is_err(), "the output is not settable");
    }

    #[test]
    fn invalid_parameter_sets_fail_validation() {
        assert!(GeneratorFmu::new().validate().is_ok());
        let e = with(&[("rampDuration", 0.0)]).validate().unwrap_err();
        assert!(e.message.contains("rampDuration"), "{e}");
    }

    #[test]
    fn an_overflowing_sum_is_refused_not_returned() {
        let mut m = with(&[("stepAmplitude", 1e308), ("offset", 1e308)]);
        m.do_step(0.0, 1.0, &mut |_| ()).unwrap();
        let e = m.get(Quantity::Delta).unwrap_err();
        assert!(e.message.contains("inf"), "{e}");
    }

    #[test]
    fn internal_state_round_trips_and_refuses_damage() {
        let mut m = with(&[("chirpAmplitude", 0.05), ("chirpDuration", 3.0)]);
        m.do_step(0.0, 1.25, &mut |_| ()).unwrap();
        let mut bytes = Vec::new();
        m.write_internal_state(&mut bytes);
        let mut back = m.clone();
        back.time = 0.0;
        back.read_internal_state(&mut ByteReader::new(&bytes)).unwrap();
        assert_eq!(back, m);
        assert!(back.read_internal_state(&mut ByteReader::new(&bytes[..bytes.len() - 1])).is_err(), "truncated");
        let nan_time = f64::NAN.to_le_bytes();
        assert!(back.read_internal_state(&mut ByteReader::new(&nan_time)).is_err(), "NaN time");
    }
}
