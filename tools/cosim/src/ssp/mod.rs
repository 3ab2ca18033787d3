//! SSP 1.0 (System Structure and Parameterization, Modelica Association): systems of
//! connected FMUs as `.ssp` packages (a zip with `SystemStructure.ssd`, the FMUs and the
//! parameter sets under `resources/`) or as a bare `.ssd` beside its FMUs.
//!
//! [`export`] writes a system file's system as SSP; [`import`] reads SSP back into a
//! [`System`](crate::system::System), so `cosim run` runs either. What SSP 1.0 cannot say
//! (the coupling scheme, the communication step, connection `rate`s, CSV input tables,
//! the recorded variables) travels in an `ssc:Annotation` of type [`ANNOTATION_TYPE`]:
//! other masters ignore it and see plain connections (docs/ssp.md).

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::import::{Causality, ModelDescription, VarType};

pub mod export;
pub mod import;
pub mod xml;

pub use export::export;
pub use import::{read, SspSystem};

/// SSP 1.0 namespaces.
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// SSP 1.0 common namespace.
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// SSP 1.0 parameter values namespace.
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// The namespace of cosim's annotation content.
pub const NS_COSIM: &str = "https://hillmuscle.github.io/ssp/cosim/1.0";
/// `ssc:Annotation type` of cosim's settings.
pub const ANNOTATION_TYPE: &str = "com.hillmuscle.cosim";

/// The experiments shipped as SSP packages, `target/ssp/NAME.ssp` from
/// `scenarios/NAME.toml` (the package tool writes them; docs/ssp.md).
pub const EXPERIMENTS: [&str; 6] = [
    "biceps-curl",
    "isotonic",
    "isometric",
    "curl-dynamic",
    "sinusoid",
    "twitch-elastic-rigid",
];
/// The MIME type of an FMU component.
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// A unit of an FMU's UnitDefinitions: SI exponents (kg, m, s, A, K, mol, cd, rad) and
/// the affine map to SI, `si = factor * value + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Unit name.
    pub name: String,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub base: [i32; 8],
    /// Factor to SI.
    pub factor: f64,
    /// Offset to SI.
    pub offset: f64,
}

/// The base-unit attribute names, in [`Unit::base`] order.
pub const BASE_UNITS: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

impl Unit {
    /// From an `ssc:Unit` / FMI `Unit` element (its `BaseUnit` child).
    pub fn from_element(e: &xml::Element, origin: &str) -> Result<Unit> {
        let name = e.attr("name").unwrap_or_default().to_string();
        let mut u = Unit {
            name,
            base: [0; 8],
            factor: 1.0,
            offset: 0.0,
        };
        let Some(b) = e.children.iter().find(|c| c.name == "BaseUnit") else {
            return Ok(u);
        };
        let bad = |k: &str, v: &str| {
            Error::Config(format!(
                "{origin} line {}: Unit \"{}\": BaseUnit {k}=\"{v}\" is not a number",
                b.line, u.name
            ))
        };
        for (i, k) in BASE_UNITS.iter().enumerate() {
            if let Some(v) = b.attr(k) {
                u.base[i] = v.trim().parse().map_err(|_| bad(k, v))?;
            }
        }
        if let Some(v) = b.attr("factor") {
            u.factor = v.trim().parse().map_err(|_| bad("factor", v))?;
        }
        if let Some(v) = b.attr("offset") {
            u.offset = v.trim().parse().map_err(|_| bad("offset", v))?;
        }
        Ok(u)
    }
}

/// What cosim needs of an FMU without loading it: its model description and units.
#[derive(Debug, Clone)]
pub struct FmuInfo {
    /// The model description.
    pub md: ModelDescription,
    /// UnitDefinitions.
    pub units: Vec<Unit>,
}

/// Reads modelDescription.xml from the .fmu at `path` (no extraction, no library load).
pub fn fmu_info(path: &Path) -> Result<FmuInfo> {
    let zerr = |m: String| Error::Zip {
        fmu: path.to_path_buf(),
        message: m,
    };
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut z = zip::ZipArchive::new(file).map_err(|e| zerr(e.to_string()))?;
    let mut text = String::new();
    z.by_name("modelDescription.xml")
        .map_err(|e| zerr(format!("modelDescription.xml: {e}")))?
        .read_to_string(&mut text)
        .map_err(|e| Error::io(path, e))?;
    let md = crate::import::md::parse(&text).map_err(|message| Error::ModelDescription {
        fmu: path.to_path_buf(),
        message,
    })?;
    let origin = format!("{}: modelDescription.xml", path.display());
    let root = xml::parse(&text, &origin)?;
    let mut units = Vec::new();
    for defs in root.children.iter().filter(|c| c.name == "UnitDefinitions") {
        for u in defs.children.iter().filter(|c| c.name == "Unit") {
            units.push(Unit::from_element(u, &origin)?);
        }
    }
    Ok(FmuInfo { md, units })
}

/// The SSP type element (`ssc:Real`, `ssc:Integer`, ...) that carries an FMI type.
/// FMI enumerations travel as `Integer` (their value): an `ssc:Enumeration` would need
/// the item names in the SSD, and the masters we test set enumerations as integers.
pub fn ssp_type(t: VarType) -> Option<&'static str> {
    Some(match t {
        VarType::Float64 | VarType::Float32 => "Real",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
        VarType::Binary | VarType::Clock => return None,
        _ => "Integer",
    })
}

/// The SSP connector kind of an FMI causality (`None`: not exposed as a connector).
pub fn connector_kind(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Input => Some("input"),
        Causality::Output => Some("output"),
        Causality::Parameter => Some("parameter"),
        Causality::CalculatedParameter => Some("calculatedParameter"),
        _ => None,
    }
}
