//! Every FMI 2.0 function (common, Model Exchange and Co-Simulation), exported with the C signature of the
//! standard's headers. Each is one line into `guard`. The signatures are proved at compile
//! time by the `const _: fmi2XxxTYPE = Some(fmi2Xxx)` lines below, against fmi-sys's bindgen
//! types of the official headers, and again by a test that compiles the cbindgen header of
//! this file together with `fmi2Functions.h`.
//!
//! This file is compiled as a module of each FMU crate (see the `fmi2_export` crate docs), for
//! that crate's `crate::ExportedModel`.
#![allow(non_snake_case)]

use std::ffi::c_char;

use fmi_sys::fmi2::*;

use fmi2_export::guard::{self, StateVector};
use fmi2_export::instance::Func;

type M = crate::ExportedModel;


/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetTypesPlatform`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    guard::types_platform()
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetVersion`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    guard::version()
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetDebugLogging`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, loggingOn: fmi2Boolean, nCategories: usize, categories: *const fmi2String) -> fmi2Status {
    guard::set_debug_logging::<M>(c, loggingOn, nCategories, categories)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2Instantiate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(instanceName: fmi2String, fmuType: fmi2Type, fmuGUID: fmi2String, fmuResourceLocation: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, loggingOn: fmi2Boolean) -> fmi2Component {
    guard::instantiate::<M>(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible, loggingOn)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2FreeInstance`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    guard::free_instance::<M>(c)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetupExperiment`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, toleranceDefined: fmi2Boolean, tolerance: fmi2Real, startTime: fmi2Real, stopTimeDefined: fmi2Boolean, stopTime: fmi2Real) -> fmi2Status {
    guard::setup_experiment::<M>(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2EnterInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::EnterInitializationMode)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2ExitInitializationMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::ExitInitializationMode)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2Terminate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::Terminate)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2Reset`.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::Reset)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
    guard::get_real::<M>(c, vr, nvr, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2Integer) -> fmi2Status {
    guard::no_such_type::<M>(c, Func::GetValues, vr, nvr, "Integer")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
    guard::get_boolean::<M>(c, vr, nvr, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2String) -> fmi2Status {
    guard::no_such_type::<M>(c, Func::GetValues, vr, nvr, "String")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetReal`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
    guard::set_real::<M>(c, vr, nvr, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetInteger`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2Integer) -> fmi2Status {
    guard::no_such_type::<M>(c, Func::SetValues, vr, nvr, "Integer")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetBoolean`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
    guard::set_boolean::<M>(c, vr, nvr, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetString`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2String) -> fmi2Status {
    guard::no_such_type::<M>(c, Func::SetValues, vr, nvr, "String")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard::get_fmu_state::<M>(c, FMUstate)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    guard::set_fmu_state::<M>(c, FMUstate)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2FreeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard::free_fmu_state::<M>(c, FMUstate)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SerializedFMUstateSize`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    guard::serialized_size::<M>(c, FMUstate, size)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status {
    guard::serialize::<M>(c, FMUstate, serializedState, size)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2DeSerializeFMUstate`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, serializedState: *const fmi2Byte, size: usize, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    guard::deserialize::<M>(c, serializedState, size, FMUstate)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetDirectionalDerivative`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: fmi2Component, vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) -> fmi2Status {
    guard::get_directional_derivative::<M>(c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2EnterEventMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::EnterEventMode)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2NewDiscreteStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    guard::new_discrete_states::<M>(c, fmi2eventInfo)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2EnterContinuousTimeMode`.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guard::simple::<M>(c, Func::EnterContinuousTimeMode)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2CompletedIntegratorStep`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(c: fmi2Component, _noSetFMUStatePriorToCurrentPoint: fmi2Boolean, enterEventMode: *mut fmi2Boolean, terminateSimulation: *mut fmi2Boolean) -> fmi2Status {
    guard::completed_integrator_step::<M>(c, enterEventMode, terminateSimulation)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetTime`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guard::set_time::<M>(c, time)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    guard::set_continuous_states::<M>(c, x, nx)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetDerivatives`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    guard::get_state_vector::<M>(c, StateVector::Derivatives, derivatives, nx)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetEventIndicators`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, eventIndicators: *mut fmi2Real, ni: usize) -> fmi2Status {
    guard::get_state_vector::<M>(c, StateVector::EventIndicators, eventIndicators, ni)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    guard::get_state_vector::<M>(c, StateVector::States, x, nx)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetNominalsOfContinuousStates`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status {
    guard::get_state_vector::<M>(c, StateVector::Nominals, x_nominal, nx)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2SetRealInputDerivatives`.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *const fmi2Real) -> fmi2Status {
    guard::unsupported::<M>(c, Func::SetRealInputDerivatives, "canInterpolateInputs is false: inputs are held constant over a step")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetRealOutputDerivatives`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status {
    guard::unsupported::<M>(c, Func::GetRealOutputDerivatives, "maxOutputDerivativeOrder is 0")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2DoStep`.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, currentCommunicationPoint: fmi2Real, communicationStepSize: fmi2Real, noSetFMUStatePriorToCurrentPoint: fmi2Boolean) -> fmi2Status {
    guard::do_step::<M>(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2CancelStep`.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guard::unsupported::<M>(c, Func::CancelStep, "steps are synchronous: there is never one to cancel")
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2Status) -> fmi2Status {
    guard::no_status::<M>(c)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetRealStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    guard::get_real_status::<M>(c, s, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetIntegerStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2Integer) -> fmi2Status {
    guard::no_status::<M>(c)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetBooleanStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    guard::get_boolean_status::<M>(c, s, value)
}

/// # Safety
/// The caller honours the FMI 2.0 contract of `fmi2GetStringStatus`.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, _s: fmi2StatusKind, _value: *mut fmi2String) -> fmi2Status {
    guard::no_status::<M>(c)
}

// Compile-time proof that each export has the exact type of the standard header.
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
const _: fmi2TerminateTYPE = Some(fmi2Terminate);
const _: fmi2ResetTYPE = Some(fmi2Reset);
const _: fmi2GetRealTYPE = Some(fmi2GetReal);
const _: fmi2GetIntegerTYPE = Some(fmi2GetInteger);
const _: fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
const _: fmi2GetStringTYPE = Some(fmi2GetString);
const _: fmi2SetRealTYPE = Some(fmi2SetReal);
const _: fmi2SetIntegerTYPE = Some(fmi2SetInteger);
const _: fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
const _: fmi2SetStringTYPE = Some(fmi2SetString);
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
const _: fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
const _: fmi2NewDiscreteStatesTYPE = Some(fmi2NewDiscreteStates);
const _: fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
const _: fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
const _: fmi2SetTimeTYPE = Some(fmi2SetTime);
const _: fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
const _: fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
const _: fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
const _: fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
const _: fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
const _: fmi2DoStepTYPE = Some(fmi2DoStep);
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
