//! Reading SSP 1.0: a `.ssp` package (extracted to a temporary directory) or a bare
//! `.ssd` beside its FMUs, into a [`System`] that `cosim run` runs like a system file.
//!
//! Everything is checked before any FMU is loaded: every component's FMU exists, every
//! connector names a variable of its FMU with the same type and unit, every connection
//! joins declared connectors of one type and convertible units (the conversion the units
//! declare is applied), every parameter names a variable of its component's FMU. Errors
//! name the file, the line, the element and the reason. Not supported (an error, never
//! ignored): nested systems, signal dictionaries, parameter mappings, non-linear
//! transformations, enumeration parameters given by item name.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::xml::{self, Element};
use super::{fmu_info, ssp_type, FmuInfo, Unit};
use super::{ANNOTATION_TYPE, FMU_TYPE, NS_COSIM, NS_SSC, NS_SSD, NS_SSV};
use crate::error::{Error, Result};
use crate::import::{Causality, VarType};
use crate::master::Connection;
use crate::system::VariableStepEntry;
use crate::system::{FmuEntry, InputEntry, OutputEntry, RejectionEntry, System, SystemFile};

/// A system read from SSP. The extracted package lives as long as this value.
#[derive(Debug)]
pub struct SspSystem {
    /// The system (FMU paths point into the package or next to the .ssd).
    pub system: System,
    /// The SSD's `name`.
    pub name: String,
    _dir: Option<tempfile::TempDir>,
}

/// A declared connector.
#[derive(Debug, Clone)]
struct Connector {
    kind: String,
    /// SSP type element name (`Real`, `Integer`, ...), if declared.
    ty: Option<String>,
    unit: Option<String>,
}

/// A component with its FMU and connectors.
struct Comp {
    name: String,
    path: PathBuf,
    info: FmuInfo,
    connectors: BTreeMap<String, Connector>,
    parameters: BTreeMap<String, toml::Value>,
}

/// Where errors point: the file as the user knows it.
struct Ctx {
    origin: String,
    base: PathBuf,
    units: Vec<Unit>,
}

impl Ctx {
    fn err(&self, e: &Element, msg: impl std::fmt::Display) -> Error {
        Error::Config(format!("{} line {}: {msg}", self.origin, e.line))
    }

    fn need<'e>(&self, e: &'e Element, key: &str) -> Result<&'e str> {
        e.attr(key)
            .ok_or_else(|| self.err(e, format!("ssd:{} has no {key} attribute", e.name)))
    }

    fn number(&self, e: &Element, key: &str) -> Result<Option<f64>> {
        e.attr(key)
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|_| self.err(e, format!("{}: {key}=\"{v}\" is not a number", e.name)))
            })
            .transpose()
    }
}

/// cosim's settings from the annotation.
#[derive(Default)]
struct Settings {
    found: bool,
    step: Option<f64>,
    scheme: Option<String>,
    input_derivatives: bool,
    tolerance: Option<f64>,
    variable_step: Option<VariableStepEntry>,
    rejection: Option<RejectionEntry>,
    rates: BTreeMap<String, String>,
    tables: Vec<(String, usize)>,
    logging: Vec<String>,
    record: Vec<String>,
}

/// Reads a `.ssp` package or a bare `.ssd`.
pub fn read(path: &Path) -> Result<SspSystem> {
    let is_ssd = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssd"));
    if is_ssd {
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        let (system, name) = read_ssd(path, &base, &path.display().to_string())?;
        return Ok(SspSystem {
            system,
            name,
            _dir: None,
        });
    }
    let dir = tempfile::Builder::new()
        .prefix("cosim-ssp-")
        .tempdir()
        .map_err(|e| Error::io(std::env::temp_dir(), e))?;
    extract(path, dir.path())?;
    let ssd = dir.path().join("SystemStructure.ssd");
    if !ssd.is_file() {
        return Err(Error::Config(format!(
            "{}: the package has no SystemStructure.ssd at its root",
            path.display()
        )));
    }
    let origin = format!("{}: SystemStructure.ssd", path.display());
    let (system, name) = read_ssd(&ssd, dir.path(), &origin)?;
    Ok(SspSystem {
        system,
        name,
        _dir: Some(dir),
    })
}

fn extract(path: &Path, dir: &Path) -> Result<()> {
    let zerr = |m: String| {
        Error::Config(format!(
            "{}: not a readable SSP package: {m}",
            path.display()
        ))
    };
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut z = zip::ZipArchive::new(file).map_err(|e| zerr(e.to_string()))?;
    // `extract` refuses entries that would land outside `dir`.
    z.extract(dir).map_err(|e| zerr(e.to_string()))
}

fn read_ssd(path: &Path, base: &Path, origin: &str) -> Result<(System, String)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let root = xml::parse(&text, origin)?;
    let mut cx = Ctx {
        origin: origin.to_string(),
        base: base.to_path_buf(),
        units: Vec::new(),
    };
    if root.ns != NS_SSD || root.name != "SystemStructureDescription" {
        return Err(cx.err(
            &root,
            "the root is not an SSP 1.0 ssd:SystemStructureDescription",
        ));
    }
    if root.attr("version") != Some("1.0") {
        return Err(cx.err(
            &root,
            format!(
                "SystemStructureDescription version {:?}: cosim reads SSP 1.0",
                root.attr("version").unwrap_or("")
            ),
        ));
    }
    if let Some(units) = root.first(NS_SSD, "Units") {
        for u in units.all(NS_SSC, "Unit") {
            cx.units.push(Unit::from_element(u, origin)?);
        }
    }
    let sys = root
        .first(NS_SSD, "System")
        .ok_or_else(|| cx.err(&root, "no ssd:System"))?;
    let name = root.attr("name").unwrap_or("system").to_string();
    let settings = settings(&cx, sys)?;
    let mut comps = components(&cx, sys)?;
    let sys_connectors = connectors(&cx, sys, None)?;
    if let Some(b) = sys.first(NS_SSD, "ParameterBindings") {
        bindings(&cx, b, "", &mut comps)?;
    }
    let (connections, driven) = connections(&cx, sys, &comps, &sys_connectors, &settings)?;
    let inputs = tables(&cx, &settings, &driven)?;
    let file = system_file(&cx, &root, settings, comps, connections, inputs)?;
    Ok((
        System {
            file,
            base: base.to_path_buf(),
        },
        name,
    ))
}

fn system_file(
    cx: &Ctx,
    root: &Element,
    s: Settings,
    comps: Vec<Comp>,
    connections: Vec<Connection>,
    inputs: Vec<InputEntry>,
) -> Result<SystemFile> {
    let (mut start, mut stop) = (0.0, 1.0);
    if let Some(de) = root.first(NS_SSD, "DefaultExperiment") {
        start = cx.number(de, "startTime")?.unwrap_or(start);
        stop = cx.number(de, "stopTime")?.unwrap_or(stop);
    }
    let record = if s.found {
        s.record
    } else {
        // A foreign SSD: record what its components expose as outputs.
        let mut r = Vec::new();
        for c in &comps {
            for (n, k) in &c.connectors {
                if k.kind == "output" {
                    r.push(format!("{}.{n}", c.name));
                }
            }
        }
        r
    };
    let fmus = comps
        .into_iter()
        .map(|c| FmuEntry {
            logging: s.logging.contains(&c.name),
            name: c.name,
            path: c.path,
            parameters: c.parameters,
        })
        .collect();
    Ok(SystemFile {
        start_time: start,
        stop_time: stop,
        // Without cosim's annotation: 500 steps, as `cosim simulate` does for an FMU.
        step: s.step.unwrap_or((stop - start) / 500.0),
        tolerance: s.tolerance,
        scheme: s.scheme,
        input_derivatives: s.input_derivatives,
        variable_step: s.variable_step,
        rejection: s.rejection,
        fmus,
        connections,
        inputs,
        output: OutputEntry {
            file: None,
            plot: None,
            variables: record,
        },
    })
}

/// cosim's annotation on the system, if any.
fn settings(cx: &Ctx, sys: &Element) -> Result<Settings> {
    let mut s = Settings::default();
    let Some(a) = sys.first(NS_SSD, "Annotations").and_then(|a| {
        a.all(NS_SSC, "Annotation")
            .find(|a| a.attr("type") == Some(ANNOTATION_TYPE))
    }) else {
        return Ok(s);
    };
    let Some(e) = a.first(NS_COSIM, "Settings") else {
        return Err(cx.err(
            a,
            format!("annotation {ANNOTATION_TYPE} has no cosim:Settings"),
        ));
    };
    s.found = true;
    s.step = cx.number(e, "step")?;
    s.scheme = e.attr("scheme").map(str::to_string);
    s.input_derivatives = e.attr("inputDerivatives") == Some("true");
    s.tolerance = cx.number(e, "tolerance")?;
    for c in &e.children {
        match c.name.as_str() {
            "VariableStep" => {
                s.variable_step = Some(VariableStepEntry {
                    min_step: cx.number(c, "minStep")?.unwrap_or(0.0),
                    max_step: cx.number(c, "maxStep")?.unwrap_or(f64::INFINITY),
                })
            }
            "Rejection" => {
                let mut signals = BTreeMap::new();
                for g in c.all(NS_COSIM, "Signal") {
                    let limit = cx.number(g, "limit")?.unwrap_or(f64::INFINITY);
                    signals.insert(cx.need(g, "name")?.to_string(), limit);
                }
                s.rejection = Some(RejectionEntry {
                    on_discard: c.attr("onDiscard") == Some("true"),
                    min_step: cx.number(c, "minStep")?.unwrap_or(1e-9),
                    signals,
                });
            }
            "Rate" => {
                let to = cx.need(c, "connector")?.to_string();
                s.rates.insert(to, cx.need(c, "source")?.to_string());
            }
            "InputTable" => s.tables.push((cx.need(c, "source")?.to_string(), c.line)),
            "Logging" => s.logging.push(cx.need(c, "instance")?.to_string()),
            "Record" => s.record.push(cx.need(c, "variable")?.to_string()),
            other => return Err(cx.err(c, format!("cosim:{other} is not a cosim setting"))),
        }
    }
    Ok(s)
}

/// The FMU components of the system.
fn components(cx: &Ctx, sys: &Element) -> Result<Vec<Comp>> {
    let mut comps: Vec<Comp> = Vec::new();
    let Some(elements) = sys.first(NS_SSD, "Elements") else {
        return Ok(comps);
    };
    for e in &elements.children {
        if e.name != "Component" {
            return Err(cx.err(
                e,
                format!(
                    "ssd:{} is not supported (cosim reads FMU components at the top level only)",
                    e.name
                ),
            ));
        }
        let name = cx.need(e, "name")?.to_string();
        let ty = e.attr("type").unwrap_or(FMU_TYPE);
        if ty != FMU_TYPE {
            return Err(cx.err(e, format!("Component \"{name}\": type {ty} is not an FMU")));
        }
        if comps.iter().any(|c| c.name == name) {
            return Err(cx.err(e, format!("Component \"{name}\" declared twice")));
        }
        let source = cx.need(e, "source")?;
        let path = cx.base.join(source.strip_prefix("./").unwrap_or(source));
        if !path.is_file() {
            return Err(cx.err(
                e,
                format!(
                    "Component \"{name}\": FMU \"{source}\" not found ({})",
                    path.display()
                ),
            ));
        }
        let info = fmu_info(&path)?;
        let mut c = Comp {
            connectors: BTreeMap::new(),
            parameters: BTreeMap::new(),
            name,
            path,
            info,
        };
        c.connectors = connectors(cx, e, Some(&c))?;
        if let Some(b) = e.first(NS_SSD, "ParameterBindings") {
            let prefix = format!("{}.", c.name);
            comps.push(c);
            bindings(cx, b, &prefix, &mut comps)?;
        } else {
            comps.push(c);
        }
    }
    Ok(comps)
}

/// The connectors of `e` (a component when `comp` is given, else the system), each
/// checked against the FMU's variable.
fn connectors(cx: &Ctx, e: &Element, comp: Option<&Comp>) -> Result<BTreeMap<String, Connector>> {
    let mut out = BTreeMap::new();
    let Some(list) = e.first(NS_SSD, "Connectors") else {
        return Ok(out);
    };
    for c in list.all(NS_SSD, "Connector") {
        let name = cx.need(c, "name")?.to_string();
        let kind = cx.need(c, "kind")?.to_string();
        let te = c.children.iter().find(|t| t.ns == NS_SSC);
        let con = Connector {
            kind,
            ty: te.map(|t| t.name.clone()),
            unit: te.and_then(|t| t.attr("unit")).map(str::to_string),
        };
        if let Some(comp) = comp {
            check_connector(cx, c, comp, &name, &con)?;
        }
        out.insert(name, con);
    }
    Ok(out)
}

fn fmu_label(comp: &Comp) -> String {
    let file = comp.path.file_name().unwrap_or_default().to_string_lossy();
    format!("{file} (component {})", comp.name)
}

fn check_connector(cx: &Ctx, e: &Element, comp: &Comp, name: &str, con: &Connector) -> Result<()> {
    let who = format!("Connector \"{}.{name}\"", comp.name);
    let Some(v) = comp.info.md.variable(name) else {
        return Err(cx.err(
            e,
            format!("{who}: {} has no variable {name}", fmu_label(comp)),
        ));
    };
    let want = ssp_type(v.var_type);
    if let Some(ty) = &con.ty {
        let ok = Some(ty.as_str()) == want
            || (ty == "Enumeration" && v.var_type == VarType::Enumeration);
        if !ok {
            return Err(cx.err(
                e,
                format!(
                    "{who}: type mismatch: declared ssc:{ty}, the FMU variable is {:?} (ssc:{})",
                    v.var_type,
                    want.unwrap_or("none")
                ),
            ));
        }
    }
    if let (Some(u), true) = (&con.unit, v.var_type.is_real()) {
        if v.unit.as_deref() != Some(u.as_str()) {
            return Err(cx.err(
                e,
                format!(
                "{who}: unit mismatch: declared unit \"{u}\", the FMU variable's unit is \"{}\"",
                v.unit.as_deref().unwrap_or("")
            ),
            ));
        }
    }
    let kind_ok = match con.kind.as_str() {
        "input" => v.causality == Causality::Input,
        "output" => v.causality == Causality::Output,
        _ => true,
    };
    if !kind_ok {
        return Err(cx.err(
            e,
            format!(
                "{who}: kind {} but the FMU variable's causality is {:?}",
                con.kind, v.causality
            ),
        ));
    }
    Ok(())
}

/// Unit conversion `to = a * from + b` between two units, if they are convertible.
fn conversion(units: &[&[Unit]], from: &str, to: &str) -> Option<(f64, f64)> {
    let find = |n: &str| units.iter().flat_map(|u| u.iter()).find(|u| u.name == n);
    let (f, t) = (find(from)?, find(to)?);
    if f.base != t.base {
        return None;
    }
    Some((f.factor / t.factor, (f.offset - t.offset) / t.factor))
}

/// Applies a `ssd:ParameterBindings` element; parameter names are `prefix + name`
/// (`prefix` is `component.` for a component's bindings).
fn bindings(cx: &Ctx, b: &Element, prefix: &str, comps: &mut [Comp]) -> Result<()> {
    for pb in b.all(NS_SSD, "ParameterBinding") {
        if let Some(m) = pb.first(NS_SSD, "ParameterMapping") {
            return Err(cx.err(m, "ssd:ParameterMapping is not supported"));
        }
        let prefix = format!("{prefix}{}", pb.attr("prefix").unwrap_or(""));
        if let Some(src) = pb.attr("source") {
            let path = cx.base.join(src);
            if !path.is_file() {
                return Err(cx.err(pb, format!("ParameterBinding: \"{src}\" not found")));
            }
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let origin = match cx.origin.rsplit_once(": ") {
                Some((pkg, _)) => format!("{pkg}: {src}"),
                None => path.display().to_string(),
            };
            let set = xml::parse(&text, &origin)?;
            let scx = Ctx {
                origin,
                base: cx.base.clone(),
                units: cx.units.clone(),
            };
            parameter_set(&scx, &set, &prefix, comps)?;
        }
        if let Some(v) = pb.first(NS_SSD, "ParameterValues") {
            for set in v.all(NS_SSV, "ParameterSet") {
                parameter_set(cx, set, &prefix, comps)?;
            }
        }
    }
    Ok(())
}

fn parameter_set(cx: &Ctx, set: &Element, prefix: &str, comps: &mut [Comp]) -> Result<()> {
    if set.ns != NS_SSV || set.name != "ParameterSet" {
        return Err(cx.err(set, "not an SSP 1.0 ssv:ParameterSet"));
    }
    let mut units = Vec::new();
    if let Some(us) = set.first(NS_SSV, "Units") {
        for u in us.all(NS_SSC, "Unit") {
            units.push(Unit::from_element(u, &cx.origin)?);
        }
    }
    let Some(params) = set.first(NS_SSV, "Parameters") else {
        return Ok(());
    };
    for p in params.all(NS_SSV, "Parameter") {
        let full = format!("{prefix}{}", cx.need(p, "name")?);
        let Some((i, var)) = comps.iter().enumerate().find_map(|(i, c)| {
            full.strip_prefix(c.name.as_str())
                .and_then(|r| r.strip_prefix('.'))
                .map(|v| (i, v.to_string()))
        }) else {
            return Err(cx.err(p, format!("Parameter \"{full}\": names no component")));
        };
        let value = parameter_value(cx, p, &comps[i], &var, &full, &units)?;
        comps[i].parameters.insert(var, value);
    }
    Ok(())
}

fn parameter_value(
    cx: &Ctx,
    p: &Element,
    comp: &Comp,
    var: &str,
    full: &str,
    set_units: &[Unit],
) -> Result<toml::Value> {
    let who = format!("Parameter \"{full}\"");
    let Some(v) = comp.info.md.variable(var) else {
        return Err(cx.err(
            p,
            format!("{who}: {} has no variable {var}", fmu_label(comp)),
        ));
    };
    let Some(te) = p.children.iter().find(|c| c.ns == NS_SSV) else {
        return Err(cx.err(p, format!("{who}: no value")));
    };
    let text = cx.need(te, "value")?;
    let bad = || {
        cx.err(
            te,
            format!("{who}: \"{text}\" is not a valid ssv:{}", te.name),
        )
    };
    let want = ssp_type(v.var_type).unwrap_or("none");
    if te.name != want {
        return Err(cx.err(
            te,
            format!(
                "{who}: type mismatch: ssv:{}, the FMU variable is {:?} (ssv:{want}){}",
                te.name,
                v.var_type,
                if te.name == "Enumeration" {
                    "; give enumerations as ssv:Integer"
                } else {
                    ""
                }
            ),
        ));
    }
    Ok(match want {
        "Real" => {
            let x: f64 = text.trim().parse().map_err(|_| bad())?;
            match (te.attr("unit"), v.unit.as_deref()) {
                (Some(from), Some(to)) if from != to => {
                    let (a, b) = conversion(&[set_units, &cx.units, &comp.info.units], from, to)
                        .ok_or_else(|| {
                            cx.err(
                                te,
                                format!(
                            "{who}: unit mismatch: \"{from}\" cannot be converted to the FMU \
                             variable's unit \"{to}\""
                        ),
                            )
                        })?;
                    toml::Value::Float(a * x + b)
                }
                _ => toml::Value::Float(x),
            }
        }
        "Integer" => toml::Value::Integer(text.trim().parse().map_err(|_| bad())?),
        "Boolean" => toml::Value::Boolean(match text.trim() {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad()),
        }),
        _ => toml::Value::String(text.to_string()),
    })
}

/// One end of a connection: `(component index or None for the system, connector)`.
type End<'a> = (Option<usize>, &'a str, &'a Connector);

fn end<'a>(
    cx: &Ctx,
    e: &Element,
    comps: &'a [Comp],
    sys: &'a BTreeMap<String, Connector>,
    which: &str,
) -> Result<End<'a>> {
    let conn = cx.need(e, &format!("{which}Connector"))?;
    match e.attr(&format!("{which}Element")) {
        Some(el) => {
            let i = comps.iter().position(|c| c.name == el).ok_or_else(|| {
                cx.err(
                    e,
                    format!("Connection: {which}Element \"{el}\" is no component"),
                )
            })?;
            let (n, c) = comps[i].connectors.get_key_value(conn).ok_or_else(|| {
                cx.err(
                    e,
                    format!(
                    "Connection: {which}Connector \"{conn}\" is no connector of component \"{el}\""
                ),
                )
            })?;
            Ok((Some(i), n.as_str(), c))
        }
        None => {
            let (n, c) = sys.get_key_value(conn).ok_or_else(|| {
                cx.err(
                    e,
                    format!("Connection: {which}Connector \"{conn}\" is no system connector"),
                )
            })?;
            Ok((None, n.as_str(), c))
        }
    }
}

/// Units and transformation of a connection: `target = a * source + b`.
fn transform(
    cx: &Ctx,
    e: &Element,
    comps: &[Comp],
    s: &End,
    t: &End,
) -> Result<Option<(f64, f64)>> {
    let label = |x: &End| match x.0 {
        Some(i) => format!("{}.{}", comps[i].name, x.1),
        None => x.1.to_string(),
    };
    let what = format!("Connection {} -> {}", label(s), label(t));
    let fmu_type = |x: &End| {
        x.0.and_then(|i| comps[i].info.md.variable(x.1))
            .map(|v| ssp_type(v.var_type))
    };
    let (ts, tt) = (
        s.2.ty.clone().or(fmu_type(s).flatten().map(str::to_string)),
        t.2.ty.clone().or(fmu_type(t).flatten().map(str::to_string)),
    );
    if ts != tt {
        return Err(cx.err(
            e,
            format!(
                "{what}: type mismatch: {} -> {}",
                ts.as_deref().unwrap_or("untyped"),
                tt.as_deref().unwrap_or("untyped")
            ),
        ));
    }
    let mut tf: Option<(f64, f64)> = None;
    for c in e.children.iter().filter(|c| c.ns == NS_SSC) {
        if c.name != "LinearTransformation" {
            return Err(cx.err(c, format!("{what}: ssc:{} is not supported", c.name)));
        }
        tf = Some((
            cx.number(c, "factor")?.unwrap_or(1.0),
            cx.number(c, "offset")?.unwrap_or(0.0),
        ));
    }
    let suppress = e.attr("suppressUnitConversion") == Some("true");
    if let (Some(us), Some(ut), false) = (&s.2.unit, &t.2.unit, suppress) {
        if us != ut {
            let mut all: Vec<&[Unit]> = vec![&cx.units];
            all.extend(
                s.0.iter()
                    .chain(t.0.iter())
                    .map(|&i| comps[i].info.units.as_slice()),
            );
            let (a, b) = conversion(&all, us, ut).ok_or_else(|| {
                cx.err(
                    e,
                    format!("{what}: unit mismatch: \"{us}\" cannot be converted to \"{ut}\""),
                )
            })?;
            let (f, o) = tf.unwrap_or((1.0, 0.0));
            tf = Some((a * f, a * o + b));
        }
    }
    Ok(tf)
}

/// A component input driven from a system input connector: `instance.variable` and the
/// connection's line.
type Driven = (String, usize);

/// The connections between components (the master's), and the component inputs driven
/// from system input connectors (by an input table).
fn connections(
    cx: &Ctx,
    sys: &Element,
    comps: &[Comp],
    sys_conn: &BTreeMap<String, Connector>,
    settings: &Settings,
) -> Result<(Vec<Connection>, Vec<Driven>)> {
    let mut out = Vec::new();
    let mut driven = Vec::new();
    let Some(list) = sys.first(NS_SSD, "Connections") else {
        return Ok((out, driven));
    };
    for e in list.all(NS_SSD, "Connection") {
        let mut s = end(cx, e, comps, sys_conn, "start")?;
        let mut t = end(cx, e, comps, sys_conn, "end")?;
        // SSP: start and end say nothing about the direction; the kinds do.
        let into = |x: &End| x.2.kind == "input" && x.0.is_some();
        if into(&s) && !into(&t) {
            std::mem::swap(&mut s, &mut t);
        }
        let tf = transform(cx, e, comps, &s, &t)?;
        let (Some(ti), Some(si)) = (t.0, s.0) else {
            if let (Some(ti), None, "input") = (t.0, s.0, s.2.kind.as_str()) {
                driven.push((format!("{}.{}", comps[ti].name, t.1), e.line));
            }
            // A connection to a system output: cosim records component variables itself.
            continue;
        };
        if t.2.kind != "input" {
            return Err(cx.err(
                e,
                format!(
                    "Connection {}.{} -> {}.{}: neither end is an input connector",
                    comps[si].name, s.1, comps[ti].name, t.1
                ),
            ));
        }
        let to = format!("{}.{}", comps[ti].name, t.1);
        out.push(Connection {
            from: format!("{}.{}", comps[si].name, s.1),
            rate: settings.rates.get(&to).cloned(),
            to,
            transform: tf,
        });
    }
    Ok((out, driven))
}

/// The annotation's input tables; every table-driven input must have its column.
fn tables(cx: &Ctx, s: &Settings, driven: &[Driven]) -> Result<Vec<InputEntry>> {
    let mut out = Vec::new();
    let mut columns = Vec::new();
    for (src, line) in &s.tables {
        let path = cx.base.join(src);
        if !path.is_file() {
            return Err(Error::Config(format!(
                "{} line {line}: cosim:InputTable \"{src}\" not found",
                cx.origin
            )));
        }
        columns.extend(crate::signal::Table::read_csv(&path)?.names);
        out.push(InputEntry { file: path });
    }
    for (target, line) in driven {
        if !columns.contains(target) {
            return Err(Error::Config(format!(
                "{} line {line}: Connection to {target} from a system input: cosim drives \
                 system inputs only from an input table of its annotation ({ANNOTATION_TYPE}), \
                 and none has a column {target}",
                cx.origin
            )));
        }
    }
    Ok(out)
}
