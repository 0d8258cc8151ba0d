//! The packaged FMU loaded by a second, independent importer: the `fmi` crate unzips
//! fmus/OscillatablePackChassis.fmu, reads its modelDescription.xml with its own (strict)
//! parser, dlopens the binary and drives it. Value references come from that parse.

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiStatus};

#[allow(dead_code)]
#[path = "support/packaged_fmu.rs"]
mod packaged_fmu;

fn fmu_path() -> PathBuf {
    packaged_fmu::packaged("FMU_PATH", env!("CARGO_MANIFEST_DIR"), "fmus/OscillatablePackChassis.fmu")
}

fn import() -> Fmi2Import {
    fmi::import::from_path::<Fmi2Import>(fmu_path()).expect("the fmi crate imports the FMU")
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name} is not in modelDescription.xml"))
        .value_reference
}

#[test]
fn imported_fmu_steps_to_the_analytic_steady_state_and_rewinds() {
    let import = import();
    assert_eq!(import.model_description().model_name, "OscillatablePackChassis");
    let mut inst = import.instantiate_cs("imported", false, true).expect("instantiates");
    let (delta, vx, yaw) = (vr(&import, "delta"), vr(&import, "vx"), vr(&import, "yawRate"));
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::set_real(&mut inst, &[delta, vx], &[0.01, 30.0]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut t = 0.0;
    for _ in 0..200 {
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    inst.do_step(t, 100.0, true).unwrap();
    let mut r = [0.0];
    Common::get_real(&mut inst, &[yaw], &mut r).unwrap();
    let (m, a, b, caf, car) = (1570.0, 1.25, 1.31, 124896.0, 197736.0);
    let l: f64 = a + b;
    let k = m / (l * l) * (b / caf - a / car);
    let expected = 30.0 / (l * (1.0 + k * 900.0)) * 0.01;
    assert!((r[0] / expected - 1.0).abs() < 1e-9, "{} vs {expected}", r[0]);

    // Rewind through a serialized state and repeat the long step.
    let restored = inst.deserialize_fmu_state(&bytes).unwrap();
    assert!(inst.set_fmu_state(&restored).ok().is_ok());
    let mut again = [0.0];
    inst.do_step(t, 100.0, true).unwrap();
    Common::get_real(&mut inst, &[yaw], &mut again).unwrap();
    assert_eq!(again, r);

    Common::terminate(&mut inst).unwrap();
    Common::reset(&mut inst).unwrap();
}

#[test]
fn imported_fmu_refuses_bad_input_through_its_status() {
    let import = import();
    let mut inst = import.instantiate_cs("refuses", false, true).unwrap();
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    assert!(Common::set_real(&mut inst, &[vr(&import, "vx")], &[-3.0]).is_err());
}
