//! The FMU importer of the workspace: the FMI 2.0 / 3.0 C types ([`types`], std only),
//! the FMI 2 logger shim and the FMI 3 logger ([`logger`]), and with the default `load`
//! feature: unzip, parse modelDescription.xml ([`md`]), dlopen, and a uniform [`Slave`]
//! interface over FMI 2.0 and FMI 3.0 Co-Simulation instances.
//!
//! Every `unsafe` block of the import side is in this crate.
//!
//! ```no_run
//! use fmi_import::Fmu;
//! let fmu = Fmu::load("target/fmu/fmi2/HillMuscle.fmu")?;
//! let mut inst = fmu.instantiate("muscle", false)?;
//! inst.set_start("activation", "1")?;
//! inst.enter_initialization_mode(None, 0.0, Some(0.3))?;
//! inst.exit_initialization_mode()?;
//! inst.do_step(0.0, 1e-3, true)?;
//! let ft = inst.get("tendonForce")?;
//! # Ok::<(), fmi_import::Error>(())
//! ```

pub mod error;
pub mod types;

#[cfg(feature = "logger")]
pub mod logger;

/// The `Slave` methods of the saved FMU state, the same for both versions' instances:
/// `$c` the instance field, the get/set function names as the version spells them
/// (the instance's `missing` names an absent one, `check` the status).
#[cfg(feature = "load")]
macro_rules! saved_state_calls {
    ($c:ident, $get:literal, $set:literal) => {
        fn can_save_state(&self) -> bool {
            self.api.f.get_fmu_state.is_some() && self.api.f.set_fmu_state.is_some()
        }

        fn save_state(&mut self) -> Result<()> {
            let f = self.api.f.get_fmu_state.ok_or_else(|| self.missing($get))?;
            // SAFETY: null or a state previously returned by this instance (updated in place).
            let s = unsafe { f(self.$c, &mut self.saved_state) };
            self.check($get, s)
        }

        fn restore_state(&mut self) -> Result<()> {
            let f = self.api.f.set_fmu_state.ok_or_else(|| self.missing($set))?;
            if self.saved_state.is_null() {
                return Err(Error::Config(format!(
                    "instance '{}': no saved FMU state to restore",
                    self.name
                )));
            }
            // SAFETY: a state returned by this instance.
            let s = unsafe { f(self.$c, self.saved_state) };
            self.check($set, s)
        }
    };
}

/// `Drop` of an instance (`$c` its field): its saved FMU state, then the instance.
#[cfg(feature = "load")]
macro_rules! free_on_drop {
    ($slave:ty, $c:ident) => {
        impl Drop for $slave {
            fn drop(&mut self) {
                // SAFETY: the instance and its saved state are valid and freed exactly once.
                unsafe {
                    if !self.saved_state.is_null() {
                        if let Some(f) = self.api.f.free_fmu_state {
                            let _ = f(self.$c, &mut self.saved_state);
                        }
                    }
                    (self.api.f.free_instance)(self.$c);
                }
            }
        }
    };
}

#[cfg(feature = "load")]
pub mod fmi2;
#[cfg(feature = "load")]
pub mod fmi3;
#[cfg(feature = "load")]
pub mod md;
#[cfg(feature = "load")]
pub mod packaged;

pub use error::{Error, Result, Status};
#[cfg(feature = "load")]
pub use load::*;

#[cfg(feature = "load")]
mod load {
    use std::ffi::c_int;
    use std::path::{Path, PathBuf};
    use std::sync::Arc;

    use libloading::Library;

    use crate::error::{Error, Result, Status};
    use crate::logger::LogContext;
    pub use crate::md::{
        Alias, Causality, FmiVersion, ModelDescription, VarType, Variability, Variable,
    };
    use crate::{fmi2, fmi3, md};

    /// What a communication step returned, beyond OK.
    #[derive(Debug, Clone, Copy, PartialEq, Default)]
    pub struct StepResult {
        /// The FMU returned Discard: the step was not (fully) taken.
        pub discarded: bool,
        /// FMI 3: the FMU asks to terminate the simulation.
        pub terminate: bool,
        /// FMI 3: the time reached when the step returned early or was discarded.
        pub last_successful_time: Option<f64>,
    }

    /// The calls a Co-Simulation master makes on an FMU instance, the same for FMI 2 and 3.
    ///
    /// Every failing call returns [`Error::Call`] with the instance name, the C function and
    /// the status. Values are exchanged as `f64` for every numeric type (integers, booleans
    /// and enumerations are converted; booleans are 0/1).
    pub trait Slave {
        /// The instance name given at instantiation.
        fn instance_name(&self) -> &str;
        /// The FMI version of the loaded FMU.
        fn fmi_version(&self) -> FmiVersion;
        /// FMI 2: fmi2SetupExperiment + fmi2EnterInitializationMode; FMI 3:
        /// fmi3EnterInitializationMode.
        fn enter_initialization_mode(
            &mut self,
            tolerance: Option<f64>,
            start_time: f64,
            stop_time: Option<f64>,
        ) -> Result<()>;
        /// Leaves initialization mode (FMI 3 without event mode: straight into step mode).
        fn exit_initialization_mode(&mut self) -> Result<()>;
        /// fmi2GetReal / fmi3GetFloat64.
        fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> Result<()>;
        /// fmi2SetReal / fmi3SetFloat64.
        fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<()>;
        /// Gets variables of one numeric type, converted to f64.
        fn get_numeric(&mut self, t: VarType, vr: &[u32], values: &mut [f64]) -> Result<()>;
        /// Sets variables of one numeric type from f64 (integers are rounded).
        fn set_numeric(&mut self, t: VarType, vr: &[u32], values: &[f64]) -> Result<()>;
        /// Integer (FMI 2) / Int32 (FMI 3) and FMI 2 enumerations.
        fn get_integer(&mut self, vr: &[u32]) -> Result<Vec<i32>> {
            let mut v = vec![0.0; vr.len()];
            let t = match self.fmi_version() {
                FmiVersion::Fmi2 => VarType::Int32,
                FmiVersion::Fmi3 => VarType::Int32,
            };
            self.get_numeric(t, vr, &mut v)?;
            Ok(v.into_iter().map(|x| x as i32).collect())
        }
        /// Integer (FMI 2) / Int32 (FMI 3).
        fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<()> {
            let v: Vec<f64> = values.iter().map(|x| f64::from(*x)).collect();
            self.set_numeric(VarType::Int32, vr, &v)
        }
        /// Enumeration values (FMI 2: as Integer; FMI 3: as Int64).
        fn set_enumeration(&mut self, vr: &[u32], values: &[i64]) -> Result<()> {
            let v: Vec<f64> = values.iter().map(|x| *x as f64).collect();
            self.set_numeric(VarType::Enumeration, vr, &v)
        }
        /// Booleans.
        fn get_boolean(&mut self, vr: &[u32]) -> Result<Vec<bool>> {
            let mut v = vec![0.0; vr.len()];
            self.get_numeric(VarType::Boolean, vr, &mut v)?;
            Ok(v.into_iter().map(|x| x != 0.0).collect())
        }
        /// Booleans.
        fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<()> {
            let v: Vec<f64> = values.iter().map(|x| f64::from(u8::from(*x))).collect();
            self.set_numeric(VarType::Boolean, vr, &v)
        }
        /// Strings.
        fn set_string(&mut self, vr: &[u32], values: &[&str]) -> Result<()>;
        /// Strings.
        fn get_string(&mut self, vr: &[u32]) -> Result<Vec<String>>;
        /// One communication step from `t` of length `h`. Discard is not an error: it is
        /// reported in [`StepResult::discarded`]; Error, Fatal and Pending are.
        fn do_step(&mut self, t: f64, h: f64, no_set_state_prior: bool) -> Result<StepResult>;
        /// Whether the get/set FMU state functions are available.
        fn can_save_state(&self) -> bool;
        /// Saves the FMU state into the instance's one slot (overwriting the previous one).
        fn save_state(&mut self) -> Result<()>;
        /// Restores the state last saved by [`Slave::save_state`].
        fn restore_state(&mut self) -> Result<()>;
        /// FMI 2 fmi2SetRealInputDerivatives (an error for FMI 3).
        fn set_input_derivatives(&mut self, vr: &[u32], order: i32, values: &[f64]) -> Result<()>;
        /// fmi2Terminate / fmi3Terminate. The instance is freed on drop.
        fn terminate(&mut self) -> Result<()>;
    }

    pub(crate) fn check(instance: &str, function: &'static str, status: c_int) -> Result<()> {
        let status = Status::from_raw(status);
        if status.is_success() {
            Ok(())
        } else {
            Err(Error::Call {
                instance: instance.to_string(),
                function,
                status,
            })
        }
    }

    /// A C string for an FMI call; `what` names the argument in the error.
    pub(crate) fn c_string(s: &str, what: &str) -> Result<std::ffi::CString> {
        std::ffi::CString::new(s).map_err(|_| Error::Config(format!("{what} contains a NUL byte")))
    }

    /// C strings of `values` for an FMI string-array argument: the strings (to keep alive
    /// through the call) and the array of pointers to them; a NUL byte is refused with
    /// "`what` with a NUL byte".
    pub(crate) fn c_strings(
        values: &[&str],
        what: &str,
    ) -> Result<(Vec<std::ffi::CString>, Vec<*const std::ffi::c_char>)> {
        let owned = values
            .iter()
            .map(|s| {
                std::ffi::CString::new(*s)
                    .map_err(|_| Error::Config(format!("{what} with a NUL byte")))
            })
            .collect::<Result<Vec<_>>>()?;
        // The pointers stay valid when `owned` moves: they point into its strings' heap.
        let ptrs = owned.iter().map(|s| s.as_ptr()).collect();
        Ok((owned, ptrs))
    }

    pub(crate) fn same_len(instance: &str, a: usize, b: usize) -> Result<()> {
        if a == b {
            Ok(())
        } else {
            Err(Error::Config(format!(
                "instance '{instance}': {a} value references but {b} values"
            )))
        }
    }

    /// # Safety
    /// `T` must be the function pointer type of the C function `name`.
    pub(crate) unsafe fn sym<T: Copy>(lib: &Library, fmu: &str, name: &str) -> Result<T> {
        sym_opt(lib, name).ok_or_else(|| Error::MissingSymbol {
            fmu: fmu.to_string(),
            function: name.to_string(),
        })
    }

    /// # Safety
    /// `T` must be the function pointer type of the C function `name`.
    pub(crate) unsafe fn sym_opt<T: Copy>(lib: &Library, name: &str) -> Option<T> {
        lib.get::<T>(name.as_bytes()).ok().map(|s| *s)
    }

    /// The function table of a loaded FMU, by FMI version.
    pub enum Api {
        /// FMI 2.0
        Fmi2(Arc<fmi2::Api>),
        /// FMI 3.0
        Fmi3(Arc<fmi3::Api>),
    }

    /// A loaded FMU: unpacked into a temporary directory (removed when the last instance and
    /// the `Fmu` are dropped), model description parsed, shared library opened and its
    /// functions resolved.
    pub struct Fmu {
        path: PathBuf,
        dir: Arc<tempfile::TempDir>,
        md: Arc<ModelDescription>,
        lib: Arc<Library>,
        api: Api,
    }

    /// The platform directory inside `binaries/` for this machine.
    pub fn platform_dir(version: FmiVersion) -> &'static str {
        match version {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }

    fn percent_encode_path(p: &Path) -> String {
        let mut out = String::new();
        for b in p.to_string_lossy().bytes() {
            if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
                out.push(b as char);
            } else {
                out.push_str(&format!("%{b:02X}"));
            }
        }
        out
    }

    impl Fmu {
        /// Unpacks and loads an .fmu file.
        pub fn load(path: impl AsRef<Path>) -> Result<Fmu> {
            let path = path.as_ref().to_path_buf();
            let file = std::fs::File::open(&path).map_err(|e| Error::io(&path, e))?;
            let mut archive = zip::ZipArchive::new(file).map_err(|e| Error::Zip {
                fmu: path.clone(),
                message: e.to_string(),
            })?;
            let dir = tempfile::Builder::new()
                .prefix("cosim-fmu-")
                .tempdir()
                .map_err(|e| Error::io(std::env::temp_dir(), e))?;
            archive.extract(dir.path()).map_err(|e| Error::Zip {
                fmu: path.clone(),
                message: format!("cannot extract: {e}"),
            })?;
            let md_path = dir.path().join("modelDescription.xml");
            let xml = std::fs::read(&md_path).map_err(|_| Error::ModelDescription {
                fmu: path.clone(),
                message: "the archive has no modelDescription.xml".into(),
            })?;
            let xml = String::from_utf8(xml).map_err(|_| Error::ModelDescription {
                fmu: path.clone(),
                message: "not UTF-8".into(),
            })?;
            let md = md::parse(&xml).map_err(|message| Error::ModelDescription {
                fmu: path.clone(),
                message,
            })?;
            let id = md.co_simulation.model_identifier.clone();
            let lib_path = dir
                .path()
                .join("binaries")
                .join(platform_dir(md.fmi_version))
                .join(format!("{id}.so"));
            if !lib_path.is_file() {
                let present: Vec<String> = std::fs::read_dir(dir.path().join("binaries"))
                    .map(|rd| {
                        rd.filter_map(|e| e.ok())
                            .map(|e| e.file_name().to_string_lossy().into_owned())
                            .collect()
                    })
                    .unwrap_or_default();
                return Err(Error::Binary {
                    fmu: id,
                    path: lib_path
                        .strip_prefix(dir.path())
                        .unwrap_or(&lib_path)
                        .to_path_buf(),
                    message: format!(
                        "no such file in the FMU (binaries present for: {})",
                        if present.is_empty() {
                            "none".to_string()
                        } else {
                            present.join(", ")
                        }
                    ),
                });
            }
            // SAFETY: loading an FMU runs its initialisers; that is what importing an FMU means.
            let lib = unsafe { Library::new(&lib_path) }.map_err(|e| Error::Binary {
                fmu: id.clone(),
                path: lib_path.clone(),
                message: e.to_string(),
            })?;
            let lib = Arc::new(lib);
            let with_state = md.co_simulation.can_get_and_set_state;
            let api = match md.fmi_version {
                FmiVersion::Fmi2 => {
                    Api::Fmi2(Arc::new(fmi2::Api::load(lib.clone(), &id, with_state)?))
                }
                FmiVersion::Fmi3 => {
                    Api::Fmi3(Arc::new(fmi3::Api::load(lib.clone(), &id, with_state)?))
                }
            };
            Ok(Fmu {
                path,
                dir: Arc::new(dir),
                md: Arc::new(md),
                lib,
                api,
            })
        }

        /// The parsed model description.
        pub fn model_description(&self) -> &ModelDescription {
            &self.md
        }

        /// The .fmu file this was loaded from.
        pub fn path(&self) -> &Path {
            &self.path
        }

        /// The directory the FMU was unpacked into.
        pub fn unpacked_dir(&self) -> &Path {
            self.dir.path()
        }

        /// The function table.
        pub fn api(&self) -> &Api {
            &self.api
        }

        /// The FMI 2 functions (`None` for an FMI 3 FMU).
        pub fn fmi2(&self) -> Option<&fmi2::Functions> {
            match &self.api {
                Api::Fmi2(a) => Some(&a.f),
                Api::Fmi3(_) => None,
            }
        }

        /// The FMI 3 functions (`None` for an FMI 2 FMU).
        pub fn fmi3(&self) -> Option<&fmi3::Functions> {
            match &self.api {
                Api::Fmi3(a) => Some(&a.f),
                Api::Fmi2(_) => None,
            }
        }

        /// Whether the shared library exports the symbol `name`.
        pub fn has_symbol(&self, name: &str) -> bool {
            // SAFETY: only whether the symbol exists is looked at; it is never called or
            // read through this type.
            unsafe {
                self.lib
                    .get::<*const std::ffi::c_void>(name.as_bytes())
                    .is_ok()
            }
        }

        /// The `file://` URI of the FMU's resources folder (FMI 2 fmuResourceLocation).
        pub fn resource_uri(&self) -> String {
            format!(
                "file://{}/",
                percent_encode_path(&self.dir.path().join("resources"))
            )
        }

        /// The path of the FMU's resources folder, with a trailing '/' (FMI 3 resourcePath).
        pub fn resource_path(&self) -> String {
            format!("{}/", self.dir.path().join("resources").display())
        }

        /// The error of an instantiation for FMI `version` of an FMU of the other one.
        fn not_fmi(&self, version: u8) -> Error {
            Error::Config(format!("{}: not an FMI {version} FMU", self.path.display()))
        }

        /// fmi2Instantiate with every argument given (an error for an FMI 3 FMU).
        pub fn instantiate_fmi2(&self, args: fmi2::Instantiate<'_>) -> Result<fmi2::Fmi2Slave> {
            match &self.api {
                Api::Fmi2(api) => {
                    fmi2::Fmi2Slave::instantiate(api.clone(), Some(self.dir.clone()), args)
                }
                Api::Fmi3(_) => Err(self.not_fmi(2)),
            }
        }

        /// fmi3InstantiateCoSimulation with every argument given (an error for FMI 2).
        pub fn instantiate_fmi3(&self, args: fmi3::Instantiate<'_>) -> Result<fmi3::Fmi3Slave> {
            match &self.api {
                Api::Fmi3(api) => {
                    fmi3::Fmi3Slave::instantiate(api.clone(), Some(self.dir.clone()), args)
                }
                Api::Fmi2(_) => Err(self.not_fmi(3)),
            }
        }

        /// Creates a Co-Simulation instance. `logging`: FMU debug logging on (messages with
        /// status OK are shown too); warnings and errors are always forwarded to stderr.
        pub fn instantiate(&self, name: &str, logging: bool) -> Result<Instance> {
            let log = LogContext::Stderr {
                instance: name.to_string(),
                verbose: logging,
            };
            self.instantiate_with_log(name, logging, log)
        }

        /// Like [`Fmu::instantiate`], the messages going to `log`.
        pub fn instantiate_with_log(
            &self,
            name: &str,
            logging: bool,
            log: LogContext,
        ) -> Result<Instance> {
            let slave: Box<dyn Slave> = match &self.api {
                Api::Fmi2(_) => {
                    let uri = self.resource_uri();
                    Box::new(self.instantiate_fmi2(fmi2::Instantiate {
                        name,
                        fmu_type: crate::types::FMI2_CO_SIMULATION,
                        guid: &self.md.guid,
                        resource_location: Some(&uri),
                        logging_on: logging,
                        log,
                    })?)
                }
                Api::Fmi3(_) => {
                    let p = self.resource_path();
                    Box::new(self.instantiate_fmi3(fmi3::Instantiate {
                        name,
                        token: &self.md.guid,
                        resource_path: Some(&p),
                        logging_on: logging,
                        event_mode_used: false,
                        log,
                    })?)
                }
            };
            Ok(Instance {
                slave,
                md: self.md.clone(),
            })
        }
    }

    /// An FMU instance together with its model description: variables by name.
    pub struct Instance {
        slave: Box<dyn Slave>,
        md: Arc<ModelDescription>,
    }

    impl std::ops::Deref for Instance {
        type Target = dyn Slave;
        fn deref(&self) -> &Self::Target {
            &*self.slave
        }
    }

    impl std::ops::DerefMut for Instance {
        fn deref_mut(&mut self) -> &mut Self::Target {
            &mut *self.slave
        }
    }

    impl Instance {
        /// The model description.
        pub fn model_description(&self) -> &ModelDescription {
            &self.md
        }

        /// Looks a scalar variable up by name.
        pub fn variable(&self, name: &str) -> Result<&Variable> {
            let v = self.md.variable(name).ok_or_else(|| Error::Variable {
                instance: self.slave.instance_name().to_string(),
                variable: name.to_string(),
                message: format!(
                    "no such variable in FMU {}",
                    self.md.co_simulation.model_identifier
                ),
            })?;
            if v.is_array {
                return Err(Error::Variable {
                    instance: self.slave.instance_name().to_string(),
                    variable: name.to_string(),
                    message: "array variables are not supported".into(),
                });
            }
            Ok(v)
        }

        /// Reads a numeric variable by name as f64.
        pub fn get(&mut self, name: &str) -> Result<f64> {
            let v = self.variable(name)?.clone();
            self.get_var(&v)
        }

        /// Reads a numeric variable as f64.
        pub fn get_var(&mut self, v: &Variable) -> Result<f64> {
            if !v.var_type.is_numeric() {
                return Err(self.not_numeric(v));
            }
            let mut out = [0.0];
            self.slave
                .get_numeric(v.var_type, &[v.value_reference], &mut out)?;
            Ok(out[0])
        }

        /// Writes a numeric variable by name from f64.
        pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
            let v = self.variable(name)?.clone();
            self.set_var(&v, value)
        }

        /// Writes a numeric variable from f64.
        pub fn set_var(&mut self, v: &Variable, value: f64) -> Result<()> {
            if !v.var_type.is_numeric() {
                return Err(self.not_numeric(v));
            }
            self.slave
                .set_numeric(v.var_type, &[v.value_reference], &[value])
        }

        fn not_numeric(&self, v: &Variable) -> Error {
            Error::Variable {
                instance: self.slave.instance_name().to_string(),
                variable: v.name.clone(),
                message: format!("type {:?} cannot be used as a number", v.var_type),
            }
        }

        /// Sets a start value or parameter from its text, parsed according to the variable's
        /// type: numbers for Float/Int/Enumeration (enumeration by its integer value),
        /// `true`/`false`/`1`/`0` for Boolean, the text itself for String.
        pub fn set_start(&mut self, name: &str, text: &str) -> Result<()> {
            let v = self.variable(name)?.clone();
            let bad = |what: &str| Error::Variable {
                instance: self.slave.instance_name().to_string(),
                variable: name.to_string(),
                message: format!("\"{text}\" is not {what}"),
            };
            if v.causality == Causality::Independent || v.variability == Variability::Constant {
                return Err(Error::Variable {
                    instance: self.slave.instance_name().to_string(),
                    variable: name.to_string(),
                    message: "a constant or the independent variable cannot be set".into(),
                });
            }
            match v.var_type {
                VarType::String => self.slave.set_string(&[v.value_reference], &[text]),
                VarType::Boolean => {
                    let b = match text.trim() {
                        "true" | "1" => true,
                        "false" | "0" => false,
                        _ => return Err(bad("a boolean (true, false, 1, 0)")),
                    };
                    self.slave.set_boolean(&[v.value_reference], &[b])
                }
                t if t.is_real() => {
                    let x: f64 = text.trim().parse().map_err(|_| bad("a number"))?;
                    self.set_var(&v, x)
                }
                VarType::Binary | VarType::Clock => Err(bad("settable (Binary/Clock unsupported)")),
                _ => {
                    let x: f64 = text.trim().parse().map_err(|_| bad("an integer"))?;
                    if x.fract() != 0.0 {
                        return Err(bad("an integer"));
                    }
                    self.set_var(&v, x)
                }
            }
        }
    }
}
