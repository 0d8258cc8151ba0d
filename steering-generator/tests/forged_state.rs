//! Forged serialized FMU states of the generator: its model part is the time at which `delta`
//! is read (f64), which setup and every step keep equal to the instance's own time; a state
//! whose two times differ, or whose parameters fmi2ExitInitializationMode would refuse in a
//! running simulation, is refused and the instance kept as it was. The boundary's fields are
//! forged by `boundary_forged_states_are_refused` (tests/boundary.rs).
use fmu_export::testing::boundary::{Fmu, Subject, OK};
use fmu_export::testing::forge::{assert_accepted, assert_refused, forge, Layout};
use steering_generator::exports::FUNCTIONS;
use steering_generator::ExportedModel;

fn le(x: f64) -> Vec<u8> {
    x.to_le_bytes().to_vec()
}

#[test]
fn the_generator_clock_and_parameters_are_checked() {
    let s = Subject::of::<ExportedModel>(&FUNCTIONS);
    let f = Fmu::cs(&s, "forged-generator");
    assert_eq!(f.setup(0.25), OK);
    let early_state = f.get_state();
    let early = f.serialized(early_state);
    assert_eq!(f.enter_init(), OK);
    assert_eq!(f.exit_init(), OK);
    f.run(0.25, 1e-3, 40);
    let held = f.get_state();
    let running = f.serialized(held);
    for (b, what) in [(&early, "before initialization"), (&running, "running")] {
        let l = Layout::of(&s, b);
        let time = f64::from_le_bytes(b[l.time..l.time + 8].try_into().unwrap());
        let own = f64::from_le_bytes(b[l.internal..l.internal + 8].try_into().unwrap());
        assert_eq!(own.to_bits(), time.to_bits(), "{what}: the generator's time is the instance's");
        for off in [1e-3, -1e-3, 1e-12] {
            assert_refused(&f, held, &forge(b, l.internal, &le(time + off)), "is not the instance's time");
        }
        assert_refused(&f, held, &forge(b, l.internal, &le(f64::NAN)), "time is NaN");
        assert_accepted(&f, b, what);
    }
    let (l, e) = (Layout::of(&s, &running), Layout::of(&s, &early));
    for (name, bad) in [("rampDuration", 0.0), ("chirpDuration", -1.0), ("sineFrequency", -2.0)] {
        assert_refused(&f, held, &forge(&running, l.value(name), &le(bad)), "not physical");
        assert_accepted(&f, &forge(&early, e.value(name), &le(bad)), &format!("{name} = {bad} before initialization"));
    }
}
