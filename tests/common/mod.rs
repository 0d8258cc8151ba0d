//! The harness of the host's C-ABI tests: the importer of harness.rs, shared with
//! platform-tests/, and what only the host's tests use (the committed model description,
//! proptest).
#![allow(dead_code)]

mod harness;

pub use harness::*;

/// The value reference the committed FMI 3.0 modelDescription.xml gives a variable the table
/// does not have (time, the event indicators): read from the file an importer reads.
pub fn described_vr(name: &str) -> u32 {
    let xml =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/fmi3/modelDescription.xml"))
            .expect("the committed 3.0 description");
    let at = xml.find(&format!("name=\"{name}\" valueReference=\"")).unwrap_or_else(|| panic!("{name} declared"));
    let rest = &xml[at + name.len() + 24..];
    rest[..rest.find('"').unwrap()].parse().unwrap()
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The proptest runner of a call-sequence fuzzer: FUZZ_CASES cases (`cases` if unset), seeded
/// by FUZZ_SEED or else the clock; and the seed, for the rerun line a failure prints.
pub fn fuzz_runner(cases: u32) -> (proptest::test_runner::TestRunner, u64) {
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let cases = env_or("FUZZ_CASES", cases);
    let seed: u64 = env_or(
        "FUZZ_SEED",
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.as_nanos() as u64),
    );
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 10_000, ..Config::default() };
    (TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)), seed)
}

/// Asserts that each exact derivative equals the central difference (up - down) / (2 h) to
/// `tolerance` of the larger of the two (or of `floor`, near zero); `what(i)` names row i.
pub fn assert_central_difference(
    exact: &[f64],
    (up, down, h): (&[f64], &[f64], f64),
    (tolerance, floor): (f64, f64),
    what: impl Fn(usize) -> String,
) {
    for (i, &d) in exact.iter().enumerate() {
        let numeric = (up[i] - down[i]) / (2.0 * h);
        let scale = d.abs().max(numeric.abs()).max(floor);
        assert!((d - numeric).abs() < tolerance * scale, "{}: exact {d} vs central difference {numeric}", what(i));
    }
}
