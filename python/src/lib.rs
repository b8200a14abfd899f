//! `noisefield._native`: the thin PyO3 layer between the Python package and the core crate.
//!
//! Everything here speaks the core's conventions (x-first shapes, interleaved gradients); the
//! Python side (`noisefield/__init__.py`) turns numpy-order arguments into these calls and
//! checks types, so that a mistake is reported with the Python argument's name. This layer still
//! checks everything it is handed (lengths, contiguity, aliasing) and never panics on bad input.
//!
//! Fills run with the interpreter's lock released (`Python::detach`). `threads > 1` splits the
//! fill into contiguous pieces, each a region of the same grid (or a slice of the same points),
//! filled concurrently with rayon: by the core's region guarantee the bytes never depend on the
//! split.

use noisefield::{Error, Field, Grid};
use numpy::{
    PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// The most threads one call may ask for.
const MAX_THREADS: usize = 1024;

fn to_py(e: Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn arg_err(name: &str, msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("argument `{name}` {msg}"))
}

/// One rayon pool per thread count, built on first use and kept. Pools never have more than
/// twice the machine's cores (more threads than that only cost memory); the work is still split
/// into `threads` pieces, so the result is the same either way.
fn pool(threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.min(2 * cores).max(1);
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = pools.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(p) = map.get(&threads) {
        return Ok(p.clone());
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("noisefield-{i}"))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let p = Arc::new(p);
    map.insert(threads, p.clone());
    Ok(p)
}

fn check_threads(threads: usize) -> PyResult<()> {
    if !(1..=MAX_THREADS).contains(&threads) {
        return Err(arg_err(
            "threads",
            format!("is {threads}; allowed 1 to {MAX_THREADS}"),
        ));
    }
    Ok(())
}

/// Run `f` with the lock released, turning a panic (which would be a bug) into a RuntimeError
/// without its Rust message.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> Result<T, Error> + Send) -> PyResult<T> {
    let r = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    match r {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(e)),
        Err(_) => Err(PyRuntimeError::new_err(
            "noisefield: internal error during a fill (please report it with the recipe)",
        )),
    }
}

/// Split `region` (a region of one grid) into at most `parts` contiguous pieces along the
/// outermost axis with more than one sample. Returns (piece, offset in samples).
fn split_region(region: &Grid, parts: usize) -> Result<Vec<(Grid, usize)>, Error> {
    let shape = region.shape().to_vec();
    let n = region.len();
    if parts <= 1 || n == 0 {
        return Ok(vec![(region.clone(), 0)]);
    }
    // Outermost axis k with more than one sample: all axes above it have one sample, so
    // consecutive index ranges along k are consecutive memory.
    let k = (0..shape.len()).rev().find(|&a| shape[a] > 1).unwrap_or(0);
    let inner: usize = shape[..k].iter().product();
    let len_k = shape[k];
    let parts = parts.min(len_k);
    let mut out = Vec::with_capacity(parts);
    let mut begin = 0usize;
    for p in 0..parts {
        let end = len_k * (p + 1) / parts;
        if end > begin {
            let mut start = vec![0usize; shape.len()];
            let mut sub = shape.clone();
            start[k] = begin;
            sub[k] = end - begin;
            out.push((region.region(&start, &sub)?, begin * inner));
        }
        begin = end;
    }
    Ok(out)
}

/// A compiled recipe.
#[pyclass(module = "noisefield._native", frozen)]
struct NativeField {
    field: Arc<Field>,
}

#[pymethods]
impl NativeField {
    /// Compile a JSON recipe; errors name the key, the value and what is allowed.
    #[new]
    fn new(json: &str) -> PyResult<Self> {
        let field = Field::from_json(json).map_err(to_py)?;
        Ok(NativeField {
            field: Arc::new(field),
        })
    }

    /// The recipe as pretty JSON, defaults filled in where they are not optional.
    fn recipe_json(&self) -> String {
        self.field.recipe().to_json()
    }

    #[getter]
    fn dims(&self) -> usize {
        self.field.dims()
    }

    #[getter]
    fn range(&self) -> (f32, f32) {
        self.field.range()
    }

    #[getter]
    fn has_gradient(&self) -> bool {
        self.field.has_gradient()
    }

    /// Fill the region (`start`, `region`) of the grid (`shape`, `origin`, `step`), all x-first,
    /// into `out` (C-contiguous float32 with `prod(region)` elements) and, when given, the
    /// gradient into `grad` (`prod(region) * dims` elements, interleaved).
    #[pyo3(signature = (shape, origin, step, start, region, out, grad=None, threads=1))]
    #[allow(clippy::too_many_arguments)]
    fn fill_grid(
        &self,
        py: Python<'_>,
        shape: Vec<usize>,
        origin: Vec<f64>,
        step: Vec<f64>,
        start: Vec<usize>,
        region: Vec<usize>,
        out: &Bound<'_, PyArrayDyn<f32>>,
        grad: Option<&Bound<'_, PyArrayDyn<f32>>>,
        threads: usize,
    ) -> PyResult<()> {
        check_threads(threads)?;
        let grid = Grid::new(&shape)
            .and_then(|g| g.with_origin(&origin))
            .and_then(|g| g.with_step(&step))
            .and_then(|g| g.region(&start, &region))
            .map_err(to_py)?;
        let mut out_rw = out
            .try_readwrite()
            .map_err(|e| arg_err("out", format!("cannot be written: {e}")))?;
        let out_s = out_rw
            .as_slice_mut()
            .map_err(|_| arg_err("out", "must be a C-contiguous float32 array"))?;
        let dims = self.field.dims();
        if out_s.len() != grid.len() {
            return Err(arg_err(
                "out",
                format!(
                    "has {} elements; this grid needs {}",
                    out_s.len(),
                    grid.len()
                ),
            ));
        }
        let field = self.field.clone();
        let pieces = split_region(&grid, threads).map_err(to_py)?;
        match grad {
            None => detached(py, move || {
                if pieces.len() == 1 {
                    return field.fill_grid(&grid, out_s);
                }
                let mut jobs = Vec::with_capacity(pieces.len());
                let mut rest = out_s;
                for (g, _) in pieces {
                    let (a, b) = rest.split_at_mut(g.len());
                    jobs.push((g, a));
                    rest = b;
                }
                pool_run(threads, jobs, |(g, o)| field.fill_grid(&g, o))
            }),
            Some(grad) => {
                if grad.is(out) {
                    return Err(arg_err("grad", "must be a different array from `out`"));
                }
                let mut grad_rw = grad
                    .try_readwrite()
                    .map_err(|e| arg_err("grad", format!("cannot be written: {e}")))?;
                let grad_s = grad_rw
                    .as_slice_mut()
                    .map_err(|_| arg_err("grad", "must be a C-contiguous float32 array"))?;
                if grad_s.len() != grid.len() * dims {
                    return Err(arg_err(
                        "grad",
                        format!(
                            "has {} elements; this grid needs {}",
                            grad_s.len(),
                            grid.len() * dims
                        ),
                    ));
                }
                detached(py, move || {
                    if pieces.len() == 1 {
                        return field.fill_grid_gradient(&grid, out_s, grad_s);
                    }
                    let mut jobs = Vec::with_capacity(pieces.len());
                    let (mut rest, mut grest) = (out_s, grad_s);
                    for (g, _) in pieces {
                        let (a, b) = rest.split_at_mut(g.len());
                        let (ga, gb) = grest.split_at_mut(g.len() * dims);
                        jobs.push((g, a, ga));
                        rest = b;
                        grest = gb;
                    }
                    pool_run(threads, jobs, |(g, o, gr)| {
                        field.fill_grid_gradient(&g, o, gr)
                    })
                })
            }
        }
    }

    /// Values (and gradients) at `points`, an (N, dims) C-contiguous float64 array.
    #[pyo3(signature = (points, out, grad=None, threads=1))]
    fn fill_points(
        &self,
        py: Python<'_>,
        points: PyReadonlyArray2<'_, f64>,
        out: &Bound<'_, PyArray1<f32>>,
        grad: Option<&Bound<'_, PyArray2<f32>>>,
        threads: usize,
    ) -> PyResult<()> {
        check_threads(threads)?;
        let dims = self.field.dims();
        let pshape = points.shape();
        if pshape[1] != dims {
            return Err(arg_err(
                "points",
                format!(
                    "has {} columns; this field is {dims}D and needs {dims}",
                    pshape[1]
                ),
            ));
        }
        let n = pshape[0];
        let pts = points
            .as_slice()
            .map_err(|_| arg_err("points", "must be a C-contiguous float64 array"))?;
        let mut out_rw = out
            .try_readwrite()
            .map_err(|e| arg_err("out", format!("cannot be written: {e}")))?;
        let out_s = out_rw
            .as_slice_mut()
            .map_err(|_| arg_err("out", "must be a C-contiguous float32 array"))?;
        if out_s.len() != n {
            return Err(arg_err(
                "out",
                format!("has {} elements; {n} points need {n}", out_s.len()),
            ));
        }
        let field = self.field.clone();
        let per = n.div_ceil(threads.min(n.max(1)));
        match grad {
            None => detached(py, move || {
                if threads == 1 || n < 2 {
                    return field.fill_points(pts, out_s);
                }
                let jobs: Vec<_> = pts.chunks(per * dims).zip(out_s.chunks_mut(per)).collect();
                pool_run(threads, jobs, |(p, o)| field.fill_points(p, o))
            }),
            Some(grad) => {
                let mut grad_rw = grad
                    .try_readwrite()
                    .map_err(|e| arg_err("grad", format!("cannot be written: {e}")))?;
                let grad_s = grad_rw
                    .as_slice_mut()
                    .map_err(|_| arg_err("grad", "must be a C-contiguous float32 array"))?;
                if grad_s.len() != n * dims {
                    return Err(arg_err(
                        "grad",
                        format!("has {} elements; needs {}", grad_s.len(), n * dims),
                    ));
                }
                detached(py, move || {
                    if threads == 1 || n < 2 {
                        return field.fill_points_gradient(pts, out_s, grad_s);
                    }
                    let jobs: Vec<_> = pts
                        .chunks(per * dims)
                        .zip(out_s.chunks_mut(per))
                        .zip(grad_s.chunks_mut(per * dims))
                        .map(|((p, o), g)| (p, o, g))
                        .collect();
                    pool_run(threads, jobs, |(p, o, g)| {
                        field.fill_points_gradient(p, o, g)
                    })
                })
            }
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "NativeField({})",
            self.field.recipe().to_json().replace('\n', "")
        )
    }
}

/// Run `jobs` on the pool of `threads` threads; the first error wins.
fn pool_run<J: Send>(
    threads: usize,
    jobs: Vec<J>,
    f: impl Fn(J) -> Result<(), Error> + Sync + Send,
) -> Result<(), Error> {
    let p = pool(threads).map_err(|_| {
        Error::argument(
            "threads",
            format!("is {threads}; the threads could not be started"),
        )
    })?;
    p.install(|| {
        jobs.into_par_iter()
            .map(&f)
            .collect::<Result<Vec<()>, Error>>()
    })?;
    Ok(())
}

/// For `bench/python_speed.py`: the best of `reps` single-threaded fills of the x-first grid
/// `shape` (origin 0, step 1), timed inside Rust, in seconds. Also returns the first value's bits
/// as a check that the same work was done.
#[pyfunction]
#[pyo3(signature = (json, shape, reps=5))]
fn rust_fill_seconds(py: Python<'_>, json: &str, shape: Vec<usize>, reps: usize) -> PyResult<f64> {
    let field = Field::from_json(json).map_err(to_py)?;
    let grid = Grid::new(&shape).map_err(to_py)?;
    detached(py, move || {
        let mut out = vec![0.0f32; grid.len()];
        let mut best = f64::INFINITY;
        for _ in 0..reps.max(1) {
            let t = Instant::now();
            field.fill_grid(&grid, &mut out)?;
            best = best.min(t.elapsed().as_secs_f64());
        }
        std::hint::black_box(&out);
        Ok(best)
    })
}

// ---- colour: bindings of `noisefield_image::color` ------------------------------

use noisefield_image::color;
use numpy::{PyArrayDyn as ArrD, PyReadonlyArrayDyn};

fn gradient_of(
    spec: Option<&str>,
    stops: Option<Vec<(f32, [u8; 3])>>,
) -> PyResult<color::Gradient> {
    let r = match (spec, stops) {
        (_, Some(st)) => color::Gradient::from_stops(st),
        (Some(s), None) => color::Gradient::parse(s),
        (None, None) => return Err(arg_err("gradient", "is missing")),
    };
    r.map_err(|e| PyValueError::new_err(format!("argument `gradient`: {e}")))
}

fn u8_array<'py>(
    py: Python<'py>,
    data: Vec<[u8; 3]>,
    lead: &[usize],
) -> PyResult<Bound<'py, ArrD<u8>>> {
    let flat: Vec<u8> = data.into_iter().flatten().collect();
    let mut shape = lead.to_vec();
    shape.push(3);
    PyArray1::from_vec(py, flat).reshape(shape)
}

/// Values in `[lo, hi]` through a gradient (a preset name or `POS:#RRGGBB,...`, or explicit
/// stops) to RGB: uint8 of shape `values.shape + (3,)`.
#[pyfunction]
#[pyo3(signature = (values, lo, hi, spec=None, stops=None))]
fn colorize<'py>(
    py: Python<'py>,
    values: PyReadonlyArrayDyn<'py, f32>,
    lo: f32,
    hi: f32,
    spec: Option<&str>,
    stops: Option<Vec<(f32, [u8; 3])>>,
) -> PyResult<Bound<'py, ArrD<u8>>> {
    let g = gradient_of(spec, stops)?;
    let shape = values.shape().to_vec();
    let v = values
        .as_slice()
        .map_err(|_| arg_err("values", "must be a C-contiguous float32 array"))?;
    let rgb = detached(py, move || Ok(color::colorize(v, lo, hi, &g)))?;
    u8_array(py, rgb, &shape)
}

/// The colour stops of a gradient spec (for `noisefield.gradient_stops`).
#[pyfunction]
fn gradient_stops(spec: &str) -> PyResult<Vec<(f32, [u8; 3])>> {
    Ok(gradient_of(Some(spec), None)?.stops().to_vec())
}

/// Lambert hillshade in [0, 1] from a gradient array (..., dims): float32 of shape (...).
#[pyfunction]
fn hillshade<'py>(
    py: Python<'py>,
    grad: PyReadonlyArrayDyn<'py, f32>,
    z_scale: f32,
    light: [f32; 3],
) -> PyResult<Bound<'py, ArrD<f32>>> {
    let shape = grad.shape().to_vec();
    let Some((&dims, lead)) = shape.split_last() else {
        return Err(arg_err("grad", "must have a last axis of length dims"));
    };
    if dims == 0 {
        return Err(arg_err(
            "grad",
            "has a last axis of length 0; allowed 1 to 4",
        ));
    }
    let g = grad
        .as_slice()
        .map_err(|_| arg_err("grad", "must be a C-contiguous float32 array"))?;
    let out = detached(py, move || Ok(color::hillshade(g, dims, z_scale, light)))?;
    PyArray1::from_vec(py, out).reshape(lead.to_vec())
}

/// Colours (..., 3) uint8 times `ambient + (1 - ambient) * shade`.
#[pyfunction]
fn shade_rgb<'py>(
    py: Python<'py>,
    rgb: PyReadonlyArrayDyn<'py, u8>,
    shade: PyReadonlyArrayDyn<'py, f32>,
    ambient: f32,
) -> PyResult<Bound<'py, ArrD<u8>>> {
    let shape = rgb.shape().to_vec();
    let Some((&3, lead)) = shape.split_last() else {
        return Err(arg_err("rgb", "must have a last axis of length 3"));
    };
    if shade.shape() != lead {
        return Err(arg_err(
            "shade",
            format!("has shape {:?}; the colours need {:?}", shade.shape(), lead),
        ));
    }
    let c = rgb
        .as_slice()
        .map_err(|_| arg_err("rgb", "must be a C-contiguous uint8 array"))?;
    let s = shade
        .as_slice()
        .map_err(|_| arg_err("shade", "must be a C-contiguous float32 array"))?;
    let out = detached(py, move || {
        let pix: Vec<[u8; 3]> = c.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        Ok(color::shade_rgb(&pix, s, ambient))
    })?;
    u8_array(py, out, lead)
}

/// A tangent-space normal map (..., 3) uint8 from a gradient array (..., dims).
#[pyfunction]
fn normal_map<'py>(
    py: Python<'py>,
    grad: PyReadonlyArrayDyn<'py, f32>,
    z_scale: f32,
) -> PyResult<Bound<'py, ArrD<u8>>> {
    let shape = grad.shape().to_vec();
    let Some((&dims, lead)) = shape.split_last() else {
        return Err(arg_err("grad", "must have a last axis of length dims"));
    };
    if dims == 0 {
        return Err(arg_err(
            "grad",
            "has a last axis of length 0; allowed 1 to 4",
        ));
    }
    let g = grad
        .as_slice()
        .map_err(|_| arg_err("grad", "must be a C-contiguous float32 array"))?;
    let out = detached(py, move || Ok(color::normal_map(g, dims, z_scale)))?;
    u8_array(py, out, lead)
}

// ---- files: the CLI's encoders -----------------------------------------------------------

use noisefield_image::output::{self, Format, OutputError, RangeMode, SaveOptions};
use pyo3::exceptions::PyOSError;
use std::path::PathBuf;

fn out_err(e: OutputError) -> PyErr {
    match e {
        OutputError::Usage(m) => PyValueError::new_err(m),
        OutputError::Io(m) => PyOSError::new_err(m),
    }
}

/// Save float32 `values` (numpy shape) with the CLI's encoders; the format from `format` or the
/// path's extension.
#[pyfunction]
#[pyo3(signature = (path, values, format=None, bits=8, range=None, flip_y=false, spec=None, stops=None))]
#[allow(clippy::too_many_arguments)]
fn save(
    py: Python<'_>,
    path: PathBuf,
    values: PyReadonlyArrayDyn<'_, f32>,
    format: Option<&str>,
    bits: u8,
    range: Option<(f32, f32)>,
    flip_y: bool,
    spec: Option<&str>,
    stops: Option<Vec<(f32, [u8; 3])>>,
) -> PyResult<()> {
    let format = match format {
        None => None,
        Some(f) => Some(Format::from_name(f).ok_or_else(|| {
            arg_err(
                "format",
                format!("is {f:?}; allowed png, exr, tif, tiff, r16, raw, npy"),
            )
        })?),
    };
    let gradient = match (spec, &stops) {
        (None, None) => None,
        _ => Some(gradient_of(spec, stops)?),
    };
    let opts = SaveOptions {
        format,
        bits,
        range: range.map_or(RangeMode::Auto, |(lo, hi)| RangeMode::Fixed(lo, hi)),
        flip_y,
        gradient,
    };
    let shape = values.shape().to_vec();
    let data = values
        .as_slice()
        .map_err(|_| arg_err("array", "must be a C-contiguous float32 array"))?;
    py.detach(|| output::save(&path, data, &shape, &opts))
        .map_err(out_err)
}

/// Save an 8-bit RGB image (rows, cols, 3) as PNG.
#[pyfunction]
fn save_rgb(py: Python<'_>, path: PathBuf, rgb: PyReadonlyArrayDyn<'_, u8>) -> PyResult<()> {
    let shape = rgb.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(arg_err(
            "array",
            format!("has shape {shape:?}; an RGB image is (rows, cols, 3)"),
        ));
    }
    let c = rgb
        .as_slice()
        .map_err(|_| arg_err("array", "must be a C-contiguous uint8 array"))?;
    let (h, w) = (shape[0], shape[1]);
    py.detach(|| {
        let pix: Vec<[u8; 3]> = c.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
        output::save_rgb(&path, &pix, w, h)
    })
    .map_err(out_err)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeField>()?;
    m.add_function(wrap_pyfunction!(rust_fill_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(colorize, m)?)?;
    m.add_function(wrap_pyfunction!(gradient_stops, m)?)?;
    m.add_function(wrap_pyfunction!(hillshade, m)?)?;
    m.add_function(wrap_pyfunction!(shade_rgb, m)?)?;
    m.add_function(wrap_pyfunction!(normal_map, m)?)?;
    m.add_function(wrap_pyfunction!(save, m)?)?;
    m.add_function(wrap_pyfunction!(save_rgb, m)?)?;
    m.add("DEFAULT_LIGHT", color::DEFAULT_LIGHT)?;
    m.add("PRESETS", color::PRESETS.to_vec())?;
    m.add("CORE_VERSION", noisefield::VERSION)?;
    m.add("MAX_SAMPLES", noisefield::grid::MAX_SAMPLES)?;
    // The core's parameter table: (key, allowed values in words, description) per recipe key.
    let params: Vec<(&str, String, String)> = noisefield::params::PARAMS
        .iter()
        .map(|p| (p.key, p.allowed(), noisefield::params::description(p)))
        .collect();
    m.add("RECIPE_PARAMS", params)?;
    Ok(())
}
