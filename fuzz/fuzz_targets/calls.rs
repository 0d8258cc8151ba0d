//! The call-sequence driver, written once for both versions: libFuzzer's bytes become calls
//! on three instance slots, with the arguments of args.rs: value references known and
//! unknown, counts that match, are 0 or are larger than the arrays (with NULL arrays only: a
//! master that lies about a non-NULL array's length is outside any contract), NaN and the
//! infinities, NULL pointers, FMU states that are NULL, foreign, freed or not states at all,
//! serialized bytes mutated with and without a recomputed checksum.
//!
//! It checks what must hold whatever the arguments: nothing panics (libFuzzer's panic hook
//! aborts even inside the boundary's catch_unwind), no status is fmiXFatal (the fuzz build has
//! no panic hook) or not a status at all, every Real handed out with fmiXOK or fmiXWarning is
//! finite; and, from the standard's state machines as the layer's oracle gives them
//! (`fmu_export::testing::oracle`, the proptest fuzzers' too), that a call the standard does
//! not allow in the instance's state returns fmiXError. The driver follows each instance's
//! state through the statuses; after fmiXSetFMUstate it no longer knows it (the snapshot's
//! state) until fmiXReset or a new instance.
//!
//! A version is a `Side` (driver.rs for 2.0, driver3.rs for 3.0): its calls with their own
//! arguments, and the checks of its logger; `Table` is what the two tables of function
//! pointers share.

use std::ffi::c_void;
use std::ptr;

use crate::args::{
    null_or, states_arg, text_ptrs, texts, time_arg, vector_arg, Budget, Count, Reals, StateArg, StateCalls,
    StateNames, StatePtr, States, Time, Vr, F,
};
use fmi_sys::fmi2::fmi2Byte;
use fmi_sys::fmi3::fmi3Byte;
use fmu_export::fmi2::functions::Functions;
use fmu_export::fmi3::functions::Functions3;
use fmu_export::testing::oracle::{Follower, Version, FATAL, OK, WARNING};
use fmu_export::testing::Declared;
use fmu_export::{FmuModel, Interface};

/// A call through the table `$f` of the function `$func`, with the driver's arguments.
macro_rules! call {
    ($f:expr, $func:ident $(, $arg:expr)*) => {{
        // SAFETY: the driver passes a live instance or NULL, arrays of at least the count it
        // passes or NULL, and writable outputs or NULL.
        unsafe { ($f.$func.expect(stringify!($func)))($($arg),*) }
    }};
}
pub(crate) use call;

/// An instance as both versions hand it out (fmi2Component, fmi3Instance).
pub type InstancePtr = *mut c_void;
/// Both versions' statuses are C unsigned ints, numbered alike.
pub type Status = u32;
/// A function that reads one Float64 vector of the model (fmiXGetContinuousStates and its like).
pub type VectorFn = Option<unsafe extern "C" fn(InstancePtr, *mut f64, usize) -> Status>;
/// fmiXSetContinuousStates.
pub type SetVectorFn = Option<unsafe extern "C" fn(InstancePtr, *const f64, usize) -> Status>;
/// fmiXSetTime.
pub type SetTimeFn = Option<unsafe extern "C" fn(InstancePtr, f64) -> Status>;

/// The functions that both versions' tables have under one name and with one type (but for
/// the byte of a serialized state: fmi2Byte is a C char, fmi3Byte an unsigned one).
pub trait Table: 'static {
    type Byte;
    /// "fmi2" or "fmi3".
    const PREFIX: &'static str;
    /// The name of the Real type: "Real" or "Float64".
    const REAL: &'static str;
    const STATE_NAMES: StateNames;
    /// The C names and functions of the continuous states, their derivatives, the event
    /// indicators and the nominals, in this order.
    fn vectors(&self) -> [(&'static str, VectorFn); 4];
    fn free_instance(&self) -> Option<unsafe extern "C" fn(InstancePtr)>;
    fn get_fmu_state(&self) -> Option<unsafe extern "C" fn(InstancePtr, *mut StatePtr) -> Status>;
    fn set_fmu_state(&self) -> Option<unsafe extern "C" fn(InstancePtr, StatePtr) -> Status>;
    fn free_fmu_state(&self) -> Option<unsafe extern "C" fn(InstancePtr, *mut StatePtr) -> Status>;
    fn serialized_fmu_state_size(&self) -> Option<unsafe extern "C" fn(InstancePtr, StatePtr, *mut usize) -> Status>;
    fn serialize_fmu_state(
        &self,
    ) -> Option<unsafe extern "C" fn(InstancePtr, StatePtr, *mut Self::Byte, usize) -> Status>;
    fn deserialize_fmu_state(
        &self,
    ) -> Option<unsafe extern "C" fn(InstancePtr, *const Self::Byte, usize, *mut StatePtr) -> Status>;
    fn set_time(&self) -> SetTimeFn;
    fn set_continuous_states(&self) -> SetVectorFn;
}

/// `Table` for the table `$table` of the version whose names begin with `$prefix`, whose
/// Real is `$real`, whose FMU-state functions are named with `$state` (2.0 writes "FMUstate"
/// and "DeSerialize", 3.0 "FMUState" and "Deserialize"), and whose state derivatives are got
/// by `$derivatives`, named `$derivatives_name`.
macro_rules! table {
    ($table:ty, $byte:ty, $prefix:literal, $real:literal, $state:literal, $deserialize:literal,
     $derivatives:ident, $derivatives_name:literal) => {
        impl Table for $table {
            type Byte = $byte;
            const PREFIX: &'static str = $prefix;
            const REAL: &'static str = $real;
            const STATE_NAMES: StateNames = StateNames {
                get: concat!($prefix, "Get", $state),
                set: concat!($prefix, "Set", $state),
                free: concat!($prefix, "Free", $state),
                size: concat!($prefix, "Serialized", $state, "Size"),
                serialize: concat!($prefix, "Serialize", $state),
                deserialize: concat!($prefix, $deserialize, $state),
            };

            fn vectors(&self) -> [(&'static str, VectorFn); 4] {
                [
                    (concat!($prefix, "GetContinuousStates"), self.get_continuous_states),
                    (concat!($prefix, $derivatives_name), self.$derivatives),
                    (concat!($prefix, "GetEventIndicators"), self.get_event_indicators),
                    (concat!($prefix, "GetNominalsOfContinuousStates"), self.get_nominals_of_continuous_states),
                ]
            }

            table!(@get $table: free_instance -> Option<unsafe extern "C" fn(InstancePtr)>);
            table!(@get $table: get_fmu_state -> Option<unsafe extern "C" fn(InstancePtr, *mut StatePtr) -> Status>);
            table!(@get $table: set_fmu_state -> Option<unsafe extern "C" fn(InstancePtr, StatePtr) -> Status>);
            table!(@get $table: free_fmu_state -> Option<unsafe extern "C" fn(InstancePtr, *mut StatePtr) -> Status>);
            table!(@get $table: serialized_fmu_state_size
                -> Option<unsafe extern "C" fn(InstancePtr, StatePtr, *mut usize) -> Status>);
            table!(@get $table: serialize_fmu_state
                -> Option<unsafe extern "C" fn(InstancePtr, StatePtr, *mut $byte, usize) -> Status>);
            table!(@get $table: deserialize_fmu_state
                -> Option<unsafe extern "C" fn(InstancePtr, *const $byte, usize, *mut StatePtr) -> Status>);
            table!(@get $table: set_time -> SetTimeFn);
            table!(@get $table: set_continuous_states -> SetVectorFn);
        }
    };
    (@get $table:ty: $field:ident -> $ty:ty) => {
        fn $field(&self) -> $ty {
            self.$field
        }
    };
}

table!(Functions, fmi2Byte, "fmi2", "Real", "FMUstate", "DeSerialize", get_derivatives, "GetDerivatives");
table!(
    Functions3,
    fmi3Byte,
    "fmi3",
    "Float64",
    "FMUState",
    "Deserialize",
    get_continuous_state_derivatives,
    "GetContinuousStateDerivatives"
);

/// What the driver knows of its FMU, as an importer knows it from modelDescription.xml.
pub struct Fmu<T: 'static> {
    pub f: &'static T,
    pub declared: Declared,
    pub vrs: Vec<u32>,
    /// The Real input a run of steps sets before each step, if the FMU has one.
    pub input: Option<u32>,
    /// The value reference of the independent variable, where the description declares one
    /// (3.0).
    #[allow(dead_code)] // read by the 3.0 side only, which the 2.0 targets do not build
    pub time: Option<u32>,
}

impl<T: 'static> Fmu<T> {
    /// The description of `M`, with `more` value references than its table's (the 3.0
    /// description's own variables).
    pub fn describe<M: FmuModel>(f: &'static T, input: Option<&str>, more: &[u32]) -> Fmu<T> {
        let table = M::table();
        Fmu {
            f,
            declared: Declared::of::<M>(),
            vrs: table.variables.iter().map(|v| v.vr).chain(more.iter().copied()).collect(),
            input: input.map(|name| table.variables.iter().find(|v| v.name == name).expect("the input").vr),
            time: None,
        }
    }
}

/// A version of the standard as the driver drives it.
pub trait Side: Sized + 'static {
    const VERSION: Version;
    /// The version's table of function pointers.
    type Functions: Table;
    type Op: std::fmt::Debug;
    /// What an instance keeps besides what every instance keeps: its logger's record.
    type Own;

    /// fmi2SetString or fmi3SetString (with as many values as value references).
    fn set_string(
        d: &Driver<'_, Self>,
        slot: u8,
        vrs: *mut u32,
        n: usize,
        values: *mut *const std::ffi::c_char,
    ) -> Status;

    /// Makes one operation and checks it.
    fn op(d: &mut Driver<'_, Self>, op: &Self::Op);
    /// The checks of the version's logger after `what` on slot `i` returned `status`.
    fn check_log(slots: &mut [Option<Inst<Self>>; 3], i: usize, what: &str, status: Status);
    /// fmi2SetReal or fmi3SetFloat64 (with as many values as value references).
    fn set_reals(d: &Driver<'_, Self>, slot: u8, vrs: *const u32, n: usize, values: *const f64) -> Status;
    /// fmiXDoStep from `t` by `h`; `nulls` chooses which output pointer is NULL, where the
    /// version has them.
    fn do_step(d: &mut Driver<'_, Self>, slot: u8, t: f64, h: f64, nulls: u8);
    /// After a restored snapshot: reads back the time, where a master steps on from, with
    /// `Driver::restored_time`.
    fn restored(d: &mut Driver<'_, Self>, slot: u8);
}

/// One instance of a slot.
pub struct Inst<S: Side> {
    pub c: InstancePtr,
    pub time: f64,
    pub held: Vec<StatePtr>,
    /// Where the instance is in its state machine, if the driver knows.
    pub at: Follower,
    pub own: S::Own,
}

impl<S: Side> Inst<S> {
    pub fn new(c: InstancePtr, interface: Interface, own: S::Own) -> Self {
        Inst { c, time: 0.0, held: Vec::new(), at: Follower::new(S::VERSION, interface), own }
    }
}

pub struct Driver<'a, S: Side> {
    pub fmu: &'a Fmu<S::Functions>,
    slots: [Option<Inst<S>>; 3],
    pub states: States,
    budget: Budget,
    /// How many instances the driver asked for: each 2.0 instance gets a name of its own.
    #[allow(dead_code)] // read by the 2.0 side only, which the 3.0 target does not build
    pub made: u64,
}

impl<'a, S: Side> Driver<'a, S> {
    pub fn new(fmu: &'a Fmu<S::Functions>) -> Self {
        Driver { fmu, slots: [None, None, None], states: States::default(), budget: Budget::default(), made: 0 }
    }

    pub fn run(&mut self, ops: &[S::Op]) {
        for op in ops {
            S::op(self, op);
        }
    }

    /// The instance of `slot`, or NULL if the slot is empty.
    pub fn c(&self, slot: u8) -> InstancePtr {
        self.slots[slot as usize % 3].as_ref().map_or(ptr::null_mut(), |i| i.c)
    }

    pub fn inst(&mut self, slot: u8) -> Option<&mut Inst<S>> {
        self.slots[slot as usize % 3].as_mut()
    }

    /// The time of the instance of `slot` as the driver tracks it (0 for an empty slot).
    pub fn now(&self, slot: u8) -> f64 {
        self.slots[slot as usize % 3].as_ref().map_or(0.0, |i| i.time)
    }

    pub fn vr(&self, v: Vr) -> u32 {
        v.get(&self.fmu.vrs)
    }

    /// The value references and the values of a set of Reals.
    pub fn reals(&self, values: &[(Vr, F)]) -> (Vec<u32>, Vec<f64>) {
        values.iter().map(|(r, x)| (self.vr(*r), x.get())).unzip()
    }

    pub fn state(&self, slot: u8, s: StateArg) -> StatePtr {
        let held = |k: usize| self.slots[k % 3].as_ref().map(|o| &o.held[..]);
        self.states.pick(s, held(slot as usize), held(slot as usize + 1))
    }

    /// Frees the instance of `slot`, if there is one; its states die with it.
    pub fn release(&mut self, slot: u8) -> bool {
        let Some(old) = self.slots[slot as usize % 3].take() else { return false };
        // SAFETY: a live instance, freed once.
        unsafe { (self.fmu.f.free_instance().expect("free_instance"))(old.c) };
        self.states.freed.extend(old.held);
        true
    }

    /// Frees what `slot` holds and puts `inst` there.
    pub fn put(&mut self, slot: u8, inst: Option<Inst<S>>) {
        self.release(slot);
        self.slots[slot as usize % 3] = inst;
    }

    /// fmiXFreeInstance of the instance of `slot`, or of NULL if the slot is empty.
    pub fn free(&mut self, slot: u8) {
        if !self.release(slot) {
            // SAFETY: fmiXFreeInstance(NULL) does nothing.
            unsafe { (self.fmu.f.free_instance().expect("free_instance"))(ptr::null_mut()) };
        }
    }

    /// A call that takes nothing but the instance; its status.
    pub fn simple(&mut self, slot: u8, what: &str, f: Option<unsafe extern "C" fn(InstancePtr) -> Status>) -> Status {
        // SAFETY: a live instance or NULL.
        let s = unsafe { (f.expect(what))(self.c(slot)) };
        self.check(slot, what, s, &[]);
        s
    }

    /// The time `what` read back after a restored snapshot (`t`, if it returned `s` = OK),
    /// where the driver's steps go on from; and the checks of that call.
    pub fn restored_time(&mut self, slot: u8, what: &str, s: Status, t: f64) {
        if let Some(inst) = self.inst(slot) {
            inst.time = if s == OK { t } else { f64::NAN };
        }
        self.check(slot, what, s, &[t]);
    }

    /// The checks every call's outcome must pass; `what` is the C name.
    pub fn check(&mut self, slot: u8, what: &str, status: Status, reals: &[f64]) {
        let prefix = S::Functions::PREFIX;
        assert!(status <= FATAL, "{what}: {status} is not an {prefix}Status");
        assert_ne!(status, FATAL, "{what}: {prefix}Fatal without the panic hook");
        if status == OK || status == WARNING {
            assert!(
                reals.iter().all(|x| x.is_finite()),
                "{what}: a {} handed out with status {status}: {reals:?}",
                S::Functions::REAL
            );
        }
        let i = slot as usize % 3;
        if let Some(inst) = self.slots[i].as_mut() {
            inst.at.called(what, status);
        }
        S::check_log(&mut self.slots, i, what, status);
    }

    /// A step from `current` by `h`, unless the step budget is spent.
    pub fn step(&mut self, slot: u8, current: Time, h: f64, nulls: u8) {
        let now = self.now(slot);
        let t = time_arg(current, now, 0.0);
        if self.budget.admits(now, t, h) {
            S::do_step(self, slot, t, h, nulls);
        }
    }

    /// `steps` steps at the FMU's time, the input set to `input` before each.
    pub fn run_steps(&mut self, slot: u8, steps: u8, h: F, input: F) {
        let h = match h.get() {
            h if h > 0.0 && h <= 1.0 => h,
            _ => 1e-3,
        };
        for _ in 0..(steps % 64) {
            if let Some(vr) = self.fmu.input {
                let s = S::set_reals(self, slot, &vr, 1, &input.get());
                self.check(slot, &format!("{}Set{}", S::Functions::PREFIX, S::Functions::REAL), s, &[]);
            }
            self.step(slot, Time::Now, h, 0);
        }
    }

    pub fn set_time(&mut self, slot: u8, t: Time) {
        let t = time_arg(t, self.now(slot), 1e-3);
        // SAFETY: a live instance or NULL.
        let s = unsafe { (self.fmu.f.set_time().expect("set_time"))(self.c(slot), t) };
        self.check(slot, &format!("{}SetTime", S::Functions::PREFIX), s, &[]);
    }

    pub fn set_states(&mut self, slot: u8, values: &[F], count: Count) {
        let (mut x, n, null) = states_arg(values, count, self.fmu.declared.states);
        let set = self.fmu.f.set_continuous_states().expect("set_continuous_states");
        // SAFETY: a live instance or NULL, and an array of at least `n` or NULL.
        let s = unsafe { set(self.c(slot), null_or(null, &mut x), n) };
        self.check(slot, &format!("{}SetContinuousStates", S::Functions::PREFIX), s, &[]);
    }

    /// One of the model's vectors (`which` chooses as `Table::vectors` orders them).
    pub fn get_vector(&mut self, slot: u8, which: u8, count: Count, null: bool) {
        let expected = if which % 4 == 2 { self.fmu.declared.event_indicators } else { self.fmu.declared.states };
        let (n, huge, mut out) = vector_arg(count, expected);
        let (what, get) = self.fmu.f.vectors()[which as usize % 4];
        // SAFETY: a live instance or NULL, and room for `n` values or NULL.
        let s = unsafe { (get.expect(what))(self.c(slot), null_or(null || huge, &mut out), n) };
        let handed = if null || huge { &[][..] } else { &out[..n.min(out.len())] };
        self.check(slot, what, s, handed);
    }

    pub fn set_reals(&mut self, a: &Reals) {
        let (mut v, mut x) = self.reals(&a.values);
        let (n, null) = a.count.of(v.len());
        let s =
            S::set_reals(self, a.slot, null_or(null || a.null_vrs, &mut v), n, null_or(null || a.null_values, &mut x));
        self.check(a.slot, &format!("{}Set{}", S::Functions::PREFIX, S::Functions::REAL), s, &[]);
    }

    pub fn set_strings(&mut self, slot: u8, values: &[(Vr, Option<Vec<u8>>)], count: Count) {
        let mut v: Vec<u32> = values.iter().map(|(r, _)| self.vr(*r)).collect();
        let texts = texts(values);
        let mut x = text_ptrs(&texts);
        let (n, null) = count.of(v.len());
        let s = S::set_string(self, slot, null_or(null, &mut v), n, null_or(null, &mut x));
        self.check(slot, &format!("{}SetString", S::Functions::PREFIX), s, &[]);
    }
}

impl<S: Side> Drop for Driver<'_, S> {
    fn drop(&mut self) {
        for slot in 0..3 {
            self.release(slot);
        }
    }
}

impl<S: Side> StateCalls for Driver<'_, S> {
    const NAMES: StateNames = S::Functions::STATE_NAMES;

    fn state(&self, slot: u8, arg: StateArg) -> StatePtr {
        Driver::state(self, slot, arg)
    }

    fn states(&mut self) -> &mut States {
        &mut self.states
    }

    fn held(&mut self, slot: u8) -> Option<&mut Vec<StatePtr>> {
        self.inst(slot).map(|i| &mut i.held)
    }

    fn check(&mut self, slot: u8, what: &str, status: Status, reals: &[f64]) {
        Driver::check(self, slot, what, status, reals)
    }

    // SAFETY (every call below): a live instance or NULL, and the pointers state_op passes.
    fn get(&mut self, slot: u8, into: *mut StatePtr) -> Status {
        unsafe { (self.fmu.f.get_fmu_state().expect(S::Functions::STATE_NAMES.get))(self.c(slot), into) }
    }

    fn set(&mut self, slot: u8, state: StatePtr) -> Status {
        unsafe { (self.fmu.f.set_fmu_state().expect(S::Functions::STATE_NAMES.set))(self.c(slot), state) }
    }

    fn restored(&mut self, slot: u8) {
        S::restored(self, slot)
    }

    fn free(&mut self, slot: u8, state: *mut StatePtr) -> Status {
        unsafe { (self.fmu.f.free_fmu_state().expect(S::Functions::STATE_NAMES.free))(self.c(slot), state) }
    }

    fn size(&mut self, slot: u8, state: StatePtr, size: *mut usize) -> Status {
        let size_of = self.fmu.f.serialized_fmu_state_size().expect(S::Functions::STATE_NAMES.size);
        unsafe { size_of(self.c(slot), state, size) }
    }

    fn serialize(&mut self, slot: u8, state: StatePtr, bytes: *mut u8, n: usize) -> Status {
        let serialize = self.fmu.f.serialize_fmu_state().expect(S::Functions::STATE_NAMES.serialize);
        unsafe { serialize(self.c(slot), state, bytes.cast(), n) }
    }

    fn deserialize(&mut self, slot: u8, bytes: &[u8], into: *mut StatePtr) -> Status {
        let deserialize = self.fmu.f.deserialize_fmu_state().expect(S::Functions::STATE_NAMES.deserialize);
        unsafe { deserialize(self.c(slot), bytes.as_ptr().cast(), bytes.len(), into) }
    }
}
