//! The typed get/set functions of both C APIs through one path: a value kind says
//! which C type carries it and which variable types it reaches; [`get`] and [`set`]
//! check the arguments and run it on the instance.

use std::ffi::{c_int, c_void};

use crate::ffi::{call, slice, slice_mut};
use crate::instance::{CallResult, Instance, Refusal};
use crate::{Model, Status, VarType};

/// The argument names in error messages: (value references, values).
pub(crate) type ArgNames = (&'static str, &'static str);
pub(crate) const FMI2_ARGS: ArgNames = ("vr", "value");
pub(crate) const FMI3_ARGS: ArgNames = ("valueReferences", "values");

/// A kind of value of the typed get/set functions.
pub(crate) trait Kind {
    /// The C type of one value.
    type C: Copy;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [Self::C],
    ) -> CallResult;
    fn set<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        vals: &[Self::C],
    ) -> CallResult;
}

/// fmi2Real, fmi3Float64.
pub(crate) struct Float64;
/// fmi2Integer: Int32 and Enumeration variables.
pub(crate) struct Fmi2Integer;
/// fmi2Boolean (a C int).
pub(crate) struct Fmi2Boolean;
/// fmi3Int64: FMI 3 enumerations travel as Int64.
pub(crate) struct Int64;
/// fmi3Int32.
pub(crate) struct Int32;
/// fmi3Boolean (a C bool).
pub(crate) struct Boolean;

/// Reads 32-bit integers value by value (the instance reads 64-bit ones).
fn get_narrow<M: Model>(
    inst: &mut Instance<M>,
    func: &str,
    types: &[VarType],
    vrs: &[u32],
    out: &mut [i32],
) -> CallResult {
    for (v, o) in vrs.iter().zip(out.iter_mut()) {
        let mut x = [0i64];
        inst.get_int(func, types, std::slice::from_ref(v), &mut x)?;
        *o = x[0] as i32;
    }
    Ok(())
}

fn widen(vals: &[i32]) -> Vec<i64> {
    vals.iter().map(|v| i64::from(*v)).collect()
}

/// `impl Kind` for a value kind: its C type, then the get and set on the instance as
/// closures of (instance, function name, value references, values).
macro_rules! kind {
    ($(
        $kind:ty, $c:ty,
        get: |$gi:ident, $gf:ident, $gv:ident, $go:ident| $get:expr,
        set: |$si:ident, $sf:ident, $sv:ident, $sx:ident| $set:expr;
    )*) => {$(
        impl Kind for $kind {
            type C = $c;
            fn get<M: Model>(
                $gi: &mut Instance<M>,
                $gf: &str,
                $gv: &[u32],
                $go: &mut [$c],
            ) -> CallResult {
                $get
            }
            fn set<M: Model>(
                $si: &mut Instance<M>,
                $sf: &str,
                $sv: &[u32],
                $sx: &[$c],
            ) -> CallResult {
                $set
            }
        }
    )*};
}

kind! {
    Float64, f64,
    get: |inst, func, vrs, out| inst.get_f64(func, vrs, out),
    set: |inst, func, vrs, vals| inst.set_f64(func, vrs, vals);
    Fmi2Integer, c_int,
    get: |inst, func, vrs, out| {
        get_narrow(inst, func, &[VarType::Int32, VarType::Enumeration], vrs, out)
    },
    set: |inst, func, vrs, vals| inst.set_int(func, vrs, &widen(vals));
    Fmi2Boolean, c_int,
    get: |inst, func, vrs, out| {
        for (v, o) in vrs.iter().zip(out.iter_mut()) {
            let mut x = [false];
            inst.get_bool(func, std::slice::from_ref(v), &mut x)?;
            *o = c_int::from(x[0]);
        }
        Ok(())
    },
    set: |inst, func, vrs, vals| {
        let bools: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
        inst.set_bool(func, vrs, &bools)
    };
    Int64, i64,
    get: |inst, func, vrs, out| inst.get_int(func, &[VarType::Enumeration], vrs, out),
    set: |inst, func, vrs, vals| inst.set_int_of(func, &[VarType::Enumeration], vrs, vals);
    Int32, i32,
    get: |inst, func, vrs, out| get_narrow(inst, func, &[VarType::Int32], vrs, out),
    set: |inst, func, vrs, vals| inst.set_int_of(func, &[VarType::Int32], vrs, &widen(vals));
    Boolean, bool,
    get: |inst, func, vrs, out| inst.get_bool(func, vrs, out),
    set: |inst, func, vrs, vals| inst.set_bool(func, vrs, vals);
}

/// FMI 3 passes the number of values beside that of the value references; with
/// scalar variables only they must be equal (FMI 2 passes `n_values = nvr`).
pub(crate) fn check_counts(func: &str, nvr: usize, n_values: usize) -> CallResult {
    if nvr == n_values {
        Ok(())
    } else {
        Err(Refusal::error(format!(
            "{func}: nValues = {n_values} but nValueReferences = {nvr} (this FMU has scalar variables only)"
        )))
    }
}

/// Runs `body` on the instance with the `nvr` value references at `vr`, after the
/// counts are checked.
///
/// # Safety
/// `c` as for [`call`]; `vr` NULL or valid for `nvr` elements.
unsafe fn access<M: Model>(
    c: *mut c_void,
    func: &'static str,
    (vr, nvr): (*const u32, usize),
    n: usize,
    names: ArgNames,
    body: impl FnOnce(&mut Instance<M>, &[u32]) -> CallResult,
) -> Status {
    call::<M>(c, func, |inst| {
        check_counts(func, nvr, n)?;
        // SAFETY: by the caller's contract vr holds nvr value references.
        let vrs = unsafe { slice(vr, nvr, names.0)? };
        body(inst, vrs)
    })
}

/// The typed get and set: `nvr` value references at `vr`, `n` values at `values` (room
/// for them, for a get).
macro_rules! get_and_set {
    ($($(#[$doc:meta])* $name:ident($ptr:ty): $slice:ident;)*) => {$(
        $(#[$doc])*
        pub(crate) unsafe fn $name<M: Model, K: Kind>(
            c: *mut c_void,
            func: &'static str,
            vrs: (*const u32, usize),
            (values, n): ($ptr, usize),
            names: ArgNames,
        ) -> Status {
            access::<M>(c, func, vrs, n, names, |inst, vrs| {
                // SAFETY: by the caller's contract values holds (has room for) n values.
                let values = unsafe { $slice(values, n, names.1)? };
                K::$name(inst, func, vrs, values)
            })
        }
    )*};
}

get_and_set! {
    /// A typed get.
    ///
    /// # Safety
    /// `c` as for [`call`]; `vr` and `values` NULL or valid for `nvr` and `n` elements.
    get(*mut K::C): slice_mut;
    /// A typed set.
    ///
    /// # Safety
    /// As [`get`].
    set(*const K::C): slice;
}
