//! The checks every argument passes before it is used: pointers (null,
//! alignment), handles (their type tag), buffers (pointer and length), strings
//! (NUL-terminated UTF-8). What cannot be checked from a pointer (that it points
//! to memory of the stated length that the caller owns) is the caller's part of
//! the contract, as in every C API.

use std::ffi::{c_char, CStr};
use std::mem::{align_of, size_of};

use crate::status::{CError, IcStatus};

/// A handle as it lives on the heap: a tag telling its type, then its value. The
/// C side only sees a pointer to an opaque struct; the tag lets every entry point
/// refuse a pointer to another handle type (or, best effort, to a freed one).
#[repr(C)]
pub(crate) struct Tagged<T> {
    tag: u64,
    pub(crate) value: T,
}

impl<T: Handle> Tagged<T> {
    /// `value` with its type's tag, for a handle that lives inside another one
    /// (a filter's report view).
    pub(crate) fn new(value: T) -> Self {
        Self { tag: T::TAG, value }
    }
}

/// The tag of a freed handle, written just before its memory is released.
const FREED: u64 = 0xDEAD_F4EE_DEAD_F4EE;

/// A Rust type behind an opaque C handle.
pub(crate) trait Handle: Sized {
    /// The tag of this handle type (distinct per type).
    const TAG: u64;
    /// The type's name in messages, as the C header spells it.
    const NAME: &'static str;
}

/// Moves `value` to the heap as a handle of its type and returns the pointer the C
/// side holds (cast to its opaque type `C`).
pub(crate) fn into_handle<T: Handle, C>(value: T) -> *mut C {
    Box::into_raw(Box::new(Tagged::new(value))).cast()
}

fn check_pointer<T>(pointer: *const T, what: &str) -> Result<(), CError> {
    if pointer.is_null() {
        return Err(CError::new(
            IcStatus::NullPointer,
            format!("{what} is a null pointer"),
        ));
    }
    if !(pointer as usize).is_multiple_of(align_of::<T>()) {
        return Err(CError::new(
            IcStatus::MisalignedPointer,
            format!(
                "{what} = {pointer:p} is not aligned to {} bytes",
                align_of::<T>()
            ),
        ));
    }
    Ok(())
}

fn check_handle<T: Handle>(pointer: *const Tagged<T>, what: &str) -> Result<(), CError> {
    check_pointer(pointer, what)?;
    // SAFETY: every handle of this crate is a `Tagged<_>`, whose tag is its first
    // field at offset 0 (repr(C)); reading it as a u64 is valid for any of them.
    let tag = unsafe { pointer.cast::<u64>().read() };
    if tag == T::TAG {
        return Ok(());
    }
    let why = if tag == FREED {
        "was already freed"
    } else {
        "is not one (another handle type, or not a handle)"
    };
    Err(CError::new(
        IcStatus::WrongHandle,
        format!("{what} must be an {} handle, and {why}", T::NAME),
    ))
}

/// The value behind a handle, shared.
///
/// # Safety
/// `pointer` is null, or points to at least 8 readable bytes (a handle of this
/// crate that is alive, or another object the checks then refuse).
pub(crate) unsafe fn handle_ref<'a, T: Handle, C>(
    pointer: *const C,
    what: &str,
) -> Result<&'a T, CError> {
    let pointer = pointer.cast::<Tagged<T>>();
    check_handle(pointer, what)?;
    // SAFETY: checked non-null, aligned and tagged as a live `Tagged<T>`.
    Ok(unsafe { &(*pointer).value })
}

/// The value behind a handle, exclusive (the caller does not use the handle from
/// another thread at the same time: the documented contract).
///
/// # Safety
/// As [`handle_ref`].
pub(crate) unsafe fn handle_mut<'a, T: Handle, C>(
    pointer: *mut C,
    what: &str,
) -> Result<&'a mut T, CError> {
    let pointer = pointer.cast::<Tagged<T>>();
    check_handle(pointer, what)?;
    // SAFETY: as in handle_ref.
    Ok(unsafe { &mut (*pointer).value })
}

/// Frees a handle; a null pointer is no handle and nothing happens.
///
/// # Safety
/// As [`handle_ref`]; the handle is not used afterwards.
pub(crate) unsafe fn free_handle<T: Handle, C>(pointer: *mut C, what: &str) -> Result<(), CError> {
    if pointer.is_null() {
        return Ok(());
    }
    let pointer = pointer.cast::<Tagged<T>>();
    check_handle(pointer, what)?;
    // SAFETY: a live handle made by `into_handle` with this type, owned by the
    // caller, who hands it back here.
    let mut boxed = unsafe { Box::from_raw(pointer) };
    boxed.tag = FREED;
    drop(boxed);
    Ok(())
}

/// Writes a new handle into an output argument, after checking it.
///
/// # Safety
/// `out` is null or points to a writable pointer.
pub(crate) unsafe fn write_out<T>(out: *mut T, what: &str, value: T) -> Result<(), CError> {
    check_pointer(out, what)?;
    // SAFETY: checked non-null and aligned; writable by the caller's contract.
    unsafe { out.write(value) };
    Ok(())
}

/// Checks an output argument before the work that fills it.
pub(crate) fn check_out<T>(out: *mut T, what: &str) -> Result<(), CError> {
    check_pointer(out, what)
}

fn check_length<T>(len: usize, what: &str) -> Result<(), CError> {
    if len
        .checked_mul(size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(CError::invalid(format!(
            "{what}: length {len} is larger than any buffer can be"
        )));
    }
    Ok(())
}

/// The buffer `(pointer, len)` as a slice; `len = 0` gives the empty slice
/// whatever the pointer.
///
/// # Safety
/// Unless null, `pointer` points to `len` initialised values that stay unchanged
/// during the call.
pub(crate) unsafe fn slice<'a, T>(
    pointer: *const T,
    len: usize,
    what: &str,
) -> Result<&'a [T], CError> {
    if len == 0 {
        return Ok(&[]);
    }
    check_pointer(pointer, what)?;
    check_length::<T>(len, what)?;
    // SAFETY: checked non-null, aligned and of a representable size; the caller
    // guarantees `len` valid values.
    Ok(unsafe { std::slice::from_raw_parts(pointer, len) })
}

/// The writable buffer `(pointer, len)` as a slice; `len = 0` gives the empty
/// slice.
///
/// # Safety
/// Unless null, `pointer` points to `len` writable values that nothing else reads
/// or writes during the call.
pub(crate) unsafe fn slice_mut<'a, T>(
    pointer: *mut T,
    len: usize,
    what: &str,
) -> Result<&'a mut [T], CError> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_pointer(pointer, what)?;
    check_length::<T>(len, what)?;
    // SAFETY: as in `slice`, and exclusive by the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(pointer, len) })
}

/// A buffer whose length must be `expected`.
///
/// # Safety
/// As [`slice`].
pub(crate) unsafe fn exact<'a, T>(
    pointer: *const T,
    len: usize,
    expected: usize,
    what: &str,
) -> Result<&'a [T], CError> {
    if len != expected {
        return Err(CError::dimension(what, expected, len));
    }
    // SAFETY: the caller's contract.
    unsafe { slice(pointer, len, what) }
}

/// A writable buffer whose length must be `expected`.
///
/// # Safety
/// As [`slice_mut`].
pub(crate) unsafe fn exact_mut<'a, T>(
    pointer: *mut T,
    len: usize,
    expected: usize,
    what: &str,
) -> Result<&'a mut [T], CError> {
    if len != expected {
        return Err(CError::dimension(what, expected, len));
    }
    // SAFETY: the caller's contract.
    unsafe { slice_mut(pointer, len, what) }
}

/// A NUL-terminated UTF-8 string.
///
/// # Safety
/// Unless null, `pointer` points to a NUL-terminated string.
pub(crate) unsafe fn string<'a>(pointer: *const c_char, what: &str) -> Result<&'a str, CError> {
    check_pointer(pointer, what)?;
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    let text = unsafe { CStr::from_ptr(pointer) };
    text.to_str()
        .map_err(|e| CError::invalid(format!("{what} is not UTF-8: {e}")))
}

/// Three coordinates, passed by value.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcVec3 {
    /// First coordinate.
    pub x: f64,
    /// Second coordinate.
    pub y: f64,
    /// Third coordinate.
    pub z: f64,
}

impl From<IcVec3> for [f64; 3] {
    fn from(v: IcVec3) -> Self {
        [v.x, v.y, v.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct A(u32);
    impl Handle for A {
        const TAG: u64 = 1;
        const NAME: &'static str = "A";
    }
    #[derive(Debug)]
    struct B;
    impl Handle for B {
        const TAG: u64 = 2;
        const NAME: &'static str = "B";
    }
    enum Opaque {}

    #[test]
    fn a_handle_of_another_type_is_refused_and_null_frees_nothing() {
        let a: *mut Opaque = into_handle(A(7));
        // SAFETY: a live handle.
        unsafe {
            assert_eq!(handle_ref::<A, _>(a, "a").unwrap().0, 7);
            let wrong = handle_ref::<B, _>(a, "a").unwrap_err();
            assert_eq!(wrong.status, IcStatus::WrongHandle);
            assert_eq!(
                wrong.message,
                "a must be an B handle, and is not one (another handle type, or not a handle)"
            );
            free_handle::<A, _>(a, "a").unwrap();
            free_handle::<A, Opaque>(std::ptr::null_mut(), "a").unwrap();
            let null = handle_ref::<A, Opaque>(std::ptr::null(), "filter").unwrap_err();
            assert_eq!(
                (null.status, null.message.as_str()),
                (IcStatus::NullPointer, "filter is a null pointer")
            );
        }
    }

    #[test]
    fn buffers_are_checked_for_null_alignment_and_length() {
        let values = [1.0_f64, 2.0, 3.0];
        // SAFETY: the pointers below are either valid or refused before use.
        unsafe {
            assert_eq!(slice(values.as_ptr(), 3, "x").unwrap(), &values);
            assert!(slice::<f64>(std::ptr::null(), 0, "x").unwrap().is_empty());
            assert_eq!(
                slice::<f64>(std::ptr::null(), 1, "x").unwrap_err().status,
                IcStatus::NullPointer
            );
            let misaligned = values.as_ptr().cast::<u8>().add(1).cast::<f64>();
            assert_eq!(
                slice(misaligned, 1, "x").unwrap_err().status,
                IcStatus::MisalignedPointer
            );
            let e = exact(values.as_ptr(), 3, 6, "x").unwrap_err();
            assert_eq!(
                (e.status, e.message.as_str()),
                (IcStatus::DimensionMismatch, "x: expected length 6, got 3")
            );
            assert_eq!(
                slice(values.as_ptr(), usize::MAX / 4, "x")
                    .unwrap_err()
                    .status,
                IcStatus::InvalidArgument
            );
        }
    }

    #[test]
    fn strings_must_be_utf8() {
        let good = c"panda_hand";
        let bad = [0xff_u8, 0];
        // SAFETY: both are NUL-terminated.
        unsafe {
            assert_eq!(string(good.as_ptr(), "name").unwrap(), "panda_hand");
            assert_eq!(
                string(bad.as_ptr().cast(), "name").unwrap_err().status,
                IcStatus::InvalidArgument
            );
        }
    }
}
