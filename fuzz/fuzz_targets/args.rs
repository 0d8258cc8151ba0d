//! The arbitrary arguments the call-sequence driver passes (calls.rs, over FMI 2.0 in
//! driver.rs and FMI 3.0 in driver3.rs): Reals, value references, counts, FMU-state pointers, times,
//! and the step budget that keeps one input from integrating for seconds.
#![allow(dead_code)]

use std::ffi::{c_char, CString};
use std::ptr;

use fmu_export::testing::fnv1a_64;

use libfuzzer_sys::arbitrary::{self, Arbitrary};

const SPECIAL: [f64; 16] = fmu_export::testing::with_extreme_reals([1e-3, 1.0, -1.0, 0.5, 1e9]);

/// A Real argument: a special value, a small multiple of 1e-3, or any bit pattern.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum F {
    Special(u8),
    Small(i16),
    Bits(u64),
}

impl F {
    pub fn get(self) -> f64 {
        match self {
            F::Special(i) => SPECIAL[i as usize % SPECIAL.len()],
            F::Small(k) => k as f64 * 1e-3,
            F::Bits(b) => f64::from_bits(b),
        }
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    Known(u8),
    Raw(u32),
}

impl Vr {
    /// A value reference of `known` (what modelDescription.xml declares), or any number.
    pub fn get(self, known: &[u32]) -> u32 {
        match self {
            Vr::Known(i) if !known.is_empty() => known[i as usize % known.len()],
            Vr::Known(i) => i as u32,
            Vr::Raw(vr) => vr,
        }
    }
}

/// The count a call claims for its arrays.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Count {
    Exact,
    Zero,
    /// A huge count, passed with NULL arrays only.
    Huge,
    Small(u8),
}

impl Count {
    /// The count to pass for `len` elements, and whether the arrays must be NULL (a count
    /// beyond the arrays is passed with NULL arrays only: a master that lies about a
    /// non-NULL array's length is outside any contract).
    pub fn of(self, len: usize) -> (usize, bool) {
        match self {
            Count::Exact => (len, false),
            Count::Zero => (0, false),
            Count::Huge => (usize::MAX / 8, true),
            Count::Small(n) => ((n % 8) as usize, n as usize % 8 > len),
        }
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum StateArg {
    Null,
    Held(u8),
    Freed(u8),
    /// A live state of another slot.
    Foreign(u8),
    /// Memory that is not an FMU state.
    Garbage,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Time {
    /// The FMU's time as the driver tracks it (the end of the last accepted step).
    Now,
    Off(F),
}

/// A serialized state's bytes after the driver's mutations: `cut` bytes off the end, the
/// `edits`, and (`reseal`) the trailing FNV-1a checksum recomputed so the edits get past it.
pub fn mutate_blob(mut bytes: Vec<u8>, edits: &[(u16, u8)], reseal: bool, cut: u8) -> Vec<u8> {
    bytes.truncate(bytes.len().saturating_sub(cut as usize % 3));
    for (at, b) in edits {
        if !bytes.is_empty() {
            let n = bytes.len();
            bytes[*at as usize % n] = *b;
        }
    }
    if reseal && bytes.len() > 8 {
        let n = bytes.len() - 8;
        let sum = fnv1a_64(&bytes[..n]);
        bytes[n..].copy_from_slice(&sum.to_le_bytes());
    }
    bytes
}

/// The strings of a set: NUL bytes made 1 so that each is one C string, or NULL.
pub fn texts<V>(values: &[(V, Option<Vec<u8>>)]) -> Vec<Option<CString>> {
    values
        .iter()
        .map(|(_, t)| t.as_ref().map(|b| CString::new(b.iter().map(|&c| c.max(1)).collect::<Vec<u8>>()).unwrap()))
        .collect()
}

/// The pointers to pass for `texts`.
pub fn text_ptrs(texts: &[Option<CString>]) -> Vec<*const c_char> {
    texts.iter().map(|t| t.as_ref().map_or(ptr::null(), |t| t.as_ptr())).collect()
}

pub fn null_or<T>(null: bool, v: &mut [T]) -> *mut T {
    if null {
        ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// One of `v`, chosen by `i`, or NULL if `v` is empty.
pub fn pick<T>(v: &[*mut T], i: u8) -> *mut T {
    if v.is_empty() {
        ptr::null_mut()
    } else {
        v[i as usize % v.len()]
    }
}

/// 0: a proper name, 1: an empty one, 2: NULL.
pub fn name_choice(k: u8) -> u8 {
    match k % 8 {
        6 => 1,
        7 => 2,
        _ => 0,
    }
}

/// Simulated seconds one input may ask the FMU to integrate, summed over its steps. A
/// nonlinear step integrates with error control until the integrator's limit of internal
/// steps, so an input of steps of 1e9 s spent seconds in the integrator per step, under
/// AddressSanitizer, finding nothing a short step does not find: such steps are not sent
/// once the budget is spent. The steps the FMU must refuse before integrating (a step size
/// that is not positive and finite, a communication point that is not the FMU's time) are
/// always sent. FUZZ_STEP_BUDGET=inf gives the drivers as they were before the budget.
pub const STEP_BUDGET_S: f64 = 20.0;

static BUDGET_S: std::sync::LazyLock<f64> = std::sync::LazyLock::new(|| {
    std::env::var("FUZZ_STEP_BUDGET").ok().and_then(|v| v.parse().ok()).unwrap_or(STEP_BUDGET_S)
});

/// What is left of one input's step budget.
pub struct Budget(f64);

impl Default for Budget {
    fn default() -> Self {
        Budget(*BUDGET_S)
    }
}

impl Budget {
    /// Whether a step from `t` by `h` on an instance at time `now` is sent: one the FMU must
    /// refuse before integrating, or one within the budget, which it then spends.
    pub fn admits(&mut self, now: f64, t: f64, h: f64) -> bool {
        // An unknown time (NaN) may be any: the step is counted.
        let at_now = now.is_nan() || (t - now).abs() <= 1e-6 * (1.0 + now.abs());
        let integrates = h > 0.0 && h.is_finite() && at_now && (t + h).is_finite();
        if !integrates {
            return true;
        }
        if h > self.0 {
            return false;
        }
        self.0 -= h;
        true
    }
}

/// An FMU state as both versions hand it out (fmi2FMUstate, fmi3FMUState).
pub type StatePtr = *mut std::ffi::c_void;

/// The FMU states a driver has seen die, the serialized ones it keeps to read back, and
/// memory that is not a state: what `StateArg` picks from besides the slots' own.
pub struct States {
    pub freed: Vec<StatePtr>,
    pool: Vec<Vec<u8>>,
    garbage: Box<[u64; 64]>,
}

impl Default for States {
    fn default() -> Self {
        States { freed: Vec::new(), pool: Vec::new(), garbage: Box::new([0x5a5a; 64]) }
    }
}

impl States {
    /// The pointer `s` stands for, `own` and `other` being the states the calling slot and
    /// the next slot hold (None: no instance there).
    pub fn pick(&self, s: StateArg, own: Option<&[StatePtr]>, other: Option<&[StatePtr]>) -> StatePtr {
        match s {
            StateArg::Null => ptr::null_mut(),
            StateArg::Held(i) => own.map_or(ptr::null_mut(), |o| pick(o, i)),
            StateArg::Freed(i) => pick(&self.freed, i),
            StateArg::Foreign(i) => other.map_or(ptr::null_mut(), |o| pick(o, i)),
            StateArg::Garbage => self.garbage.as_ptr() as StatePtr,
        }
    }

    /// Keeps a serialized state the FMU wrote (up to 16).
    pub fn keep(&mut self, bytes: Vec<u8>) {
        if self.pool.len() < 16 {
            self.pool.push(bytes);
        }
    }

    /// A kept serialized state (`source` picks which; none yet: no bytes), mutated as
    /// `mutate_blob` does.
    pub fn blob(&self, source: u8, edits: &[(u16, u8)], reseal: bool, cut: u8) -> Vec<u8> {
        let bytes =
            if self.pool.is_empty() { Vec::new() } else { self.pool[source as usize % self.pool.len()].clone() };
        mutate_blob(bytes, edits, reseal, cut)
    }
}

/// The time a call at `t` passes for an instance at `now`: just after it, or any.
pub fn time_arg(t: Time, now: f64, after: f64) -> f64 {
    match t {
        Time::Now => now + after,
        Time::Off(x) => x.get(),
    }
}

/// The continuous states to set (at least `nx`, padded with 0) and the count and NULL-ness
/// to pass; `Exact` is the model's `nx`.
pub fn states_arg(values: &[F], count: Count, nx: usize) -> (Vec<f64>, usize, bool) {
    let mut x: Vec<f64> = values.iter().map(|v| v.get()).collect();
    x.resize(x.len().max(nx), 0.0);
    let (n, null) = match count {
        Count::Exact => (nx, false),
        other => other.of(x.len()),
    };
    (x, n, null)
}

/// The length to pass for a vector the model has `expected` elements of, whether the
/// array must be NULL, and an output array with room for what is passed.
pub fn vector_arg(count: Count, expected: usize) -> (usize, bool, Vec<f64>) {
    let (n, huge) = match count {
        Count::Exact => (expected, false),
        Count::Huge => (usize::MAX / 8, true),
        Count::Zero => (0, false),
        Count::Small(k) => ((k % 16) as usize, false),
    };
    (n, huge, vec![0.0; n.min(16).max(expected)])
}

// The arguments of the operations that both versions' drivers make, each carried by its
// version's `Op` (as fields there, they were read from the fuzzer's bytes in the same order).

#[derive(Arbitrary, Debug)]
pub struct Logging {
    pub slot: u8,
    pub on: bool,
    pub categories: Vec<u8>,
    pub count: Count,
}

/// fmi2SetupExperiment's or fmi3EnterInitializationMode's times.
#[derive(Arbitrary, Debug)]
pub struct Start {
    pub slot: u8,
    pub tolerance: Option<F>,
    pub start: F,
    pub stop: Option<F>,
}

#[derive(Arbitrary, Debug)]
pub struct Reals {
    pub slot: u8,
    pub values: Vec<(Vr, F)>,
    pub count: Count,
    pub null_vrs: bool,
    pub null_values: bool,
}

#[derive(Arbitrary, Debug)]
pub struct Gets {
    pub slot: u8,
    pub vrs: Vec<Vr>,
    pub count: Count,
}

#[derive(Arbitrary, Debug)]
pub struct Strings {
    pub slot: u8,
    pub values: Vec<(Vr, Option<Vec<u8>>)>,
    pub count: Count,
}

/// A run of steps at the FMU's time, the input set before each.
#[derive(Arbitrary, Debug)]
pub struct Steps {
    pub slot: u8,
    pub steps: u8,
    pub h: F,
    pub input: F,
}

#[derive(Arbitrary, Debug)]
pub struct SetTime {
    pub slot: u8,
    pub t: Time,
}

#[derive(Arbitrary, Debug)]
pub struct SetStates {
    pub slot: u8,
    pub values: Vec<F>,
    pub count: Count,
}

/// One of the model's vectors, `which` as `Table::vectors` orders them.
#[derive(Arbitrary, Debug)]
pub struct Vector {
    pub slot: u8,
    pub which: u8,
    pub count: Count,
    pub null: bool,
}

#[derive(Arbitrary, Debug)]
pub struct StateCall {
    pub slot: u8,
    pub op: StateOp,
}

/// An FMU-state operation with its arbitrary arguments, the same in both versions.
#[derive(Arbitrary, Debug)]
pub enum StateOp {
    Get { into: StateArg },
    Set { state: StateArg },
    Free { state: Option<StateArg> },
    SerializedSize { state: StateArg, null: bool },
    Serialize { state: StateArg, short: u8, null: bool },
    Deserialize { source: u8, edits: Vec<(u16, u8)>, reseal: bool, cut: u8, into: StateArg },
}

/// The C names of the six FMU-state functions of a version.
pub struct StateNames {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
}

/// What `state_op` needs of a driver: its version's FMU-state functions on a slot's instance
/// (NULL if the slot is empty), the states it holds, and the checks of every outcome. Both
/// versions' statuses are C unsigned ints with OK = 0.
pub trait StateCalls {
    const NAMES: StateNames;
    fn state(&self, slot: u8, arg: StateArg) -> StatePtr;
    fn states(&mut self) -> &mut States;
    /// The states the instance in `slot` holds, if there is one.
    fn held(&mut self, slot: u8) -> Option<&mut Vec<StatePtr>>;
    fn check(&mut self, slot: u8, what: &str, status: u32, reals: &[f64]);
    fn get(&mut self, slot: u8, into: *mut StatePtr) -> u32;
    fn set(&mut self, slot: u8, state: StatePtr) -> u32;
    /// After a set that returned OK: reads the restored time back, where a master steps on
    /// from, and checks that call.
    fn restored(&mut self, slot: u8);
    fn free(&mut self, slot: u8, state: *mut StatePtr) -> u32;
    fn size(&mut self, slot: u8, state: StatePtr, size: *mut usize) -> u32;
    fn serialize(&mut self, slot: u8, state: StatePtr, bytes: *mut u8, n: usize) -> u32;
    fn deserialize(&mut self, slot: u8, bytes: &[u8], into: *mut StatePtr) -> u32;
}

/// Makes `op` on the instance in `slot` and checks the outcome; a state the FMU hands out
/// into a NULL target is held by the slot until it is freed.
pub fn state_op<D: StateCalls>(d: &mut D, slot: u8, op: &StateOp) {
    const OK: u32 = 0;
    let names = D::NAMES;
    // NULL for `Garbage`: the FMU is asked to write a state through a NULL pointer.
    let target_of = |into: &StateArg, target: &mut StatePtr| {
        if matches!(into, StateArg::Garbage) {
            ptr::null_mut()
        } else {
            target as *mut StatePtr
        }
    };
    let hold = |d: &mut D, s: u32, was_null: bool, target: StatePtr| {
        if s == OK && was_null && !target.is_null() {
            if let Some(held) = d.held(slot) {
                held.push(target);
            }
        }
    };
    match op {
        StateOp::Get { into } => {
            let mut target = d.state(slot, *into);
            let was_null = target.is_null();
            let s = d.get(slot, target_of(into, &mut target));
            hold(d, s, was_null, target);
            d.check(slot, names.get, s, &[]);
        }
        StateOp::Set { state } => {
            let s = d.set(slot, d.state(slot, *state));
            d.check(slot, names.set, s, &[]);
            if s == OK {
                d.restored(slot);
            }
        }
        StateOp::Free { state } => {
            let mut target = state.map_or(ptr::null_mut(), |st| d.state(slot, st));
            let p = target;
            let s = d.free(slot, if state.is_none() { ptr::null_mut() } else { &mut target });
            if s == OK && !p.is_null() {
                if let Some(held) = d.held(slot) {
                    held.retain(|h| *h != p);
                }
                d.states().freed.push(p);
            }
            d.check(slot, names.free, s, &[]);
        }
        StateOp::SerializedSize { state, null } => {
            let mut size = 0usize;
            let s = d.size(slot, d.state(slot, *state), if *null { ptr::null_mut() } else { &mut size });
            d.check(slot, names.size, s, &[]);
        }
        StateOp::Serialize { state, short, null } => {
            let st = d.state(slot, *state);
            let mut size = 0usize;
            let s = d.size(slot, st, &mut size);
            d.check(slot, names.size, s, &[]);
            let n = if s == OK { size.saturating_sub(*short as usize % 4) } else { 16 };
            let mut bytes = vec![0u8; n];
            let s = d.serialize(slot, st, null_or(*null, &mut bytes), n);
            if s == OK {
                d.states().keep(bytes);
            }
            d.check(slot, names.serialize, s, &[]);
        }
        StateOp::Deserialize { source, edits, reseal, cut, into } => {
            let data = d.states().blob(*source, edits, *reseal, *cut);
            let mut target = d.state(slot, *into);
            let was_null = target.is_null();
            let s = d.deserialize(slot, &data, target_of(into, &mut target));
            hold(d, s, was_null, target);
            d.check(slot, names.deserialize, s, &[]);
        }
    }
}
