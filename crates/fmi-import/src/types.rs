//! The C types of the FMI 2.0 and FMI 3.0 APIs (fmi2TypesPlatform.h, fmi2FunctionTypes.h,
//! fmi3PlatformTypes.h, fmi3FunctionTypes.h): one definition for the whole workspace.
//!
//! Only `std`: an FMU (the export side) can use these types with
//! `default-features = false`.
#![allow(non_camel_case_types)]

use std::ffi::{c_char, c_int, c_void};

// ---------------------------------------------------------------------------------------
// The variable vocabulary of modelDescription.xml (both versions)
// ---------------------------------------------------------------------------------------

/// The data type of a variable; FMI 2 `Real`/`Integer` map to `Float64`/`Int32`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Deserialize))]
pub enum VarType {
    /// FMI 2 Real, FMI 3 Float64
    Float64,
    /// FMI 3 Float32
    Float32,
    /// FMI 3 Int8
    Int8,
    /// FMI 3 UInt8
    UInt8,
    /// FMI 3 Int16
    Int16,
    /// FMI 3 UInt16
    UInt16,
    /// FMI 2 Integer, FMI 3 Int32
    Int32,
    /// FMI 3 UInt32
    UInt32,
    /// FMI 3 Int64
    Int64,
    /// FMI 3 UInt64
    UInt64,
    /// Boolean
    Boolean,
    /// Enumeration (FMI 2: get/set as Integer; FMI 3: as Int64)
    Enumeration,
    /// String
    String,
    /// FMI 3 Binary (not supported by the master)
    Binary,
    /// FMI 3 Clock (not supported by the master)
    Clock,
}

impl VarType {
    /// The type of a variable element (`Real`, `Float64`, `Integer`, ...).
    pub fn from_element(name: &[u8]) -> Option<VarType> {
        Some(match name {
            b"Real" | b"Float64" => VarType::Float64,
            b"Float32" => VarType::Float32,
            b"Int8" => VarType::Int8,
            b"UInt8" => VarType::UInt8,
            b"Int16" => VarType::Int16,
            b"UInt16" => VarType::UInt16,
            b"Integer" | b"Int32" => VarType::Int32,
            b"UInt32" => VarType::UInt32,
            b"Int64" => VarType::Int64,
            b"UInt64" => VarType::UInt64,
            b"Boolean" => VarType::Boolean,
            b"Enumeration" => VarType::Enumeration,
            b"String" => VarType::String,
            b"Binary" => VarType::Binary,
            b"Clock" => VarType::Clock,
            _ => return None,
        })
    }

    /// Whether values of this type are carried as numbers (f64) by the master.
    pub fn is_numeric(self) -> bool {
        !matches!(self, VarType::String | VarType::Binary | VarType::Clock)
    }

    /// Float64 or Float32.
    pub fn is_real(self) -> bool {
        matches!(self, VarType::Float64 | VarType::Float32)
    }

    /// The FMI 3 element name (`Float64`, `Int32`, `Boolean`, ...).
    pub fn fmi3_element(self) -> &'static str {
        match self {
            VarType::Float64 => "Float64",
            VarType::Float32 => "Float32",
            VarType::Int8 => "Int8",
            VarType::UInt8 => "UInt8",
            VarType::Int16 => "Int16",
            VarType::UInt16 => "UInt16",
            VarType::Int32 => "Int32",
            VarType::UInt32 => "UInt32",
            VarType::Int64 => "Int64",
            VarType::UInt64 => "UInt64",
            VarType::Boolean => "Boolean",
            VarType::Enumeration => "Enumeration",
            VarType::String => "String",
            VarType::Binary => "Binary",
            VarType::Clock => "Clock",
        }
    }

    /// The FMI 2 element name (`Real`, `Integer`, `Boolean`, `Enumeration`, `String`),
    /// `None` for the types FMI 2 does not have.
    pub fn fmi2_element(self) -> Option<&'static str> {
        Some(match self {
            VarType::Float64 => "Real",
            VarType::Int32 => "Integer",
            VarType::Boolean => "Boolean",
            VarType::Enumeration => "Enumeration",
            VarType::String => "String",
            _ => return None,
        })
    }
}

/// Causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "camelCase")
)]
pub enum Causality {
    /// parameter
    Parameter,
    /// calculatedParameter
    CalculatedParameter,
    /// structuralParameter (FMI 3)
    StructuralParameter,
    /// input
    Input,
    /// output
    Output,
    /// local (the default)
    Local,
    /// independent (time)
    Independent,
}

/// Variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize),
    serde(rename_all = "camelCase")
)]
pub enum Variability {
    /// constant
    Constant,
    /// fixed
    Fixed,
    /// tunable
    Tunable,
    /// discrete
    Discrete,
    /// continuous
    Continuous,
}

impl Causality {
    /// The attribute value (`parameter`, `calculatedParameter`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

impl Variability {
    /// The attribute value (`constant`, `fixed`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

// ---------------------------------------------------------------------------------------
// FMI 2.0
// ---------------------------------------------------------------------------------------

/// `fmi2Component`
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`
pub type Fmi2ValueReference = u32;
/// `fmi2Real`
pub type Fmi2Real = f64;
/// `fmi2Integer`
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (an int: 0 false, 1 true)
pub type Fmi2Boolean = c_int;
/// `fmi2String`
pub type Fmi2String = *const c_char;
/// `fmi2Byte`
pub type Fmi2Byte = c_char;
/// `fmi2Status`: 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, 5 Pending.
pub type Fmi2Status = c_int;
/// `fmi2Type`: 0 fmi2ModelExchange, 1 fmi2CoSimulation.
pub type Fmi2Type = c_int;
/// `fmi2StatusKind`: 0 DoStepStatus, 1 PendingStatus, 2 LastSuccessfulTime, 3 Terminated.
pub type Fmi2StatusKind = c_int;

/// `fmi2ModelExchange`
pub const FMI2_MODEL_EXCHANGE: Fmi2Type = 0;
/// `fmi2CoSimulation`
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;
/// `fmi2DoStepStatus`
pub const FMI2_DO_STEP_STATUS: Fmi2StatusKind = 0;
/// `fmi2PendingStatus`
pub const FMI2_PENDING_STATUS: Fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`
pub const FMI2_LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// `fmi2Terminated`
pub const FMI2_TERMINATED: Fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: C-variadic (printf-style arguments after `message`).
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`
pub type Fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`
pub type Fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`
pub type Fmi2StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status);

/// `fmi2CallbackFunctions`
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// `logger`
    pub logger: Option<Fmi2CallbackLogger>,
    /// `allocateMemory`
    pub allocate_memory: Option<Fmi2CallbackAllocateMemory>,
    /// `freeMemory`
    pub free_memory: Option<Fmi2CallbackFreeMemory>,
    /// `stepFinished`
    pub step_finished: Option<Fmi2StepFinished>,
    /// `componentEnvironment`
    pub component_environment: Fmi2ComponentEnvironment,
}

/// `fmi2GetTypesPlatformTYPE`, `fmi2GetVersionTYPE`
pub type Fmi2GetStaticString = unsafe extern "C" fn() -> Fmi2String;
/// `fmi2SetDebugLoggingTYPE`
pub type Fmi2SetDebugLogging =
    unsafe extern "C" fn(Fmi2Component, Fmi2Boolean, usize, *const Fmi2String) -> Fmi2Status;
/// `fmi2InstantiateTYPE`
pub type Fmi2Instantiate = unsafe extern "C" fn(
    Fmi2String,
    Fmi2Type,
    Fmi2String,
    Fmi2String,
    *const Fmi2CallbackFunctions,
    Fmi2Boolean,
    Fmi2Boolean,
) -> Fmi2Component;
/// `fmi2FreeInstanceTYPE`
pub type Fmi2FreeInstance = unsafe extern "C" fn(Fmi2Component);
/// `fmi2SetupExperimentTYPE`
pub type Fmi2SetupExperiment = unsafe extern "C" fn(
    Fmi2Component,
    Fmi2Boolean,
    Fmi2Real,
    Fmi2Real,
    Fmi2Boolean,
    Fmi2Real,
) -> Fmi2Status;
/// `fmi2EnterInitializationModeTYPE`, `fmi2ExitInitializationModeTYPE`,
/// `fmi2TerminateTYPE`, `fmi2ResetTYPE`, `fmi2CancelStepTYPE`
pub type Fmi2ComponentCall = unsafe extern "C" fn(Fmi2Component) -> Fmi2Status;
/// `fmi2GetRealTYPE`
pub type Fmi2GetReal =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut Fmi2Real) -> Fmi2Status;
/// `fmi2SetRealTYPE`
pub type Fmi2SetReal =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const Fmi2Real) -> Fmi2Status;
/// `fmi2GetIntegerTYPE`, `fmi2GetBooleanTYPE`
pub type Fmi2GetInteger =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut Fmi2Integer) -> Fmi2Status;
/// `fmi2SetIntegerTYPE`, `fmi2SetBooleanTYPE`
pub type Fmi2SetInteger =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const Fmi2Integer) -> Fmi2Status;
/// `fmi2GetStringTYPE`
pub type Fmi2GetString =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *mut Fmi2String) -> Fmi2Status;
/// `fmi2SetStringTYPE`
pub type Fmi2SetString =
    unsafe extern "C" fn(Fmi2Component, *const u32, usize, *const Fmi2String) -> Fmi2Status;
/// `fmi2GetFMUstateTYPE`, `fmi2FreeFMUstateTYPE`
pub type Fmi2GetFmuState = unsafe extern "C" fn(Fmi2Component, *mut Fmi2FmuState) -> Fmi2Status;
/// `fmi2SetFMUstateTYPE`
pub type Fmi2SetFmuState = unsafe extern "C" fn(Fmi2Component, Fmi2FmuState) -> Fmi2Status;
/// `fmi2SerializedFMUstateSizeTYPE`
pub type Fmi2SerializedFmuStateSize =
    unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut usize) -> Fmi2Status;
/// `fmi2SerializeFMUstateTYPE`
pub type Fmi2SerializeFmuState =
    unsafe extern "C" fn(Fmi2Component, Fmi2FmuState, *mut Fmi2Byte, usize) -> Fmi2Status;
/// `fmi2DeSerializeFMUstateTYPE`
pub type Fmi2DeSerializeFmuState =
    unsafe extern "C" fn(Fmi2Component, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> Fmi2Status;
/// `fmi2SetRealInputDerivativesTYPE`
pub type Fmi2SetRealInputDerivatives = unsafe extern "C" fn(
    Fmi2Component,
    *const u32,
    usize,
    *const Fmi2Integer,
    *const Fmi2Real,
) -> Fmi2Status;
/// `fmi2GetRealOutputDerivativesTYPE`
pub type Fmi2GetRealOutputDerivatives = unsafe extern "C" fn(
    Fmi2Component,
    *const u32,
    usize,
    *const Fmi2Integer,
    *mut Fmi2Real,
) -> Fmi2Status;
/// `fmi2DoStepTYPE`
pub type Fmi2DoStep =
    unsafe extern "C" fn(Fmi2Component, Fmi2Real, Fmi2Real, Fmi2Boolean) -> Fmi2Status;
/// `fmi2GetStatusTYPE`
pub type Fmi2GetStatus =
    unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Status) -> Fmi2Status;
/// `fmi2GetRealStatusTYPE`
pub type Fmi2GetRealStatus =
    unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Real) -> Fmi2Status;
/// `fmi2GetIntegerStatusTYPE`, `fmi2GetBooleanStatusTYPE`
pub type Fmi2GetIntegerStatus =
    unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2Integer) -> Fmi2Status;
/// `fmi2GetStringStatusTYPE`
pub type Fmi2GetStringStatus =
    unsafe extern "C" fn(Fmi2Component, Fmi2StatusKind, *mut Fmi2String) -> Fmi2Status;

// ---------------------------------------------------------------------------------------
// FMI 3.0
// ---------------------------------------------------------------------------------------

/// `fmi3Instance`
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`
pub type Fmi3FmuState = *mut c_void;
/// `fmi3ValueReference`
pub type Fmi3ValueReference = u32;
/// `fmi3String`
pub type Fmi3String = *const c_char;
/// `fmi3Byte`
pub type Fmi3Byte = u8;
/// `fmi3Status`: 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal.
pub type Fmi3Status = c_int;

/// `fmi3LogMessageCallback`
pub type Fmi3LogMessageCallback =
    unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String);
/// `fmi3IntermediateUpdateCallback`
pub type Fmi3IntermediateUpdateCallback =
    unsafe extern "C" fn(Fmi3InstanceEnvironment, f64, bool, bool, bool, bool, *mut bool, *mut f64);

/// `fmi3GetVersionTYPE`
pub type Fmi3GetVersion = unsafe extern "C" fn() -> Fmi3String;
/// `fmi3SetDebugLoggingTYPE`
pub type Fmi3SetDebugLogging =
    unsafe extern "C" fn(Fmi3Instance, bool, usize, *const Fmi3String) -> Fmi3Status;
/// `fmi3InstantiateModelExchangeTYPE`
pub type Fmi3InstantiateModelExchange = unsafe extern "C" fn(
    Fmi3String,
    Fmi3String,
    Fmi3String,
    bool,
    bool,
    Fmi3InstanceEnvironment,
    Option<Fmi3LogMessageCallback>,
) -> Fmi3Instance;
/// `fmi3InstantiateCoSimulationTYPE`
pub type Fmi3InstantiateCoSimulation = unsafe extern "C" fn(
    Fmi3String, // instanceName
    Fmi3String, // instantiationToken
    Fmi3String, // resourcePath
    bool,       // visible
    bool,       // loggingOn
    bool,       // eventModeUsed
    bool,       // earlyReturnAllowed
    *const u32, // requiredIntermediateVariables
    usize,      // nRequiredIntermediateVariables
    Fmi3InstanceEnvironment,
    Option<Fmi3LogMessageCallback>,
    Option<Fmi3IntermediateUpdateCallback>,
) -> Fmi3Instance;
/// `fmi3FreeInstanceTYPE`
pub type Fmi3FreeInstance = unsafe extern "C" fn(Fmi3Instance);
/// `fmi3EnterInitializationModeTYPE`
pub type Fmi3EnterInitializationMode =
    unsafe extern "C" fn(Fmi3Instance, bool, f64, f64, bool, f64) -> Fmi3Status;
/// `fmi3ExitInitializationModeTYPE`, `fmi3TerminateTYPE`, `fmi3ResetTYPE`, ...
pub type Fmi3InstanceCall = unsafe extern "C" fn(Fmi3Instance) -> Fmi3Status;
/// `fmi3Get<T>TYPE` (Float64, Int32, ..., Boolean, String)
pub type Fmi3Get<T> =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *mut T, usize) -> Fmi3Status;
/// `fmi3Set<T>TYPE`
pub type Fmi3Set<T> =
    unsafe extern "C" fn(Fmi3Instance, *const u32, usize, *const T, usize) -> Fmi3Status;
/// `fmi3GetFMUStateTYPE`, `fmi3FreeFMUStateTYPE`
pub type Fmi3GetFmuState = unsafe extern "C" fn(Fmi3Instance, *mut Fmi3FmuState) -> Fmi3Status;
/// `fmi3SetFMUStateTYPE`
pub type Fmi3SetFmuState = unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState) -> Fmi3Status;
/// `fmi3SerializedFMUStateSizeTYPE`
pub type Fmi3SerializedFmuStateSize =
    unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut usize) -> Fmi3Status;
/// `fmi3SerializeFMUStateTYPE`
pub type Fmi3SerializeFmuState =
    unsafe extern "C" fn(Fmi3Instance, Fmi3FmuState, *mut Fmi3Byte, usize) -> Fmi3Status;
/// `fmi3DeserializeFMUStateTYPE`
pub type Fmi3DeserializeFmuState =
    unsafe extern "C" fn(Fmi3Instance, *const Fmi3Byte, usize, *mut Fmi3FmuState) -> Fmi3Status;
/// `fmi3GetOutputDerivativesTYPE`
pub type Fmi3GetOutputDerivatives = unsafe extern "C" fn(
    Fmi3Instance,
    *const u32,
    usize,
    *const i32,
    *mut f64,
    usize,
) -> Fmi3Status;
/// `fmi3DoStepTYPE`
pub type Fmi3DoStep = unsafe extern "C" fn(
    Fmi3Instance,
    f64,       // currentCommunicationPoint
    f64,       // communicationStepSize
    bool,      // noSetFMUStatePriorToCurrentPoint
    *mut bool, // eventHandlingNeeded
    *mut bool, // terminateSimulation
    *mut bool, // earlyReturn
    *mut f64,  // lastSuccessfulTime
) -> Fmi3Status;
