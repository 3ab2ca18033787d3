//! The size of a serialized FMU state, through the FMI 2 C functions of the HillMuscle
//! rlib linked into this binary (the harness importer has no serialisation call).

use std::ffi::{c_char, c_int, c_void, CString};

use fmu_export::Binding;

type Logger = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// `fmi2CallbackFunctions`; the logger is declared with its fixed parameters only (the
/// FMU's messages are not read here; see docs/harness.md on the variadic ABI).
#[repr(C)]
struct Callbacks {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
) {
}

extern "C" {
    fn fmi2Instantiate(
        name: *const c_char,
        ty: c_int,
        guid: *const c_char,
        res: *const c_char,
        f: *const Callbacks,
        vis: c_int,
        log: c_int,
    ) -> *mut c_void;
    fn fmi2FreeInstance(c: *mut c_void);
    fn fmi2SetupExperiment(
        c: *mut c_void,
        td: c_int,
        tol: f64,
        t0: f64,
        sd: c_int,
        t1: f64,
    ) -> c_int;
    fn fmi2EnterInitializationMode(c: *mut c_void) -> c_int;
    fn fmi2ExitInitializationMode(c: *mut c_void) -> c_int;
    fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, np: c_int) -> c_int;
    fn fmi2GetFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> c_int;
    fn fmi2SerializedFMUstateSize(c: *mut c_void, s: *mut c_void, size: *mut usize) -> c_int;
}

/// Bytes of `fmi2SerializeFMUstate` for an initialised instance after one step.
pub fn serialized_state_size() -> usize {
    let callbacks = Callbacks {
        logger: Some(quiet),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let guid = CString::new(<HillMuscle::HillMuscle as Binding>::info().instantiation_token).unwrap();
    // SAFETY: valid strings and callbacks that outlive the instance; the component is
    // used only while alive and freed once.
    unsafe {
        let c = fmi2Instantiate(
            c"size".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "fmi2Instantiate");
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        assert_eq!(fmi2DoStep(c, 0.0, 1e-3, 1), 0);
        let mut s: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), 0);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), 0);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), 0);
        fmi2FreeInstance(c);
        size
    }
}
