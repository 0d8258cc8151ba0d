//! Time as the master gives it.
#![forbid(unsafe_code)]

/// Tolerance for comparing the master's currentCommunicationPoint with the FMU's time:
/// masters accumulate floating-point time, so an exact comparison would fail them.
pub fn time_tolerance(time: f64) -> f64 {
    1e-9 * time.abs().max(1.0)
}
