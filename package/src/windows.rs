//! `--windows`: the Windows x86-64 DLLs of the FMUs, cross-built on Linux.
//!
//! rustup cannot install the `x86_64-pc-windows-gnu` standard library here, and
//! Debian's prebuilt one (`libstd-rust-dev-windows`, bookworm) is Rust 1.63, too old for
//! this workspace. So the DLLs are built with Debian's Rust 1.96 (`rustc-web`,
//! `cargo-web`) compiling the standard library from its sources (`rust-web-src`) with
//! `-Zbuild-std`, and linked by MinGW-w64's gcc (`gcc-mingw-w64-x86-64`).
//! `-Zbuild-std` is an unstable cargo flag, hence `RUSTC_BOOTSTRAP=1` on that one
//! cargo invocation (nothing else; the models use no unstable feature). The build has
//! its own target directory (`target/windows`), so the Linux build cache stays valid,
//! and the linker is passed by environment, so no `.cargo/config` changes the normal
//! build. Each DLL is stripped (`x86_64-w64-mingw32-strip`) into
//! `target/windows/fmu-bin/<Id>.dll` before it is zipped, its PE time stamp the FMUs'
//! timestamp (the linker writes none), so a rebuild gives the same bytes. docs/windows.md has the
//! numbers and the test under wine.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::Result;

/// The Rust target of the DLLs.
pub const TARGET: &str = "x86_64-pc-windows-gnu";

/// The Debian packages that provide the tools (named in the error when one is missing).
pub const DEBIAN_PACKAGES: &str = "rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64";

const LINKER: &str = "x86_64-w64-mingw32-gcc";
const STRIP: &str = "x86_64-w64-mingw32-strip";

/// The cross tools, found by [`Tools::find`].
pub struct Tools {
    cargo: PathBuf,
    rustc: PathBuf,
    /// The FMUs' timestamp: the PE header's time stamp of the stripped DLLs.
    epoch: i64,
}

/// Whether `program --version` runs and succeeds.
fn runs(program: &OsStr) -> bool {
    Command::new(program)
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// `HILLMUSCLE_WINDOWS_<NAME>` if set, else the Debian path.
fn tool(var: &str, default: &str) -> PathBuf {
    std::env::var_os(var)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(default))
}

impl Tools {
    /// Checks that every tool is there; the error lists what is missing and the
    /// Debian packages to install. `epoch` (seconds since 1970) becomes the DLLs'
    /// PE time stamp.
    pub fn find(epoch: i64) -> Result<Tools> {
        let cargo = tool("HILLMUSCLE_WINDOWS_CARGO", "/usr/bin/cargo");
        let rustc = tool("HILLMUSCLE_WINDOWS_RUSTC", "/usr/bin/rustc");
        let mut missing = Vec::new();
        if !runs(cargo.as_os_str()) {
            missing.push(format!("{} (cargo-web)", cargo.display()));
        }
        if runs(rustc.as_os_str()) {
            // -Zbuild-std needs the standard library's sources of exactly this rustc.
            let sysroot = Command::new(&rustc)
                .args(["--print", "sysroot"])
                .output()
                .ok()
                .filter(|o| o.status.success())
                .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
            let src = sysroot.map(|s| s.join("lib/rustlib/src/rust/library/Cargo.lock"));
            match src {
                Some(p) if p.is_file() => {}
                Some(p) => missing.push(format!("{} (rust-web-src)", p.display())),
                None => missing.push(format!("the sysroot of {}", rustc.display())),
            }
        } else {
            missing.push(format!("{} (rustc-web)", rustc.display()));
        }
        for t in [LINKER, STRIP] {
            if !runs(OsStr::new(t)) {
                missing.push(format!("{t} (gcc-mingw-w64-x86-64)"));
            }
        }
        if !missing.is_empty() {
            return Err(format!(
                "--windows needs the Windows cross tools; missing: {}. Install the Debian \
                 packages: apt-get install {DEBIAN_PACKAGES} (the paths can be overridden \
                 with HILLMUSCLE_WINDOWS_CARGO / HILLMUSCLE_WINDOWS_RUSTC)",
                missing.join(", ")
            ));
        }
        Ok(Tools {
            cargo,
            rustc,
            epoch,
        })
    }

    /// `<root>/target/windows`: the cross build's own target directory.
    fn target_dir(root: &Path) -> PathBuf {
        root.join("target/windows")
    }

    /// Cross-builds the cdylibs of `packages` (with `env` set for the build scripts).
    pub fn build(
        &self,
        root: &Path,
        debug: bool,
        packages: &[&str],
        env: &[(&str, &OsStr)],
    ) -> Result<()> {
        let mut cmd = Command::new(&self.cargo);
        cmd.current_dir(root)
            .args(["build", "--lib", "--target", TARGET])
            .arg("-Zbuild-std=std,panic_unwind")
            .arg("--target-dir")
            .arg(Self::target_dir(root))
            .env("RUSTC", &self.rustc)
            // Only for -Zbuild-std (unstable): see the module documentation.
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", LINKER)
            // No link time in the PE header (strip sets it, see `dll`).
            .env(
                "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS",
                "-C link-arg=-Wl,--no-insert-timestamp",
            )
            // The outer `cargo run` may come from rustup; this build is Debian's.
            .env_remove("RUSTUP_TOOLCHAIN");
        if !debug {
            cmd.arg("--release");
        }
        for p in packages {
            cmd.args(["-p", p]);
        }
        for (k, v) in env {
            cmd.env(k, v);
        }
        eprintln!("package: running {cmd:?} (Windows DLLs)");
        let status = cmd
            .status()
            .map_err(|e| format!("cannot run {}: {e}", self.cargo.display()))?;
        if !status.success() {
            return Err(format!(
                "the Windows build ({TARGET}) of {} failed ({status})",
                packages.join(", ")
            ));
        }
        Ok(())
    }

    /// Strips the built `<stem>.dll` into `target/windows/fmu-bin/<id>.dll` and
    /// returns its bytes. strip writes a new PE time stamp, SOURCE_DATE_EPOCH if set:
    /// the FMUs' timestamp, so the same build gives the same bytes.
    pub fn dll(&self, root: &Path, debug: bool, stem: &str, id: &str) -> Result<Vec<u8>> {
        let dir = Self::target_dir(root);
        let built = dir
            .join(TARGET)
            .join(if debug { "debug" } else { "release" })
            .join(format!("{stem}.dll"));
        if !built.is_file() {
            return Err(format!(
                "{}: no such file (run without --no-build to build it)",
                built.display()
            ));
        }
        let bin = dir.join("fmu-bin");
        std::fs::create_dir_all(&bin).map_err(|e| format!("{}: {e}", bin.display()))?;
        let stripped = bin.join(format!("{id}.dll"));
        let status = Command::new(STRIP)
            .env("SOURCE_DATE_EPOCH", self.epoch.to_string())
            .arg("-o")
            .arg(&stripped)
            .arg(&built)
            .status()
            .map_err(|e| format!("cannot run {STRIP}: {e}"))?;
        if !status.success() {
            return Err(format!("{STRIP} {} failed ({status})", built.display()));
        }
        std::fs::read(&stripped).map_err(|e| format!("{}: {e}", stripped.display()))
    }
}
