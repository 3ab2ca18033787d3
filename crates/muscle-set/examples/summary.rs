//! Prints the muscles of a `.osim` model or TOML muscle table as a Markdown table
//! (the table of docs/muscle-set.md):
//!
//!     cargo run -p muscle-set --example summary -- data/opensim/Gait10dof18musc/subject01.osim

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "data/opensim/Gait10dof18musc/subject01.osim".into());
    let set = match muscle_set::read_file(&path) {
        Ok(set) => set,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    println!("{}: {} muscles\n", set.name, set.muscles.len());
    println!(
        "| muscle | F0 [N] | LMopt [m] | LTs [m] | eps0 | LTs/LMopt | vmax [m/s] | C1 [J] \
         | tau_act [s] | tau_deact [s] | alpha0 [rad] | alpha0 [deg] | k | Fecc | Se | d |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for m in &set.muscles {
        let p = &m.params;
        let a = p.penn0;
        println!(
            "| {} | {} | {:.5} | {:.5} | {} | {:.3} | {:.4} | {:.4} | {} | {} | {:.4} | {:.1} | {:.4} | {} | {:.4} | {} |",
            m.name,
            p.f0,
            p.lm_opt,
            p.lts,
            p.eps0,
            p.lts / p.lm_opt,
            p.vmax,
            p.c1,
            m.activation_time_constant,
            m.deactivation_time_constant,
            a,
            a.to_degrees(),
            p.k,
            p.fecc,
            p.se,
            p.damping
        );
    }
    println!("\n{}", muscle_set::mapping::markdown_report(&set));
}
