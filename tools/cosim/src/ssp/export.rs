//! `cosim ssp export`: a system file's system as an SSP 1.0 package.
//!
//! Standard content: one `ssd:Component` per FMU (in the system file's order, which is
//! the Gauss–Seidel order), connectors (FMI type, unit) for every connected or recorded
//! output, every connected input and every parameter the file sets, the connections,
//! per component a parameter set `resources/INSTANCE.ssv` (all named after the system,
//! so that masters which pick a set by name, ecos, apply them together), the units and
//! the default experiment.
//!
//! Inputs are connectors only when connected: unconnected ones (set once, or driven by a
//! CSV table) stay at the FMU's side, because fmpy's SSP master fails on an unconnected
//! input connector. A CSV input table is copied to `resources/` and named in cosim's
//! annotation only: SSP 1.0 has no signal source, and the standard alternative, system
//! input connectors, is refused by ecos's SSP reader (it wants a component at both ends
//! of every connection), so another master has to drive those inputs itself.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::xml::esc;
use super::{connector_kind, fmu_info, ssp_type, FmuInfo, Unit};
use super::{ANNOTATION_TYPE, FMU_TYPE, NS_COSIM, NS_SSC, NS_SSD, NS_SSV};
use crate::error::{Error, Result};
use crate::import::{Causality, Variable};
use crate::signal::Table;
use crate::system::{FmuEntry, System};

/// One component: the entry, its model description, its resource and connectors.
struct Comp<'a> {
    entry: &'a FmuEntry,
    info: FmuInfo,
    source: String,
    connectors: BTreeSet<String>,
}

/// An input table: its resource name and file.
struct Input {
    source: String,
    path: PathBuf,
}

/// Splits `instance.variable`.
fn split<'s>(name: &'s str, what: &str) -> Result<(&'s str, &'s str)> {
    name.split_once('.').ok_or_else(|| {
        Error::Config(format!(
            "{what} \"{name}\": SSP export needs instance.variable"
        ))
    })
}

fn comp_index(comps: &[Comp], name: &str, what: &str) -> Result<(usize, String)> {
    let (inst, var) = split(name, what)?;
    let i = comps
        .iter()
        .position(|c| c.entry.name == inst)
        .ok_or_else(|| Error::Config(format!("{what} \"{name}\": no instance {inst}")))?;
    if comps[i].info.md.variable(var).is_none() {
        return Err(Error::Variable {
            instance: inst.into(),
            variable: var.into(),
            message: format!("{what}: the FMU has no such variable"),
        });
    }
    Ok((i, var.to_string()))
}

/// Loads every FMU's model description and gives each FMU file one resource name.
fn components(system: &System) -> Result<Vec<Comp<'_>>> {
    let mut names: BTreeMap<PathBuf, String> = BTreeMap::new();
    let mut comps = Vec::new();
    for e in &system.file.fmus {
        let path = system.resolve(&e.path);
        let key = path.canonicalize().map_err(|err| Error::io(&path, err))?;
        let source = match names.get(&key) {
            Some(s) => s.clone(),
            None => {
                let file = key.file_name().unwrap_or_default().to_string_lossy();
                let mut s = format!("resources/{file}");
                // Two FMU files of one name (fmi2/ and fmi3/ builds): number the second.
                let mut n = 2;
                while names.values().any(|v| *v == s) {
                    let stem = key.file_stem().unwrap_or_default().to_string_lossy();
                    s = format!("resources/{stem}-{n}.fmu");
                    n += 1;
                }
                names.insert(key.clone(), s.clone());
                s
            }
        };
        comps.push(Comp {
            entry: e,
            info: fmu_info(&path)?,
            source,
            connectors: BTreeSet::new(),
        });
    }
    Ok(comps)
}

/// Decides which variables are connectors; returns the input tables.
fn collect_connectors(system: &System, comps: &mut [Comp]) -> Result<Vec<Input>> {
    let f = &system.file;
    for c in &f.connections {
        for n in [Some(&c.from), Some(&c.to), c.rate.as_ref()]
            .into_iter()
            .flatten()
        {
            let (i, v) = comp_index(comps, n, "connection")?;
            comps[i].connectors.insert(v);
        }
    }
    let mut inputs = Vec::new();
    for (k, inp) in f.inputs.iter().enumerate() {
        let path = system.resolve(&inp.file);
        let table = Table::read_csv(&path)?;
        for col in &table.names {
            comp_index(comps, col, "input column")?;
        }
        let file = path.file_name().unwrap_or_default().to_string_lossy();
        inputs.push(Input {
            source: format!("resources/{k}-{file}"),
            path,
        });
    }
    for n in &f.output.variables {
        let (i, v) = comp_index(comps, n, "recorded variable")?;
        let var = comps[i].info.md.variable(&v).expect("checked");
        if var.causality == Causality::Output {
            comps[i].connectors.insert(v);
        }
    }
    for c in comps.iter_mut() {
        for k in c.entry.parameters.keys() {
            if c.info.md.variable(k).map(|v| v.causality) == Some(Causality::Parameter) {
                c.connectors.insert(k.clone());
            }
        }
    }
    for c in comps.iter() {
        for n in &c.connectors {
            let v = c.info.md.variable(n).expect("checked");
            if connector_kind(v.causality).is_none() || ssp_type(v.var_type).is_none() {
                return Err(Error::Variable {
                    instance: c.entry.name.clone(),
                    variable: n.clone(),
                    message: format!(
                        "causality {:?} / type {:?} has no SSP connector",
                        v.causality, v.var_type
                    ),
                });
            }
        }
    }
    Ok(inputs)
}

/// `<ssc:Real unit="m"/>` etc.
fn type_xml(v: &Variable) -> String {
    let t = ssp_type(v.var_type).expect("checked");
    match (&v.unit, t) {
        (Some(u), "Real") => format!("<ssc:{t} unit=\"{}\"/>", esc(u)),
        _ => format!("<ssc:{t}/>"),
    }
}

fn connectors_xml(out: &mut String, c: &Comp) {
    out.push_str("        <ssd:Connectors>\n");
    // In model description order, so the package does not depend on how they were found.
    for v in c.info.md.variables.iter() {
        if c.connectors.contains(&v.name) {
            let kind = connector_kind(v.causality).expect("checked");
            let _ = writeln!(
                out,
                "          <ssd:Connector name=\"{}\" kind=\"{kind}\">{}</ssd:Connector>",
                esc(&v.name),
                type_xml(v)
            );
        }
    }
    out.push_str("        </ssd:Connectors>\n");
}

/// The value text of parameter `k` of `c` for an `ssv:` element, and that element.
fn parameter_value(c: &Comp, k: &str, v: &toml::Value) -> Result<(&'static str, String)> {
    let var = c.info.md.variable(k).ok_or_else(|| Error::Variable {
        instance: c.entry.name.clone(),
        variable: k.into(),
        message: "parameter: the FMU has no such variable".into(),
    })?;
    let bad = || Error::Variable {
        instance: c.entry.name.clone(),
        variable: k.into(),
        message: format!("value {v} does not fit type {:?}", var.var_type),
    };
    Ok(match (ssp_type(var.var_type), v) {
        // Debug formatting of f64 is the shortest text that parses back to the same bits.
        (Some("Real"), toml::Value::Float(f)) => ("Real", format!("{f:?}")),
        (Some("Real"), toml::Value::Integer(i)) => ("Real", i.to_string()),
        (Some("Integer"), toml::Value::Integer(i)) => ("Integer", i.to_string()),
        (Some("Boolean"), toml::Value::Boolean(b)) => ("Boolean", b.to_string()),
        (Some("String"), toml::Value::String(s)) => ("String", s.clone()),
        _ => return Err(bad()),
    })
}

/// The resource of a component's parameter set.
fn ssv_source(c: &Comp) -> String {
    format!("resources/{}.ssv", c.entry.name)
}

/// A component's parameter set (`None` without parameters), named `name`.
fn ssv_text(name: &str, c: &Comp) -> Result<Option<String>> {
    let mut body = String::new();
    for (k, v) in &c.entry.parameters {
        let (t, text) = parameter_value(c, k, v)?;
        let var = c.info.md.variable(k).expect("checked");
        let unit = match (&var.unit, t) {
            (Some(u), "Real") => format!(" unit=\"{}\"", esc(u)),
            _ => String::new(),
        };
        let _ = writeln!(
            body,
            "    <ssv:Parameter name=\"{}\"><ssv:{t} value=\"{}\"{unit}/></ssv:Parameter>",
            esc(k),
            esc(&text)
        );
    }
    if body.is_empty() {
        return Ok(None);
    }
    Ok(Some(format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssv:ParameterSet xmlns:ssv=\"{NS_SSV}\" version=\"1.0\" name=\"{}\">\n  \
         <ssv:Parameters>\n{body}  </ssv:Parameters>\n</ssv:ParameterSet>\n",
        esc(name)
    )))
}

/// The components and their connections.
fn wiring_xml(out: &mut String, system: &System, comps: &[Comp]) {
    let _ = write!(out, "    <ssd:Elements>\n{}", elements_xml(comps));
    out.push_str("    </ssd:Elements>\n");
    let mut conns = String::new();
    for c in &system.file.connections {
        let from = c.from.split_once('.').expect("checked");
        let to = c.to.split_once('.').expect("checked");
        let _ = writeln!(
            conns,
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" \
             endElement=\"{}\" endConnector=\"{}\"/>",
            esc(from.0),
            esc(from.1),
            esc(to.0),
            esc(to.1)
        );
    }
    if !conns.is_empty() {
        let _ = write!(
            out,
            "    <ssd:Connections>\n{conns}    </ssd:Connections>\n"
        );
    }
}

fn elements_xml(comps: &[Comp]) -> String {
    let mut out = String::new();
    for c in comps {
        let _ = writeln!(
            out,
            "      <ssd:Component name=\"{}\" type=\"{FMU_TYPE}\" source=\"{}\">",
            esc(&c.entry.name),
            esc(&c.source)
        );
        connectors_xml(&mut out, c);
        if !c.entry.parameters.is_empty() {
            let _ = write!(
                out,
                "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding \
                 source=\"{}\"/>\n        </ssd:ParameterBindings>\n",
                esc(&ssv_source(c))
            );
        }
        out.push_str("      </ssd:Component>\n");
    }
    out
}

/// cosim's settings beyond SSP 1.0 (read back by [`super::import`]).
fn annotation_xml(system: &System, inputs: &[Input]) -> String {
    let f = &system.file;
    let mut a = format!(
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"{ANNOTATION_TYPE}\">\n        \
         <cosim:Settings xmlns:cosim=\"{NS_COSIM}\" step=\"{:?}\" scheme=\"{}\" \
         inputDerivatives=\"{}\"",
        f.step,
        esc(f.scheme.as_deref().unwrap_or("jacobi")),
        f.input_derivatives
    );
    if let Some(t) = f.tolerance {
        let _ = write!(a, " tolerance=\"{t:?}\"");
    }
    a.push_str(">\n");
    let mut line = |s: String| {
        let _ = writeln!(a, "          {s}");
    };
    if let Some(v) = f.variable_step {
        line(format!(
            "<cosim:VariableStep minStep=\"{:?}\" maxStep=\"{:?}\"/>",
            v.min_step, v.max_step
        ));
    }
    if let Some(r) = &f.rejection {
        line(format!(
            "<cosim:Rejection onDiscard=\"{}\" minStep=\"{:?}\">",
            r.on_discard, r.min_step
        ));
        for (n, lim) in &r.signals {
            line(format!(
                "  <cosim:Signal name=\"{}\" limit=\"{lim:?}\"/>",
                esc(n)
            ));
        }
        line("</cosim:Rejection>".into());
    }
    for c in &f.connections {
        if let Some(r) = &c.rate {
            line(format!(
                "<cosim:Rate connector=\"{}\" source=\"{}\"/>",
                esc(&c.to),
                esc(r)
            ));
        }
    }
    for i in inputs {
        line(format!("<cosim:InputTable source=\"{}\"/>", esc(&i.source)));
    }
    for e in f.fmus.iter().filter(|e| e.logging) {
        line(format!("<cosim:Logging instance=\"{}\"/>", esc(&e.name)));
    }
    for v in &f.output.variables {
        line(format!("<cosim:Record variable=\"{}\"/>", esc(v)));
    }
    a.push_str("        </cosim:Settings>\n      </ssc:Annotation>\n    </ssd:Annotations>\n");
    a
}

fn units_xml(comps: &[Comp]) -> String {
    let mut used: BTreeMap<String, Option<Unit>> = BTreeMap::new();
    for c in comps {
        for n in &c.connectors {
            let v = c.info.md.variable(n).expect("checked");
            if let (Some(u), true) = (&v.unit, v.var_type.is_real()) {
                let def = c.info.units.iter().find(|d| d.name == *u).cloned();
                let slot = used.entry(u.clone()).or_insert(None);
                if slot.is_none() {
                    *slot = def;
                }
            }
        }
    }
    let mut out = String::new();
    for (name, def) in used {
        let mut base = String::new();
        if let Some(d) = def {
            for (k, e) in super::BASE_UNITS.iter().zip(d.base) {
                if e != 0 {
                    let _ = write!(base, " {k}=\"{e}\"");
                }
            }
            if d.factor != 1.0 {
                let _ = write!(base, " factor=\"{:?}\"", d.factor);
            }
            if d.offset != 0.0 {
                let _ = write!(base, " offset=\"{:?}\"", d.offset);
            }
        }
        let _ = writeln!(
            out,
            "    <ssc:Unit name=\"{}\"><ssc:BaseUnit{base}/></ssc:Unit>",
            esc(&name)
        );
    }
    if out.is_empty() {
        out
    } else {
        format!("  <ssd:Units>\n{out}  </ssd:Units>\n")
    }
}

fn ssd_text(name: &str, system: &System, comps: &[Comp], inputs: &[Input]) -> String {
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <ssd:SystemStructureDescription xmlns:ssd=\"{NS_SSD}\" xmlns:ssc=\"{NS_SSC}\" \
         version=\"1.0\" name=\"{0}\" generationTool=\"cosim ssp export (HillMuscle)\">\n  \
         <ssd:System name=\"{0}\">\n",
        esc(name)
    );
    wiring_xml(&mut out, system, comps);
    out.push_str(&annotation_xml(system, inputs));
    out.push_str("  </ssd:System>\n");
    out.push_str(&units_xml(comps));
    let f = &system.file;
    let _ = writeln!(
        out,
        "  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"/>",
        f.start_time, f.stop_time
    );
    out.push_str("</ssd:SystemStructureDescription>\n");
    out
}

/// The package's files (name in the zip, content): SystemStructure.ssd first.
pub fn package(system: &System, name: &str) -> Result<Vec<(String, Vec<u8>)>> {
    let mut comps = components(system)?;
    let inputs = collect_connectors(system, &mut comps)?;
    let ssd = ssd_text(name, system, &comps, &inputs);
    let mut files = vec![("SystemStructure.ssd".to_string(), ssd.into_bytes())];
    for c in &comps {
        if let Some(s) = ssv_text(name, c)? {
            files.push((ssv_source(c), s.into_bytes()));
        }
    }
    let mut done = BTreeSet::new();
    for c in &comps {
        if done.insert(c.source.clone()) {
            let p = system.resolve(&c.entry.path);
            let bytes = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
            files.push((c.source.clone(), bytes));
        }
    }
    for i in &inputs {
        let bytes = std::fs::read(&i.path).map_err(|e| Error::io(&i.path, e))?;
        files.push((i.source.clone(), bytes));
    }
    Ok(files)
}

/// Writes `system` as the SSP package `out` (its name: `out`'s stem). Entries carry the
/// zip format's default time, so exporting twice gives the same bytes.
pub fn export(system: &System, out: &Path) -> Result<()> {
    let name = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "system".into());
    let files = package(system, &name)?;
    if let Some(d) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
    }
    let file = std::fs::File::create(out).map_err(|e| Error::io(out, e))?;
    let mut z = zip::ZipWriter::new(file);
    let zerr = |e: &dyn std::fmt::Display| Error::Config(format!("{}: {e}", out.display()));
    for (n, bytes) in files {
        // FMUs are zips already: stored, not deflated again.
        let method = if n.ends_with(".fmu") {
            zip::CompressionMethod::Stored
        } else {
            zip::CompressionMethod::Deflated
        };
        let opts = zip::write::SimpleFileOptions::default().compression_method(method);
        z.start_file(n.as_str(), opts).map_err(|e| zerr(&e))?;
        z.write_all(&bytes).map_err(|e| Error::io(out, e))?;
    }
    z.finish().map_err(|e| zerr(&e))?;
    Ok(())
}
