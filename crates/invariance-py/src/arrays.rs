//! Arguments from Python as `f64` slices: zero-copy for C-contiguous `float64`
//! NumPy arrays, one conversion for everything else NumPy turns into a real array
//! without loss (lists, tuples, integer, boolean and narrower float arrays), and a
//! `TypeError` or `ValueError` naming the argument otherwise.

use numpy::npyffi::{
    _PyArray_GET_ITEM_DATA, PyArray_Check, PyArray_Descr, NPY_ARRAY_ALIGNED,
    NPY_ARRAY_C_CONTIGUOUS, NPY_ARRAY_WRITEABLE, NPY_TYPES, PY_ARRAY_API,
};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArrayDyn, PyUntypedArray};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::sync::OnceLock;

/// A borrowed or converted array of `f64`, row-major, with its shape.
pub enum Real<'a> {
    /// A C-contiguous `float64` NumPy array of one or two dimensions, read in
    /// place: its entries and `(dims, ndim)`.
    Borrowed(&'a [f64], [usize; 2], usize),
    /// A converted copy and its shape.
    Owned(Vec<f64>, Vec<usize>),
}

impl Real<'_> {
    /// The entries in row-major order.
    #[inline]
    pub fn as_slice(&self) -> &[f64] {
        match self {
            Real::Borrowed(values, ..) => values,
            Real::Owned(values, _) => values,
        }
    }

    /// The shape.
    #[inline]
    pub fn shape(&self) -> &[usize] {
        match self {
            Real::Borrowed(_, dims, ndim) => &dims[..*ndim],
            Real::Owned(_, shape) => shape,
        }
    }
}

/// The entries of `obj` in place if it is a C-contiguous `float64` NumPy array of
/// one or two dimensions.
///
/// The numpy crate's dynamic borrow tracking costs more than the rest of a
/// filter step, so the slice is taken unchecked. That is sound here: the GIL is
/// held from here until the slice is dropped and no Python code runs meanwhile,
/// so nothing that follows Python's rules writes to the array; the callers drop
/// every input slice before they write into an `out` array (which may alias an
/// input).
#[inline]
fn borrow<'a>(obj: &'a Bound<'_, PyAny>) -> Option<Real<'a>> {
    if let Some(real) = borrow_fast(obj) {
        return Some(real);
    }
    if let Ok(array) = obj.cast::<PyArray1<f64>>() {
        if array.is_c_contiguous() {
            // SAFETY: see above; `as_slice` itself checks contiguity.
            let values = unsafe { array.as_slice() }.ok()?;
            return Some(Real::Borrowed(values, [values.len(), 0], 1));
        }
    } else if let Ok(array) = obj.cast::<PyArray2<f64>>() {
        if array.is_c_contiguous() {
            let dims = [array.shape()[0], array.shape()[1]];
            // SAFETY: as above.
            let values = unsafe { array.as_slice() }.ok()?;
            return Some(Real::Borrowed(values, dims, 2));
        }
    }
    None
}

/// NumPy's `float64` descriptor in native byte order, the one `np.array` and
/// `np.zeros` give every float64 array (`PyArray_DescrFromType` returns a shared
/// builtin descriptor; the reference taken here is kept for the process).
fn native_double(py: Python<'_>) -> *mut PyArray_Descr {
    static DESCR: OnceLock<usize> = OnceLock::new();
    *DESCR.get_or_init(|| {
        // SAFETY: the GIL is held; the NumPy C API is loaded by `PY_ARRAY_API`.
        unsafe { PY_ARRAY_API.PyArray_DescrFromType(py, NPY_TYPES::NPY_DOUBLE as _) as usize }
    }) as *mut PyArray_Descr
}

/// The fields of `obj` if it is a NumPy array whose descriptor is
/// [`native_double`] and whose `flags` include `required`, with one or two
/// dimensions: its entries pointer, length and `(dims, ndim)`.
///
/// The numpy crate's typed cast asks NumPy for the `float64` descriptor and
/// compares it at every call (about a tenth of a `Filter.step`); comparing the
/// descriptor pointer answers the same for the arrays NumPy makes, and every
/// other array takes the checked path.
#[inline]
fn native_fields(
    obj: &Bound<'_, PyAny>,
    required: i32,
) -> Option<(*mut f64, usize, [usize; 2], usize)> {
    let py = obj.py();
    let ptr = obj.as_ptr();
    // SAFETY: `ptr` is a live object; after `PyArray_Check` it is a NumPy array,
    // whose fields `_PyArray_GET_ITEM_DATA` reads; `dimensions` holds `nd`
    // entries.
    unsafe {
        if PyArray_Check(py, ptr) == 0 {
            return None;
        }
        let fields = &*_PyArray_GET_ITEM_DATA(ptr.cast());
        let required = required | NPY_ARRAY_C_CONTIGUOUS | NPY_ARRAY_ALIGNED;
        if fields.descr != native_double(py) || fields.flags & required != required {
            return None;
        }
        let ndim = usize::try_from(fields.nd).ok()?;
        if !(1..=2).contains(&ndim) {
            return None;
        }
        let mut dims = [0usize; 2];
        for (i, dim) in dims.iter_mut().enumerate().take(ndim) {
            *dim = usize::try_from(*fields.dimensions.add(i)).ok()?;
        }
        let len = if ndim == 1 {
            dims[0]
        } else {
            dims[0].checked_mul(dims[1])?
        };
        Some((fields.data.cast::<f64>(), len, dims, ndim))
    }
}

/// [`borrow`] for the arrays [`native_fields`] accepts.
#[inline]
fn borrow_fast<'a>(obj: &'a Bound<'_, PyAny>) -> Option<Real<'a>> {
    let (data, len, dims, ndim) = native_fields(obj, 0)?;
    let values: &'a [f64] = if len == 0 {
        &[]
    } else {
        // SAFETY: a C-contiguous, aligned float64 array of `len` entries at `data`,
        // alive while `obj` is; read under the GIL as in `borrow`.
        unsafe { std::slice::from_raw_parts(data, len) }
    };
    let dims = if ndim == 1 { [len, 0] } else { dims };
    Some(Real::Borrowed(values, dims, ndim))
}

/// A one-dimensional argument `name`.
///
/// # Errors
/// `TypeError` for a non-numeric argument, `ValueError` for another dimension.
#[inline]
pub fn vector<'a>(obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Real<'a>> {
    let real = convert(obj, name)?;
    if real.shape().len() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must be one-dimensional, got an array of shape {:?}",
            real.shape()
        )));
    }
    Ok(real)
}

/// A two-dimensional argument `name`.
///
/// # Errors
/// As [`vector`].
pub fn matrix<'a>(obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Real<'a>> {
    let real = convert(obj, name)?;
    if real.shape().len() != 2 {
        return Err(PyValueError::new_err(format!(
            "{name} must be two-dimensional, got an array of shape {:?}",
            real.shape()
        )));
    }
    Ok(real)
}

/// Any array argument, borrowed when it is a C-contiguous `float64` array.
///
/// # Errors
/// `TypeError` unless NumPy makes a boolean, integer or float (at most 64-bit)
/// array of it.
#[inline]
pub fn convert<'a>(obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Real<'a>> {
    // The per-sample path: a contiguous float64 array, borrowed.
    match borrow(obj) {
        Some(real) => Ok(real),
        None => convert_copy(obj, name),
    }
}

/// [`convert`] for everything but a contiguous `float64` array of one or two
/// dimensions.
#[cold]
fn convert_copy<'a>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Real<'a>> {
    let py = obj.py();
    let array = match obj.cast::<PyUntypedArray>() {
        Ok(array) => array.clone(),
        Err(_) => {
            let numpy = py.import("numpy")?;
            let converted = numpy.getattr("asarray")?.call1((obj,)).map_err(|e| {
                PyTypeError::new_err(format!(
                    "{name} must be an array of real numbers: {}",
                    e.value(py)
                ))
            })?;
            converted.cast_into::<PyUntypedArray>()?
        }
    };
    let dtype = array.dtype();
    let lossless = match dtype.kind() {
        b'b' | b'i' | b'u' => true,
        b'f' => dtype.itemsize() <= 8,
        _ => false,
    };
    if !lossless {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of real numbers convertible to float64 without loss, \
             got dtype {}",
            dtype.str()?
        )));
    }
    let shape = array.shape().to_vec();
    // Another dtype or byte order, a strided view, an unaligned buffer or another
    // dimension: NumPy copies it into a fresh C-ordered, aligned float64 array.
    let numpy = py.import("numpy")?;
    let copied = numpy
        .getattr("require")?
        .call1((&array, numpy.getattr("float64")?, ["C", "A"]))?
        .cast_into::<PyArrayDyn<f64>>()?;
    let values = copied.readonly().as_slice().map(<[f64]>::to_vec)?;
    Ok(Real::Owned(values, shape))
}

/// A scalar or one value per constraint: `count` values.
///
/// # Errors
/// As [`vector`]; `ValueError` for another length.
pub fn per_constraint(obj: &Bound<'_, PyAny>, name: &str, count: usize) -> PyResult<Vec<f64>> {
    // A number (not an array, which NumPy would also turn into one float when it
    // has a single entry).
    if obj.cast::<PyUntypedArray>().is_err() {
        if let Ok(value) = obj.extract::<f64>() {
            return Ok(vec![value; count]);
        }
    }
    let values = vector(obj, name)?;
    if values.as_slice().len() != count {
        return Err(PyValueError::new_err(format!(
            "{name} must be a number or have one entry per constraint ({count}), got {}",
            values.as_slice().len()
        )));
    }
    Ok(values.as_slice().to_vec())
}

/// The output array of a step: `out` when given (checked), else a new one.
///
/// # Errors
/// `TypeError` unless `out` is a writable C-contiguous `float64` vector, `ValueError`
/// for another length.
pub fn write_command<'py>(
    py: Python<'py>,
    command: &[f64],
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let Some(out) = out else {
        return Ok(PyArray1::from_slice(py, command));
    };
    if let Some((data, len, _, 1)) = native_fields(&out, NPY_ARRAY_WRITEABLE) {
        if len == command.len() && len > 0 {
            // SAFETY: a writable, C-contiguous, aligned float64 vector of `len`
            // entries, distinct from the filter's `command` buffer; the callers
            // hold no input slice any more (as below).
            unsafe { std::ptr::copy_nonoverlapping(command.as_ptr(), data, len) };
            // SAFETY: `native_fields` checked that `out` is a one-dimensional
            // float64 NumPy array.
            return Ok(unsafe { out.cast_into_unchecked::<PyArray1<f64>>() });
        }
    }
    let array = out.cast_into::<PyArray1<f64>>().map_err(|_| {
        PyTypeError::new_err("out must be a one-dimensional numpy array of dtype float64")
    })?;
    // SAFETY: `array` is a live NumPy array object; its flags are a plain field.
    let flags = unsafe { (*_PyArray_GET_ITEM_DATA(array.as_array_ptr())).flags };
    if flags & NPY_ARRAY_WRITEABLE == 0 {
        return Err(PyValueError::new_err("out must be writable"));
    }
    {
        // SAFETY: as in `borrow`: the GIL is held and no Python code runs while
        // the slice lives; the callers hold no input slice any more.
        let slice = unsafe { array.as_slice_mut() }
            .map_err(|_| PyValueError::new_err("out must be C-contiguous"))?;
        if slice.len() != command.len() {
            return Err(PyValueError::new_err(format!(
                "out: expected length {}, got {}",
                command.len(),
                slice.len()
            )));
        }
        slice.copy_from_slice(command);
    }
    Ok(array)
}
