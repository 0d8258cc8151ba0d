//! The packaged FMI 3.0 FMU loaded by a second, independent 3.0 importer: the `fmi` crate
//! unzips a copy of fmus/fmi3/OscillatablePackChassis.fmu (or $FMU3_PATH), reads its
//! modelDescription.xml with its own parser, dlopens binaries/x86_64-linux and drives
//! Co-Simulation and Model Exchange. Value references come from that parse; the numbers from
//! the analytic steady state.
//!
//! The copy differs from the FMU in one way: the `unit` and `displayUnit` attributes of its
//! `<Float64>` elements are removed. The fmi crate 0.8's parser refuses any attribute it does
//! not know, and it does not know these two of FMI 3.0's Float64 (`UnknownField { name:
//! "FmiFloat64", field: "unit" }`, as it refuses 2.0's optional `author`: rust-fmi issue 176).
//! Units change no number the binary computes; fmpy validates the real file
//! (tests/python/test_fmi3.py).

use std::io::{Read, Write};
use std::path::PathBuf;

use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet, ModelExchange};
use fmi::traits::FmiImport;

#[allow(dead_code)]
#[path = "support/packaged_fmu.rs"]
mod support;

fn packaged_fmu() -> PathBuf {
    support::packaged("FMU3_PATH", env!("CARGO_MANIFEST_DIR"), "fmus/fmi3/OscillatablePackChassis.fmu")
}

/// `xml` without the attributes `names` on elements `<element ...>`.
fn without_attributes(xml: &str, element: &str, names: &[&str]) -> String {
    let open = format!("<{element} ");
    let mut out = String::with_capacity(xml.len());
    let mut rest = xml;
    while let Some(start) = rest.find(&open) {
        let end = start + rest[start..].find('>').expect("a closed element");
        out.push_str(&rest[..start]);
        let mut tag = rest[start..end].to_owned();
        for name in names {
            let key = format!(" {name}=\"");
            if let Some(a) = tag.find(&key) {
                let b = a + key.len() + tag[a + key.len()..].find('"').expect("a quoted value") + 1;
                tag.replace_range(a..b, "");
            }
        }
        out.push_str(&tag);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// Why the copy: once an fmi crate reads the shipped file, this fails, and the copy can go.
#[test]
fn the_fmi_crate_refuses_the_shipped_file_for_its_float64_units_only() {
    let err = fmi::import::from_path::<Fmi3Import>(packaged_fmu()).expect_err("fmi 0.8 refuses the units");
    let message = format!("{err:?}");
    assert!(message.contains("FmiFloat64") && message.contains("\"unit\""), "{message}");
}

#[test]
fn the_attribute_filter_removes_exactly_the_named_attributes() {
    let xml = r#"<Float64 name="a" unit="rad" displayUnit="deg" start="1"/><Int32 unit="x"/><Float64 name="b"/>"#;
    assert_eq!(
        without_attributes(xml, "Float64", &["unit", "displayUnit"]),
        r#"<Float64 name="a" start="1"/><Int32 unit="x"/><Float64 name="b"/>"#
    );
}

/// The packaged FMU with its Float64 units removed, in a folder of this test process.
fn importable_copy() -> PathBuf {
    let mut source = zip::ZipArchive::new(std::fs::File::open(packaged_fmu()).unwrap()).unwrap();
    let copy =
        std::env::temp_dir().join(format!("fmi3-import-{}-{:?}.fmu", std::process::id(), std::thread::current().id()));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&copy).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    for i in 0..source.len() {
        let mut entry = source.by_index(i).unwrap();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if entry.name() == "modelDescription.xml" {
            let xml = String::from_utf8(bytes).unwrap();
            bytes = without_attributes(&xml, "Float64", &["unit", "displayUnit"]).into_bytes();
        }
        zip.start_file(entry.name(), options).unwrap();
        zip.write_all(&bytes).unwrap();
    }
    zip.finish().unwrap();
    copy
}

fn import() -> Fmi3Import {
    let copy = importable_copy();
    let import = fmi::import::from_path::<Fmi3Import>(&copy).expect("the fmi crate imports the 3.0 FMU");
    std::fs::remove_file(&copy).ok();
    import
}

fn vr(import: &Fmi3Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variables
        .iter_abstract()
        .find(|v| v.name() == name)
        .unwrap_or_else(|| panic!("{name} is not in modelDescription.xml"))
        .value_reference()
}

/// Steady yaw rate of the single-track model, vx delta / (l (1 + K vx^2)), with the paper's car
/// (model spec section 2): the pack has settled, so both chassis reach it.
fn steady_yaw_rate(vx: f64, delta: f64) -> f64 {
    let (m, a, b, caf, car) = (1570.0, 1.25, 1.31, 124896.0, 197736.0);
    let l: f64 = a + b;
    let k = m / (l * l) * (b / caf - a / car);
    vx / (l * (1.0 + k * vx * vx)) * delta
}

#[test]
fn co_simulation_through_the_fmi_crate_reaches_the_analytic_steady_state() {
    let import = import();
    assert_eq!(import.model_description().fmi_version, "3.0");
    let mut inst = import.instantiate_cs("imported3", false, true, false, false, &[]).expect("instantiates");
    let (delta, vx, yaw_rate, time) =
        (vr(&import, "delta"), vr(&import, "vx"), vr(&import, "yawRate"), vr(&import, "time"));
    inst.enter_initialization_mode(None, 0.0, None).unwrap();
    inst.set_float64(&[delta, vx], &[0.01, 30.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    // 20 s: after 10 s the slowest mode is still 2.4e-9 of the steady yaw rate away.
    for k in 0..200 {
        let t = k as f64 * 0.1;
        inst.do_step(t, 0.1, true, &mut event, &mut terminate, &mut early, &mut last).unwrap();
        assert_eq!(last, t + 0.1);
        assert!(!event && !terminate && !early);
    }
    let mut r = [0.0, 0.0];
    inst.get_float64(&[yaw_rate, time], &mut r).unwrap();
    let expected = steady_yaw_rate(30.0, 0.01);
    assert!((r[0] / expected - 1.0).abs() < 1e-9, "{} vs {expected}", r[0]);
    assert!((r[1] - 20.0).abs() < 1e-12, "time {}", r[1]);
    // Settled: the time derivative of the yaw rate is zero to the same accuracy.
    let mut d = [f64::NAN];
    inst.get_output_derivatives(&[yaw_rate], &[1], &mut d).unwrap();
    assert!(d[0].abs() < 1e-9 * expected.abs() * 10.0, "d yawRate / dt = {}", d[0]);
    assert!(inst.set_float64(&[vx], &[-3.0]).is_err(), "a negative speed is refused through the status");
}

#[test]
fn model_exchange_through_the_fmi_crate_integrates_to_the_analytic_steady_state() {
    let import = import();
    let mut inst = import.instantiate_me("imported3-me", false, true).expect("instantiates");
    let (delta, vx, yaw_rate) = (vr(&import, "delta"), vr(&import, "vx"), vr(&import, "yawRate"));
    inst.enter_initialization_mode(None, 0.0, None).unwrap();
    inst.set_float64(&[delta, vx], &[0.01, 30.0]).unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut flags = fmi::EventFlags::default();
    inst.update_discrete_states(&mut flags).unwrap();
    inst.enter_continuous_time_mode().unwrap();
    let n = inst.get_number_of_continuous_states().unwrap();
    assert_eq!(n, 10);
    let mut x = vec![0.0; n];
    inst.get_continuous_states(&mut x).unwrap();
    // The importer's own integrator: classical RK4 at 1 ms over 10 s.
    let h = 1e-3;
    let rhs = |inst: &mut <Fmi3Import as Fmi3Model>::InstanceME, t: f64, x: &[f64]| {
        inst.set_time(t).unwrap();
        inst.set_continuous_states(x).unwrap();
        let mut dx = vec![0.0; x.len()];
        inst.get_continuous_state_derivatives(&mut dx).unwrap();
        dx
    };
    for k in 0..10_000 {
        let t = k as f64 * h;
        let k1 = rhs(&mut inst, t, &x);
        let x2: Vec<f64> = x.iter().zip(&k1).map(|(x, d)| x + 0.5 * h * d).collect();
        let k2 = rhs(&mut inst, t + 0.5 * h, &x2);
        let x3: Vec<f64> = x.iter().zip(&k2).map(|(x, d)| x + 0.5 * h * d).collect();
        let k3 = rhs(&mut inst, t + 0.5 * h, &x3);
        let x4: Vec<f64> = x.iter().zip(&k3).map(|(x, d)| x + h * d).collect();
        let k4 = rhs(&mut inst, t + h, &x4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let (mut enter, mut terminate) = (false, false);
        inst.set_continuous_states(&x).unwrap();
        inst.completed_integrator_step(true, &mut enter, &mut terminate).unwrap();
        assert!(!enter && !terminate, "no events on this run");
    }
    let mut r = [0.0];
    inst.get_float64(&[yaw_rate], &mut r).unwrap();
    let expected = steady_yaw_rate(30.0, 0.01);
    assert!((r[0] / expected - 1.0).abs() < 1e-8, "{} vs {expected}", r[0]);
}
