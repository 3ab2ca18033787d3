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

impl Kind for Float64 {
    type C = f64;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [f64],
    ) -> CallResult {
        inst.get_f64(func, vrs, out)
    }
    fn set<M: Model>(inst: &mut Instance<M>, func: &str, vrs: &[u32], vals: &[f64]) -> CallResult {
        inst.set_f64(func, vrs, vals)
    }
}

impl Kind for Fmi2Integer {
    type C = c_int;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [c_int],
    ) -> CallResult {
        get_narrow(
            inst,
            func,
            &[VarType::Int32, VarType::Enumeration],
            vrs,
            out,
        )
    }
    fn set<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        vals: &[c_int],
    ) -> CallResult {
        inst.set_int(func, vrs, &widen(vals))
    }
}

impl Kind for Fmi2Boolean {
    type C = c_int;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [c_int],
    ) -> CallResult {
        for (v, o) in vrs.iter().zip(out.iter_mut()) {
            let mut x = [false];
            inst.get_bool(func, std::slice::from_ref(v), &mut x)?;
            *o = c_int::from(x[0]);
        }
        Ok(())
    }
    fn set<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        vals: &[c_int],
    ) -> CallResult {
        let bools: Vec<bool> = vals.iter().map(|v| *v != 0).collect();
        inst.set_bool(func, vrs, &bools)
    }
}

impl Kind for Int64 {
    type C = i64;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [i64],
    ) -> CallResult {
        inst.get_int(func, &[VarType::Enumeration], vrs, out)
    }
    fn set<M: Model>(inst: &mut Instance<M>, func: &str, vrs: &[u32], vals: &[i64]) -> CallResult {
        inst.set_int_of(func, &[VarType::Enumeration], vrs, vals)
    }
}

impl Kind for Int32 {
    type C = i32;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [i32],
    ) -> CallResult {
        get_narrow(inst, func, &[VarType::Int32], vrs, out)
    }
    fn set<M: Model>(inst: &mut Instance<M>, func: &str, vrs: &[u32], vals: &[i32]) -> CallResult {
        inst.set_int_of(func, &[VarType::Int32], vrs, &widen(vals))
    }
}

impl Kind for Boolean {
    type C = bool;
    fn get<M: Model>(
        inst: &mut Instance<M>,
        func: &str,
        vrs: &[u32],
        out: &mut [bool],
    ) -> CallResult {
        inst.get_bool(func, vrs, out)
    }
    fn set<M: Model>(inst: &mut Instance<M>, func: &str, vrs: &[u32], vals: &[bool]) -> CallResult {
        inst.set_bool(func, vrs, vals)
    }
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

/// A typed get: `nvr` value references at `vr`, room for `n` values at `values`.
///
/// # Safety
/// `c` as for [`call`]; `vr` and `values` NULL or valid for `nvr` and `n` elements.
pub(crate) unsafe fn get<M: Model, K: Kind>(
    c: *mut c_void,
    func: &'static str,
    vrs: (*const u32, usize),
    (values, n): (*mut K::C, usize),
    names: ArgNames,
) -> Status {
    access::<M>(c, func, vrs, n, names, |inst, vrs| {
        // SAFETY: by the caller's contract values has room for n values.
        let out = unsafe { slice_mut(values, n, names.1)? };
        K::get(inst, func, vrs, out)
    })
}

/// A typed set: `nvr` value references at `vr`, `n` values at `values`.
///
/// # Safety
/// As [`get`].
pub(crate) unsafe fn set<M: Model, K: Kind>(
    c: *mut c_void,
    func: &'static str,
    vrs: (*const u32, usize),
    (values, n): (*const K::C, usize),
    names: ArgNames,
) -> Status {
    access::<M>(c, func, vrs, n, names, |inst, vrs| {
        // SAFETY: by the caller's contract values holds n values.
        let vals = unsafe { slice(values, n, names.1)? };
        K::set(inst, func, vrs, vals)
    })
}
