//! `--windows`: the Windows x86-64 DLLs of the FMUs, cross-built on Linux for
//! `x86_64-pc-windows-gnu` and linked by MinGW-w64's gcc (`gcc-mingw-w64-x86-64`).
//!
//! Two routes to the target's standard library, chosen by [`Tools::find`]:
//!
//! - **rustup** (preferred): the project's own toolchain, when its prebuilt
//!   `x86_64-pc-windows-gnu` standard library is installed
//!   (`rustup target add x86_64-pc-windows-gnu`). Stable, nothing unstable.
//! - **debian**: otherwise Debian's Rust 1.96 (`rustc-web`, `cargo-web`), compiling the
//!   standard library from its sources (`rust-web-src`) with `-Zbuild-std`. Debian's
//!   prebuilt one (`libstd-rust-dev-windows`, bookworm) is Rust 1.63, too old for this
//!   workspace. `-Zbuild-std` is an unstable cargo flag, hence `RUSTC_BOOTSTRAP=1` on
//!   that one cargo invocation (nothing else; the models use no unstable feature).
//!
//! `HILLMUSCLE_WINDOWS_RUST=rustup|debian` forces a route; `HILLMUSCLE_WINDOWS_CARGO` /
//! `HILLMUSCLE_WINDOWS_RUSTC` (Debian's `/usr/bin/cargo`, `/usr/bin/rustc` by default)
//! name the debian route's compiler. Each route has its own target directory
//! (`target/windows/<route>`), so the Linux build cache stays valid and the routes do not
//! rebuild each other, and the linker is passed by environment, so no `.cargo/config`
//! changes the normal build. Each DLL is stripped (`x86_64-w64-mingw32-strip`) into
//! `target/windows/fmu-bin/<Id>.dll` before it is zipped, its PE time stamp the FMUs'
//! timestamp (the linker writes none), so the same build gives the same bytes.
//! docs/windows.md has the numbers and the test under wine.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::Result;

/// The Rust target of the DLLs.
pub const TARGET: &str = "x86_64-pc-windows-gnu";

/// The Debian packages of the debian route (named in the error when one is missing).
pub const DEBIAN_PACKAGES: &str = "rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64";

const LINKER: &str = "x86_64-w64-mingw32-gcc";
const STRIP: &str = "x86_64-w64-mingw32-strip";

/// Where the target's standard library comes from.
enum Route {
    /// The project's toolchain with rustup's prebuilt standard library.
    Rustup,
    /// Debian's compiler building the standard library from its sources.
    Debian { cargo: PathBuf, rustc: PathBuf },
}

/// The cross tools, found by [`Tools::find`].
pub struct Tools {
    route: Route,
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

/// The first line of `program args` if it succeeds.
fn output(program: &OsStr, args: &[&str]) -> Option<String> {
    Command::new(program)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// The compiler the project's cargo uses (`RUSTC`, else `rustc`: under rustup the
/// proxy of the toolchain `cargo run` runs with).
fn project_rustc() -> PathBuf {
    std::env::var_os("RUSTC")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("rustc"))
}

/// Whether the project's compiler has the target's prebuilt standard library.
fn rustup_has_target() -> bool {
    let libdir = output(
        project_rustc().as_os_str(),
        &["--print", "target-libdir", "--target", TARGET],
    );
    let Some(dir) = libdir.and_then(|d| std::fs::read_dir(d).ok()) else {
        return false;
    };
    dir.flatten().any(|e| {
        let name = e.file_name().to_string_lossy().into_owned();
        name.starts_with("libstd-") && name.ends_with(".rlib")
    })
}

/// The debian route's tools, or what is missing of them.
fn debian_route(missing: &mut Vec<String>) -> Option<Route> {
    let cargo = tool("HILLMUSCLE_WINDOWS_CARGO", "/usr/bin/cargo");
    let rustc = tool("HILLMUSCLE_WINDOWS_RUSTC", "/usr/bin/rustc");
    let before = missing.len();
    if !runs(cargo.as_os_str()) {
        missing.push(format!("{} (cargo-web)", cargo.display()));
    }
    if runs(rustc.as_os_str()) {
        // -Zbuild-std needs the standard library's sources of exactly this rustc.
        let sysroot = output(rustc.as_os_str(), &["--print", "sysroot"]).map(PathBuf::from);
        match sysroot.map(|s| s.join("lib/rustlib/src/rust/library/Cargo.lock")) {
            Some(p) if p.is_file() => {}
            Some(p) => missing.push(format!("{} (rust-web-src)", p.display())),
            None => missing.push(format!("the sysroot of {}", rustc.display())),
        }
    } else {
        missing.push(format!("{} (rustc-web)", rustc.display()));
    }
    (missing.len() == before).then_some(Route::Debian { cargo, rustc })
}

impl Tools {
    /// Picks the route and checks that every tool is there; the error lists what is
    /// missing and the Debian packages to install. `epoch` (seconds since 1970)
    /// becomes the DLLs' PE time stamp.
    pub fn find(epoch: i64) -> Result<Tools> {
        let mut missing = Vec::new();
        for t in [LINKER, STRIP] {
            if !runs(OsStr::new(t)) {
                missing.push(format!("{t} (gcc-mingw-w64-x86-64)"));
            }
        }
        let explicit_debian = std::env::var_os("HILLMUSCLE_WINDOWS_CARGO").is_some()
            || std::env::var_os("HILLMUSCLE_WINDOWS_RUSTC").is_some();
        let forced = std::env::var("HILLMUSCLE_WINDOWS_RUST").ok();
        let route = match forced.as_deref() {
            Some("rustup") => {
                if !rustup_has_target() {
                    missing.push(format!(
                        "the {TARGET} standard library of {} (rustup target add {TARGET})",
                        project_rustc().display()
                    ));
                }
                Some(Route::Rustup)
            }
            Some("debian") => debian_route(&mut missing),
            Some(other) => {
                return Err(format!(
                    "HILLMUSCLE_WINDOWS_RUST={other}: expected rustup or debian"
                ))
            }
            None if !explicit_debian && rustup_has_target() => Some(Route::Rustup),
            None => debian_route(&mut missing),
        };
        match route {
            Some(route) if missing.is_empty() => Ok(Tools { route, epoch }),
            _ => Err(format!(
                "--windows needs the Windows cross tools; missing: {}. Install the Debian \
                 packages: apt-get install {DEBIAN_PACKAGES} (or, instead of the first three, \
                 `rustup target add {TARGET}` where rustup can download it)",
                missing.join(", ")
            )),
        }
    }

    /// The route's name, for messages.
    pub fn route(&self) -> &'static str {
        match self.route {
            Route::Rustup => "rustup",
            Route::Debian { .. } => "debian",
        }
    }

    /// `<root>/target/windows/<route>`: the cross build's own target directory.
    fn target_dir(&self, root: &Path) -> PathBuf {
        root.join("target/windows").join(self.route())
    }

    /// Cross-builds the cdylibs of `packages` (with `env` set for the build scripts).
    pub fn build(
        &self,
        root: &Path,
        debug: bool,
        packages: &[&str],
        env: &[(&str, &OsStr)],
    ) -> Result<()> {
        let mut cmd = match &self.route {
            Route::Rustup => Command::new(super::cargo()),
            Route::Debian { cargo, rustc } => {
                let mut cmd = Command::new(cargo);
                cmd.env("RUSTC", rustc)
                    // Only for -Zbuild-std (unstable): see the module documentation.
                    .env("RUSTC_BOOTSTRAP", "1")
                    // The outer `cargo run` may come from rustup; this build is Debian's.
                    .env_remove("RUSTUP_TOOLCHAIN");
                cmd
            }
        };
        cmd.current_dir(root)
            .args(["build", "--lib", "--target", TARGET])
            .arg("--target-dir")
            .arg(self.target_dir(root))
            .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", LINKER)
            // No link time in the PE header (strip sets it, see `dll`).
            .env(
                "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS",
                "-C link-arg=-Wl,--no-insert-timestamp",
            );
        if let Route::Debian { .. } = self.route {
            cmd.arg("-Zbuild-std=std,panic_unwind");
        }
        if !debug {
            cmd.arg("--release");
        }
        for p in packages {
            cmd.args(["-p", p]);
        }
        for (k, v) in env {
            cmd.env(k, v);
        }
        eprintln!(
            "package: running {cmd:?} (Windows DLLs, {} route)",
            self.route()
        );
        let status = cmd
            .status()
            .map_err(|e| format!("cannot run {:?}: {e}", cmd.get_program()))?;
        if !status.success() {
            return Err(format!(
                "the Windows build ({TARGET}, {} route) of {} failed ({status})",
                self.route(),
                packages.join(", ")
            ));
        }
        Ok(())
    }

    /// Strips the built `<stem>.dll` into `target/windows/fmu-bin/<id>.dll` and
    /// returns its bytes. strip writes a new PE time stamp, SOURCE_DATE_EPOCH if set:
    /// the FMUs' timestamp, so the same build gives the same bytes.
    pub fn dll(&self, root: &Path, debug: bool, stem: &str, id: &str) -> Result<Vec<u8>> {
        let built = self
            .target_dir(root)
            .join(TARGET)
            .join(if debug { "debug" } else { "release" })
            .join(format!("{stem}.dll"));
        if !built.is_file() {
            return Err(format!(
                "{}: no such file (run without --no-build to build it)",
                built.display()
            ));
        }
        let bin = root.join("target/windows/fmu-bin");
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
