//! The steering generator through the FMI 3.0 C API (`exports3::FUNCTIONS3`): Co-Simulation
//! only, the same signal as the 2.0 API bit for bit, and the signal its formula gives.

use fmu_export::testing::boundary::{Fmu, Subject, OK as OK2};
use fmu_export::testing::fmi3::{Fmu3, Kind, ERROR, OK};
use steering_generator::exports::FUNCTIONS;
use steering_generator::exports3::FUNCTIONS3;
use steering_generator::ExportedModel;

// Value references of modelDescription.xml.
const DELTA: u32 = 1;
const START_TIME: u32 = 101;
const SINE_AMPLITUDE: u32 = 105;
const SINE_FREQUENCY: u32 = 106;

fn token() -> &'static str {
    fmu_export::fmi2::description::guid::<ExportedModel>()
}

#[test]
fn the_3_0_signal_is_the_2_0_one_bit_for_bit_and_the_formula_s() {
    let f = Fmu3::new(&FUNCTIONS3, token(), "sine", Kind::CoSimulation).expect("instantiated");
    assert_eq!(f.enter_init(0.0, None), OK);
    for (vr, x) in [(START_TIME, 0.25), (SINE_AMPLITUDE, 0.05), (SINE_FREQUENCY, 1.3)] {
        assert_eq!(f.set_f64(vr, x), OK);
    }
    assert_eq!(f.exit_init(), OK);
    let subject = Subject::of::<ExportedModel>(&FUNCTIONS);
    let two = Fmu::cs(&subject, "sine2");
    assert_eq!(two.setup(0.0), OK2);
    assert_eq!(two.enter_init(), OK2);
    for (vr, x) in [(START_TIME, 0.25), (SINE_AMPLITUDE, 0.05), (SINE_FREQUENCY, 1.3)] {
        assert_eq!(two.set_real(vr, x), OK2);
    }
    assert_eq!(two.exit_init(), OK2);
    let h = 0.001;
    for k in 0..3000 {
        let t = k as f64 * h;
        assert_eq!(f.step(t, h), (OK, t + h));
        assert_eq!(two.step(t, h), OK2);
        let (d3, d2) = (f.get_f64s(&[DELTA]).1[0], two.get_reals(&[DELTA]).1[0]);
        assert_eq!(d3.to_bits(), d2.to_bits(), "at {}", t + h);
        let expected =
            if t + h >= 0.25 { 0.05 * (2.0 * std::f64::consts::PI * 1.3 * (t + h - 0.25)).sin() } else { 0.0 };
        assert!((d3 - expected).abs() < 1e-12, "at {}: {d3} vs {expected}", t + h);
    }
}

#[test]
fn model_exchange_is_refused_with_the_reason() {
    let log = Fmu3::new(&FUNCTIONS3, token(), "me", Kind::ModelExchange).err().expect("no Model Exchange");
    assert!(log.iter().any(|l| l.status == ERROR && l.message.contains("Co-Simulation FMU only")), "{log:?}");
}
