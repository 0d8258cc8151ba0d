//! The 44 functions of the FMI 2.0 C API as one table of function pointers: what an
//! importer has after loading an FMU. `export_fmu!` fills one for the FMU it defines
//! (`exports::FUNCTIONS`), which proves at compile time that every function has the exact
//! type of the standard's header (fmi-sys's `fmi2XxxTYPE`), and which the boundary tests
//! drive like a master would.
#![forbid(unsafe_code)]

use fmi_sys::fmi2::*;

/// Every FMI 2.0 function (common, Co-Simulation, Model Exchange), by its name without `fmi2`.
#[derive(Debug, Clone, Copy)]
pub struct Functions {
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub get_version: fmi2GetVersionTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub terminate: fmi2TerminateTYPE,
    pub reset: fmi2ResetTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_fmu_state: fmi2GetFMUstateTYPE,
    pub set_fmu_state: fmi2SetFMUstateTYPE,
    pub free_fmu_state: fmi2FreeFMUstateTYPE,
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    pub serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    pub deserialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
    pub get_directional_derivative: fmi2GetDirectionalDerivativeTYPE,
    pub enter_event_mode: fmi2EnterEventModeTYPE,
    pub new_discrete_states: fmi2NewDiscreteStatesTYPE,
    pub enter_continuous_time_mode: fmi2EnterContinuousTimeModeTYPE,
    pub completed_integrator_step: fmi2CompletedIntegratorStepTYPE,
    pub set_time: fmi2SetTimeTYPE,
    pub set_continuous_states: fmi2SetContinuousStatesTYPE,
    pub get_derivatives: fmi2GetDerivativesTYPE,
    pub get_event_indicators: fmi2GetEventIndicatorsTYPE,
    pub get_continuous_states: fmi2GetContinuousStatesTYPE,
    pub get_nominals_of_continuous_states: fmi2GetNominalsOfContinuousStatesTYPE,
    pub set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE,
    pub get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE,
    pub do_step: fmi2DoStepTYPE,
    pub cancel_step: fmi2CancelStepTYPE,
    pub get_status: fmi2GetStatusTYPE,
    pub get_real_status: fmi2GetRealStatusTYPE,
    pub get_integer_status: fmi2GetIntegerStatusTYPE,
    pub get_boolean_status: fmi2GetBooleanStatusTYPE,
    pub get_string_status: fmi2GetStringStatusTYPE,
}
