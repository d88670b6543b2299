//! `montelux.read_image` / `montelux.write_image`: numpy arrays of shape (H, W, C), float32,
//! top row first, with the channel names beside them. Decoding and encoding run with the GIL
//! released. File-system failures raise OSError (FileNotFoundError, PermissionError… chosen by
//! errno, with `filename` set); anything wrong with the data or the file's contents raises
//! ValueError naming the file or the parameter.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;

use montelux::image::{self as img, Image, ImageError, WriteOptions};

use crate::errors::value_error;

/// An engine image error as the Python exception users expect.
pub(crate) fn to_py(e: ImageError) -> PyErr {
    match &e {
        ImageError::Io { path, source } => {
            let file = path.display().to_string();
            match source.raw_os_error() {
                Some(errno) => {
                    let text = source.to_string();
                    let strerror = match text.rfind(" (os error") {
                        Some(i) => text[..i].to_string(),
                        None => text,
                    };
                    PyOSError::new_err((errno, strerror, file))
                }
                None => PyOSError::new_err(e.to_string()),
            }
        }
        _ => value_error(e.to_string()),
    }
}

/// Read an image file into a float32 array, with its channel names.
///
/// The format is chosen by extension: ``.exr`` (every channel of the first layer; half
/// and uint samples widened; channels in canonical order — ``R G B A`` first, then others
/// by name, then prefixed groups such as ``variance.R``), ``.pfm``, ``.png`` / ``.jpg`` /
/// ``.jpeg`` / ``.bmp`` (linear values: the sRGB transfer is removed, alpha kept as
/// stored; channels ``R G B [A]`` or ``Y [A]``) and ``.hdr``. Decoding runs without the GIL.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The image file.
/// channels : sequence of str, optional
///     Return just these channels, in this order (e.g. ``["R", "G", "B"]``). Default: all.
///
/// Returns
/// -------
/// pixels : numpy.ndarray
///     float32 of shape (height, width, C), top row first; always three-dimensional (a
///     grey image has C = 1).
/// channels : list of str
///     The C channel names, e.g. ``["R", "G", "B"]``.
///
/// Raises
/// ------
/// OSError
///     When the file cannot be opened (e.g. FileNotFoundError), with ``filename`` set.
/// ValueError
///     Naming the file, when its contents are malformed, its extension is unknown, or a
///     requested channel is missing.
///
/// See Also
/// --------
/// write_image : The converse.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> ml.write_image("grey.exr", np.full((2, 3), 0.5))
/// >>> pixels, names = ml.read_image("grey.exr")
/// >>> pixels.shape, pixels.dtype, names
/// ((2, 3, 1), dtype('float32'), ['Y'])
#[pyfunction]
#[pyo3(signature = (path, channels=None))]
fn read_image<'py>(py: Python<'py>, path: PathBuf, channels: Option<Vec<String>>) -> PyResult<(Bound<'py, PyAny>, Vec<String>)> {
    let image = py.detach(|| img::read_image(&path)).map_err(to_py)?;
    let image = match channels {
        Some(names) => {
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            image.select(&refs).map_err(|e| value_error(format!("{}: `channels`: {e}", path.display())))?
        }
        None => image,
    };
    let Image { width, height, channels, data } = image;
    let c = channels.len();
    let array = PyArray1::from_vec(py, data).reshape([height, width, c])?;
    Ok((array.into_any(), channels))
}

/// Write an array to an image file, atomically.
///
/// The data goes to a temporary file beside ``path`` that is then renamed over it, so a
/// failed write never leaves a partial file or damages an existing one. The format is
/// chosen by extension: ``.exr`` stores every channel as float32 exactly (NaN and inf
/// included); ``.pfm`` needs exactly the channels ``R G B`` or ``Y``; ``.png`` takes the
/// channels ``R G B [A]`` (or ``Y [A]``), multiplies colour by ``2**exposure``, applies the
/// sRGB transfer and quantises to ``bit_depth`` bits, with alpha stored linearly, values
/// clamped to [0, 1], +inf as white (NaN is an error). Encoding runs without the GIL.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The file to write (``.exr``, ``.pfm`` or ``.png``).
/// array : array_like
///     Floating-point values of shape (height, width) or (height, width, C), top row
///     first; any float dtype (converted to float32). Integer arrays are refused, as
///     their scale would be a guess.
/// channels : sequence of str, optional
///     The names of the C channels. Default: ``["Y"]`` for 1, ``["R", "G", "B"]`` for 3,
///     ``["R", "G", "B", "A"]`` for 4; other counts need it.
/// exposure : float, default 0.0
///     PNG only: colour is multiplied by ``2**exposure`` before encoding.
/// bit_depth : int, default 8
///     PNG only: 8 or 16 bits per sample.
///
/// Returns
/// -------
/// None
///
/// Raises
/// ------
/// ValueError
///     For a bad shape, dtype or channel list, or a format that cannot hold the data
///     (naming the parameter or the file).
/// OSError
///     Naming the file, when it cannot be written.
///
/// See Also
/// --------
/// read_image : The converse.
/// Render.save : Writes a render with its error channels.
///
/// Examples
/// --------
/// >>> import numpy as np
/// >>> import montelux as ml
/// >>> rgb = np.linspace(0, 1, 4 * 6 * 3).reshape(4, 6, 3)
/// >>> ml.write_image("ramp.exr", rgb)
/// >>> ml.write_image("ramp.png", rgb, exposure=1.0, bit_depth=16)
/// >>> ml.write_image("extra.exr", np.zeros((4, 6, 2)), channels=["Z", "mask"])
/// >>> ml.read_image("extra.exr")[1]
/// ['Z', 'mask']
#[pyfunction]
#[pyo3(signature = (path, array, channels=None, exposure=0.0, bit_depth=8))]
fn write_image(py: Python<'_>, path: PathBuf, array: &Bound<'_, PyAny>, channels: Option<Vec<String>>, exposure: f32, bit_depth: u8) -> PyResult<()> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (array,)).map_err(|e| value_error(format!("`array` must be a numeric array: {e}")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "f" {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(value_error(format!("`array` must have a floating-point dtype, got {dtype}")));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let (height, width, c) = match shape.as_slice() {
        [h, w] => (*h, *w, 1),
        [h, w, c] => (*h, *w, *c),
        _ => return Err(value_error(format!("`array` must have shape (H, W) or (H, W, C), got {shape:?}"))),
    };
    let channels = match channels {
        Some(names) if names.len() == c => names,
        Some(names) => return Err(value_error(format!("`channels` names {} channels but `array` has {c} (shape {shape:?})", names.len()))),
        None => match c {
            1 => vec!["Y".to_string()],
            3 => ["R", "G", "B"].map(String::from).to_vec(),
            4 => ["R", "G", "B", "A"].map(String::from).to_vec(),
            _ => return Err(value_error(format!("`array` has {c} channels: pass `channels` to name them (defaults exist for 1, 3 and 4)"))),
        },
    };
    let flat = np.call_method1("ascontiguousarray", (arr, "float32"))?.call_method1("reshape", (-1,))?;
    let flat = flat.cast::<PyArray1<f32>>().map_err(|e| value_error(format!("`array`: {e}")))?;
    let data = flat.readonly().as_slice().map_err(|e| value_error(format!("`array`: {e}")))?.to_vec();
    let image = Image::from_data(width, height, channels, data).map_err(|e| value_error(format!("`array`: {e}")))?;
    let options = WriteOptions { exposure, png_bit_depth: bit_depth };
    py.detach(|| img::write_image(&path, &image, &options)).map_err(to_py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_image, m)?)?;
    m.add_function(wrap_pyfunction!(write_image, m)?)?;
    Ok(())
}
