//! Print one generated artefact of a table:
//! `cargo run -p fmu-build --example dump -- modelDescription/HillMuscle.toml fmi2|fmi3|rust|html`
use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [table, what] = args.as_slice() else {
        eprintln!("usage: dump TABLE fmi2|fmi3|rust|html");
        std::process::exit(2);
    };
    let t = match fmu_build::ModelTable::load(Path::new(table)) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let out = match what.as_str() {
        "fmi2" => t.fmi2_model_description(),
        "fmi3" => t.fmi3_model_description(),
        "rust" => t.rust_source(),
        "html" => {
            let frag = t
                .documentation_fragment_path()
                .and_then(|p| std::fs::read_to_string(p).ok())
                .unwrap_or_default();
            t.documentation_html(&frag)
        }
        other => {
            eprintln!("unknown artefact {other:?}");
            std::process::exit(2);
        }
    };
    print!("{out}");
}
