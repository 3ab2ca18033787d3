//! Shared helpers at the C boundary: turning raw pointers into checked Rust values
//! and running a call on an instance inside `catch_unwind`.

use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::instance::{CallResult, FmiVersion, Instance, Phase, Refusal};
use crate::{Model, Status};

/// Borrows `n` elements at `ptr`; NULL is accepted only for `n == 0`.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` initialised elements valid for the call.
pub(crate) unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Refusal::error(format!(
            "{what} is NULL but {n} elements were announced"
        )));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid for n elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable counterpart of [`slice`].
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` writable elements valid for the call.
pub(crate) unsafe fn slice_mut<'a, T>(
    ptr: *mut T,
    n: usize,
    what: &str,
) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Refusal::error(format!(
            "{what} is NULL but {n} elements were announced"
        )));
    }
    // SAFETY: non-NULL and, by the caller's contract, valid and exclusive for n elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Reads a C string; NULL or invalid UTF-8 is an error naming `what`.
///
/// # Safety
/// If non-NULL, `ptr` must be a NUL-terminated string valid for the call.
pub(crate) unsafe fn c_str<'a>(ptr: *const c_char, what: &str) -> CallResult<&'a str> {
    if ptr.is_null() {
        return Err(Refusal::error(format!("{what} is NULL")));
    }
    // SAFETY: non-NULL NUL-terminated string by the caller's contract.
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|_| Refusal::error(format!("{what} is not valid UTF-8")))
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}

/// Runs `body` on the instance behind `ptr`: checks the pointer, refuses calls on a
/// poisoned instance, catches panics, logs refusals, and maps the result to a status.
///
/// # Safety
/// `ptr` must be NULL or a pointer returned by this crate's instantiate function for
/// model `M` and not yet freed.
pub(crate) unsafe fn call<M: Model>(
    ptr: *mut c_void,
    func: &'static str,
    body: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Status {
    if ptr.is_null() {
        return Status::Error;
    }
    // SAFETY: by the contract above ptr is a live Box<Instance<M>> from instantiate;
    // the magic check below catches the most common misuse (freed/foreign pointers).
    let inst = unsafe { &mut *(ptr as *mut Instance<M>) };
    if !inst.is_valid() {
        return Status::Error;
    }
    if inst.phase == Phase::Poisoned && !func.ends_with("Reset") {
        let msg = format!(
            "{func}: refused, the instance had an internal error; call Reset or FreeInstance"
        );
        inst.log.error(Status::Error, &msg);
        return Status::Error;
    }
    inst.call_logged = false;
    let result = catch_unwind(AssertUnwindSafe(|| body(inst)));
    // Calls with arguments log them themselves (Instance::log_call); the rest by name.
    if !inst.call_logged && inst.log.enabled_name("logCalls") {
        inst.log.log_name(Status::Ok, "logCalls", func);
    }
    match result {
        Ok(Ok(())) => Status::Ok,
        Ok(Err(refusal)) => {
            inst.log.error(refusal.status, &refusal.message);
            refusal.status
        }
        Err(payload) => {
            let msg = format!(
                "{func}: internal error (panic: {}); instance poisoned",
                panic_message(&*payload)
            );
            inst.phase = Phase::Poisoned;
            inst.log.error(Status::Error, &msg);
            Status::Error
        }
    }
}

/// The calls that only run the instance method of their phase change, named after
/// the function: `fmi2Terminate: terminate` is `fmi2Terminate::<M>(c)` running
/// `inst.terminate("fmi2Terminate")` through [`call`].
macro_rules! mode_calls {
    ($c:ty => $status:ty; $($name:ident: $method:ident;)*) => {$(
        pub unsafe fn $name<M: Model>(c: $c) -> $status {
            st(call::<M>(c, stringify!($name), |inst| inst.$method(stringify!($name))))
        }
    )*};
}
pub(crate) use mode_calls;

/// Runs a body that needs no instance (e.g. instantiate) inside `catch_unwind`.
pub(crate) fn guard<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

/// `fmi*FreeInstance`: a live instance of `version` is invalidated and dropped;
/// anything else (NULL, a freed or foreign pointer) is ignored.
///
/// # Safety
/// `c` NULL or a pointer returned by this crate's instantiate function for `M`.
pub(crate) unsafe fn free_instance<M: Model>(c: *mut c_void, version: FmiVersion) {
    guard((), || {
        if c.is_null() {
            return;
        }
        // SAFETY: c came from instantiate (Box::into_raw); checked by magic before
        // taking ownership back, so a double free of a still-mapped block is refused.
        let inst = unsafe { &mut *(c as *mut Instance<M>) };
        if !inst.is_valid() || inst.version != version {
            return;
        }
        inst.invalidate();
        // SAFETY: unique owner; the pointer is not used after this.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    })
}

/// `fmi*SetDebugLogging` with `n` category names at `categories`.
///
/// # Safety
/// As [`call`]; `categories` NULL or `n` NUL-terminated strings.
pub(crate) unsafe fn set_debug_logging<M: Model>(
    c: *mut c_void,
    func: &'static str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    call::<M>(c, func, |inst| {
        // SAFETY: importer passes n category strings.
        let ptrs = unsafe { slice(categories, n, "categories") }?;
        let mut names = Vec::with_capacity(n);
        for p in ptrs {
            // SAFETY: each entry is a NUL-terminated string.
            names.push(unsafe { c_str(*p, "category") }?);
        }
        inst.set_debug_logging(func, on, &names)
    })
}

/// The calls that fill `n` values (continuous states, derivatives, nominals) through
/// [`fill_f64`]: `name: "what" => method;`, `what` naming the array in errors.
macro_rules! fill_calls {
    ($c:ty => $status:ty; $($name:ident: $what:literal => $method:ident;)*) => {$(
        pub unsafe fn $name<M: Model>(c: $c, x: *mut f64, n: usize) -> $status {
            st(fill_f64::<M>(c, stringify!($name), $what, x, n, Instance::$method))
        }
    )*};
}
pub(crate) use fill_calls;

/// A call that fills `n` values at `ptr` (continuous states, derivatives, nominals):
/// the slice checked, then `body` on the instance.
///
/// # Safety
/// As [`call`]; if non-NULL, `ptr` must point to `n` writable values.
pub(crate) unsafe fn fill_f64<M: Model>(
    c: *mut c_void,
    func: &'static str,
    what: &'static str,
    ptr: *mut f64,
    n: usize,
    body: fn(&mut Instance<M>, &str, &mut [f64]) -> CallResult,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, func, |inst| {
            // SAFETY: the importer passes room for n values.
            let out = slice_mut(ptr, n, what)?;
            body(inst, func, out)
        })
    }
}

/// The folder of an FMI 2 `fmuResourceLocation` (a `file:` URI, RFC 3986: `file:///p`,
/// `file:/p`, `file://host/p` with host `localhost` or empty, percent-encoded octets;
/// Windows `file:///C:/p`); None for any other scheme.
pub(crate) fn uri_to_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = match rest.strip_prefix("//") {
        Some(r) => {
            let (host, path) = r.split_at(r.find('/').unwrap_or(r.len()));
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return None;
            }
            path
        }
        None => rest,
    };
    let mut bytes = Vec::with_capacity(rest.len());
    let mut it = rest.bytes();
    while let Some(b) = it.next() {
        if b == b'%' {
            let hex = [it.next()?, it.next()?];
            let v = u8::from_str_radix(std::str::from_utf8(&hex).ok()?, 16).ok()?;
            bytes.push(v);
        } else {
            bytes.push(b);
        }
    }
    let mut path = String::from_utf8(bytes).ok()?;
    // file:///C:/dir -> C:/dir on Windows
    if cfg!(windows) && path.len() > 2 && path.as_bytes()[2] == b':' {
        path.remove(0);
    }
    Some(std::path::PathBuf::from(path))
}

#[cfg(test)]
mod uri_tests {
    use super::uri_to_path;
    use std::path::PathBuf;

    #[test]
    fn file_uris() {
        for (uri, path) in [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file:/tmp/x", "/tmp/x"),
            ("file://localhost/tmp/x/", "/tmp/x/"),
        ] {
            assert_eq!(uri_to_path(uri), Some(PathBuf::from(path)), "{uri}");
        }
        for uri in [
            "http://x/y",
            "file://server/share",
            "file:///bad%zz",
            "/tmp/x",
        ] {
            assert_eq!(uri_to_path(uri), None, "{uri}");
        }
    }
}
