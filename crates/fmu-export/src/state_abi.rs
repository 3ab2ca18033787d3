//! The FMU-state functions, identical in FMI 2.0 and FMI 3.0 up to their names
//! (`fmi2GetFMUstate` / `fmi3GetFMUState`, ...): written once, called by `fmi2.rs` and
//! `fmi3.rs` with the function name for the messages.

use std::ffi::c_void;

use crate::ffi::{call, slice, slice_mut};
use crate::instance::{CallResult, Instance, Refusal, Snapshot};
use crate::{Model, Status};

/// Checks a state pointer handed back by the importer.
///
/// # Safety
/// `s` must be NULL or a state returned by this crate for model `M`.
unsafe fn snapshot_ref<'a, M: Model>(
    s: *mut c_void,
    func: &str,
) -> CallResult<&'a mut Snapshot<M>> {
    if s.is_null() {
        return Err(Refusal::error(format!("{func}: FMU state is NULL")));
    }
    // SAFETY: non-NULL states come from get_state/deserialize below (Box::into_raw).
    let snap = unsafe { &mut *(s as *mut Snapshot<M>) };
    if snap.is_valid() {
        Ok(snap)
    } else {
        Err(Refusal::error(format!(
            "{func}: FMU state is not a live state of this FMU"
        )))
    }
}

/// The importer's state variable `*state`; NULL `state` is refused.
///
/// # Safety
/// `state` NULL or pointing to the importer's state variable.
unsafe fn state_slot<'a>(state: *mut *mut c_void, func: &str) -> CallResult<&'a mut *mut c_void> {
    if state.is_null() {
        return Err(Refusal::error(format!(
            "{func}: pointer to the FMU state is NULL"
        )));
    }
    // SAFETY: state points to an FMU-state variable of the importer.
    Ok(unsafe { &mut *state })
}

/// [`call`] with the checked state `state` of model `M` (set, size and serialise).
///
/// # Safety
/// As [`call`]; `state` NULL or a state of this FMU.
unsafe fn call_on_state<M: Model>(
    c: *mut c_void,
    state: *mut c_void,
    func: &'static str,
    body: impl FnOnce(&mut Instance<M>, &mut Snapshot<M>) -> CallResult,
) -> Status {
    call::<M>(c, func, |inst| {
        // SAFETY: see snapshot_ref.
        let snap = unsafe { snapshot_ref::<M>(state, func) }?;
        body(inst, snap)
    })
}

/// `fmi*GetFMUState`: a new state if `*state` is NULL, else overwritten in place.
///
/// # Safety
/// `c` as for [`call`]; `state` NULL or pointing to the importer's state variable.
pub(crate) unsafe fn get_state<M: Model>(
    c: *mut c_void,
    state: *mut *mut c_void,
    func: &'static str,
) -> Status {
    call::<M>(c, func, |inst| {
        // SAFETY: as this function.
        let slot = unsafe { state_slot(state, func) }?;
        if slot.is_null() {
            let snap = inst.snapshot(func)?;
            *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
            Ok(())
        } else {
            // SAFETY: a previously returned state, reused without allocation.
            let snap = unsafe { snapshot_ref::<M>(*slot, func) }?;
            inst.snapshot_into(func, snap)
        }
    })
}

/// `fmi*SetFMUState`.
///
/// # Safety
/// As [`get_state`]; `state` NULL or a state of this FMU.
pub(crate) unsafe fn set_state<M: Model>(
    c: *mut c_void,
    state: *mut c_void,
    func: &'static str,
) -> Status {
    call_on_state::<M>(c, state, func, |inst, snap| inst.restore(func, snap))
}

/// `fmi*FreeFMUState`: frees `*state` and sets it to NULL (NULL is a no-op).
///
/// # Safety
/// As [`get_state`].
pub(crate) unsafe fn free_state<M: Model>(
    c: *mut c_void,
    state: *mut *mut c_void,
    func: &'static str,
) -> Status {
    call::<M>(c, func, |_| {
        if state.is_null() {
            return Ok(());
        }
        // SAFETY: state points to the importer's state variable.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            return Ok(());
        }
        // SAFETY: see snapshot_ref; ownership returns to Rust exactly once, and the
        // invalidated magic makes a second free of the same pointer an Error.
        let snap = unsafe { snapshot_ref::<M>(*slot, func) }?;
        snap.invalidate();
        drop(unsafe { Box::from_raw(*slot as *mut Snapshot<M>) });
        *slot = std::ptr::null_mut();
        Ok(())
    })
}

/// `fmi*SerializedFMUStateSize`.
///
/// # Safety
/// As [`set_state`]; `size` NULL or writable.
pub(crate) unsafe fn serialized_size<M: Model>(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
    func: &'static str,
) -> Status {
    call_on_state::<M>(c, state, func, |_, snap| {
        if size.is_null() {
            return Err(Refusal::error(format!("{func}: size is NULL")));
        }
        // SAFETY: size points to a size_t of the importer.
        unsafe { *size = Instance::<M>::serialized_len(snap) };
        Ok(())
    })
}

/// `fmi*SerializeFMUState`: refuses a buffer smaller than the serialised state.
///
/// # Safety
/// As [`set_state`]; `bytes` NULL or `size` writable bytes.
pub(crate) unsafe fn serialize<M: Model>(
    c: *mut c_void,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
    func: &'static str,
) -> Status {
    call_on_state::<M>(c, state, func, |_, snap| {
        let data = Instance::<M>::serialize(snap);
        if size < data.len() {
            return Err(Refusal::error(format!(
                "{func}: buffer of {size} bytes is smaller than the {} bytes needed",
                data.len()
            )));
        }
        // SAFETY: the importer provides `size` >= data.len() writable bytes.
        let out = unsafe { slice_mut(bytes, data.len(), "serializedState") }?;
        out.copy_from_slice(&data);
        Ok(())
    })
}

/// `fmi*DeserializeFMUState`: checks the envelope and the payload before creating
/// (or overwriting) a state.
///
/// # Safety
/// As [`get_state`]; `bytes` NULL or `size` readable bytes.
pub(crate) unsafe fn deserialize<M: Model>(
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
    func: &'static str,
) -> Status {
    call::<M>(c, func, |inst| {
        // SAFETY: as this function.
        let slot = unsafe { state_slot(state, func) }?;
        // SAFETY: the importer provides `size` readable bytes.
        let data = unsafe { slice(bytes, size, "serializedState") }?;
        let snap = Instance::<M>::deserialize(data).map_err(|r| Refusal {
            status: r.status,
            message: format!("{func}: {}", r.message),
        })?;
        // Only a state of this instance's interface can be restored into it.
        if snap.interface() != inst.interface {
            return Err(Refusal::error(format!(
                "{func}: the serialised FMU state was taken from a {:?} instance, this instance is {:?}; nothing deserialised",
                snap.interface(),
                inst.interface
            )));
        }
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
        } else {
            // SAFETY: see snapshot_ref.
            let existing = unsafe { snapshot_ref::<M>(*slot, func) }?;
            *existing = snap;
        }
        Ok(())
    })
}
