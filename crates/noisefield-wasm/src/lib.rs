//! # noisefield-wasm
//!
//! The noisefield core (`noisefield`) and its colour code (`noisefield-image::color`) as a
//! WebAssembly module with plain `extern "C"` exports, for the npm package in `js/`, whose
//! hand-written glue (`js/src/`) is the only caller. No bindgen: every export takes and returns
//! numbers (sizes, pointers into the module's memory, float32/float64 scalars), and strings
//! travel as UTF-8 bytes in memory the glue allocates with [`nf_alloc`].
//!
//! # The calling convention
//!
//! * **Handles.** A compiled field is a `Box<Field>` handed out as its address
//!   ([`nf_field_new`]) and taken back by [`nf_field_free`]; a colour gradient likewise
//!   ([`nf_gradient_new`], [`nf_gradient_from_stops`], [`nf_gradient_free`]). 0 means "failed".
//! * **Status.** Exports that can fail return 0 on success and 1 on failure (or a null
//!   handle); the failure's message and its JavaScript error class are then read with
//!   [`nf_error_kind`], [`nf_error_ptr`] and [`nf_error_len`]. The messages are the core's own
//!   (`recipe key `fractal.octaves` is 40; allowed 1 to 32`), the same words the CLI and Python
//!   print.
//! * **Text out.** Exports that return text ([`nf_field_recipe`], [`nf_info`],
//!   [`nf_gradient_stops`]) leave it in one buffer read with [`nf_text_ptr`] and
//!   [`nf_text_len`], valid until the next such call.
//! * **Never a trap on bad input.** WebAssembly builds abort on a panic (`unreachable`), so
//!   nothing here may panic on what a caller passes: every length and count is checked before
//!   the core is called, and the core itself returns `Result`s for everything about recipes,
//!   grids and points. Pointers are trusted: the glue only passes addresses it got from
//!   [`nf_alloc`] or a handle export, with the lengths it allocated.
//!
//! # Error classes
//!
//! [`classify`] decides which JavaScript error a core error becomes: `RangeError` when the
//! value at the key has the type the parameter table gives it but is outside what is allowed
//! (`octaves: 40`), `TypeError` when it has the wrong type, is missing, is not a key, or the
//! call is not offered for this field (`gradient` of a ridged fractal), and `SyntaxError` for
//! recipe text that is not JSON (as `JSON.parse` throws).

#![warn(missing_docs)]

use noisefield::params::{self, Type};
use noisefield::simd::Backend;
use noisefield::{Error, Field, Grid};
use noisefield_image::color::{self, Gradient};
use serde_json::Value;
use std::alloc::Layout;
use std::cell::RefCell;

/// The JavaScript error class of a failure, as [`nf_error_kind`] returns it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum ErrorKind {
    /// No failure since the last success.
    None = 0,
    /// `TypeError`: a value of the wrong type, a missing or unknown key, a call not offered.
    Type = 1,
    /// `RangeError`: a value of the right type outside what is allowed.
    Range = 2,
    /// `SyntaxError`: recipe text that is not JSON.
    Syntax = 3,
}

thread_local! {
    /// The last failure: its class and message.
    static ERROR: RefCell<(ErrorKind, String)> = const { RefCell::new((ErrorKind::None, String::new())) };
    /// The last text or bytes result.
    static TEXT: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

fn fail(kind: ErrorKind, message: String) -> u32 {
    ERROR.with(|e| *e.borrow_mut() = (kind, message));
    1
}

fn fail_core(e: &Error, recipe: Option<&str>) -> u32 {
    fail(classify(e, recipe), e.to_string())
}

fn set_text(text: String) -> usize {
    set_bytes(text.into_bytes())
}

fn set_bytes(bytes: Vec<u8>) -> usize {
    let n = bytes.len();
    TEXT.with(|t| *t.borrow_mut() = bytes);
    n
}

/// The JavaScript error class of a core error. `recipe` is the recipe text the error is about,
/// if any, so that the value at the error's key can be compared with the key's type in the
/// parameter table.
pub fn classify(e: &Error, recipe: Option<&str>) -> ErrorKind {
    match e {
        Error::Unsupported { .. } => ErrorKind::Type,
        Error::Argument { .. } => ErrorKind::Range,
        Error::Recipe { key, message } => {
            if key.is_empty() {
                return if message.starts_with("not valid JSON") {
                    ErrorKind::Syntax
                } else {
                    ErrorKind::Type
                };
            }
            let table_key = strip_indices(key);
            let Some(param) = params::param(&table_key) else {
                return ErrorKind::Type; // not a recipe key
            };
            let value = recipe
                .and_then(|t| serde_json::from_str::<Value>(t).ok())
                .and_then(|v| lookup(&v, key).cloned());
            match value {
                Some(v) if has_type(&v, param.ty, key != &table_key) => ErrorKind::Range,
                _ => ErrorKind::Type,
            }
        }
    }
}

/// `warp.fractal.octaves` of `period[1]` is `period`.
fn strip_indices(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut depth = 0;
    for c in key.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// The value at a dotted key path with `[i]` indices (`period[1]`, `warp.fractal.octaves`).
fn lookup<'a>(v: &'a Value, key: &str) -> Option<&'a Value> {
    let mut at = v;
    for part in key.split('.') {
        let (name, rest) = part.split_once('[').unwrap_or((part, ""));
        at = at.get(name)?;
        for idx in rest.split('[') {
            let idx = idx.trim_end_matches(']');
            if !idx.is_empty() {
                at = at.get(idx.parse::<usize>().ok()?)?;
            }
        }
    }
    Some(at)
}

/// Whether `v` has the JSON type that `ty` holds (`entry`: `v` is one entry of a list or
/// per-axis key).
fn has_type(v: &Value, ty: Type, entry: bool) -> bool {
    match ty {
        Type::Integer | Type::Number => v.is_number(),
        Type::Choice(_) => v.is_string(),
        Type::Object => v.is_object(),
        Type::PerAxis | Type::IntegerList | Type::NumberList if entry => v.is_number(),
        Type::PerAxis => v.is_number() || v.is_array(),
        Type::IntegerList | Type::NumberList => v.is_array(),
    }
}

/// A slice from the glue's pointer and length (empty for length 0, whatever the pointer).
///
/// # Safety
///
/// `p` points to `n` readable values (when `n > 0`).
unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 {
        &[]
    } else {
        // SAFETY: the caller's contract.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// A mutable slice from the glue's pointer and length.
///
/// # Safety
///
/// `p` points to `n` writable values not otherwise borrowed (when `n > 0`).
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 {
        &mut []
    } else {
        // SAFETY: the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

// ---- memory ------------------------------------------------------------------------------

/// Allocate `size` bytes aligned to 8 (enough for f64), for the glue to write arguments into or
/// to receive results. Returns 0 when the memory cannot grow that far (the glue reports it as a
/// `RangeError` naming the size) or for a size of 0.
#[unsafe(no_mangle)]
pub extern "C" fn nf_alloc(size: usize) -> *mut u8 {
    match Layout::from_size_align(size, 8) {
        // SAFETY: the layout has a non-zero size.
        Ok(l) if size > 0 => unsafe { std::alloc::alloc(l) },
        _ => std::ptr::null_mut(),
    }
}

/// Free memory from [`nf_alloc`].
///
/// # Safety
///
/// `p` came from `nf_alloc(size)` with this `size` and is not freed twice.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_dealloc(p: *mut u8, size: usize) {
    if let Ok(l) = Layout::from_size_align(size, 8)
        && !p.is_null()
        && size > 0
    {
        // SAFETY: the caller's contract.
        unsafe { std::alloc::dealloc(p, l) }
    }
}

/// The class of the last failure ([`ErrorKind`] as a number).
#[unsafe(no_mangle)]
pub extern "C" fn nf_error_kind() -> u32 {
    ERROR.with(|e| e.borrow().0 as u32)
}

/// The address of the last failure's message (UTF-8, [`nf_error_len`] bytes).
#[unsafe(no_mangle)]
pub extern "C" fn nf_error_ptr() -> *const u8 {
    ERROR.with(|e| e.borrow().1.as_ptr())
}

/// The length in bytes of the last failure's message.
#[unsafe(no_mangle)]
pub extern "C" fn nf_error_len() -> usize {
    ERROR.with(|e| e.borrow().1.len())
}

/// The address of the last text (UTF-8) or bytes result ([`nf_text_len`] bytes).
#[unsafe(no_mangle)]
pub extern "C" fn nf_text_ptr() -> *const u8 {
    TEXT.with(|t| t.borrow().as_ptr())
}

/// The length in bytes of the last text or bytes result.
#[unsafe(no_mangle)]
pub extern "C" fn nf_text_len() -> usize {
    TEXT.with(|t| t.borrow().len())
}

/// What [`nf_info`] reports.
pub const INFO_VERSION: u32 = 0;
/// [`nf_info`]: the lane backend fills run on (`simd128` or `scalar`).
pub const INFO_BACKEND: u32 = 1;
/// [`nf_info`]: the parameter table as JSON, one object per recipe key.
pub const INFO_PARAMS: u32 = 2;
/// [`nf_info`]: the colour presets and the default light as JSON.
pub const INFO_COLOR: u32 = 3;

/// Facts about the module as text ([`nf_text_ptr`]); returns the text's length (0 for an
/// unknown `what`).
///
/// `INFO_PARAMS` is the core's parameter table (`noisefield::params::PARAMS`), the one list of
/// recipe keys: `[{"key", "type", "allowed", "description", "flat"}]` where `type` is
/// `integer`, `number`, `choice`, `object`, `per-axis`, `integer-list` or `number-list`, and
/// `choices` lists a choice's names.
#[unsafe(no_mangle)]
pub extern "C" fn nf_info(what: u32) -> usize {
    let text = match what {
        INFO_VERSION => noisefield::VERSION.to_string(),
        INFO_BACKEND => Backend::detect().name().to_string(),
        INFO_PARAMS => params_json(),
        INFO_COLOR => serde_json::json!({
            "presets": color::PRESETS,
            "defaultLight": color::DEFAULT_LIGHT,
        })
        .to_string(),
        _ => String::new(),
    };
    set_text(text)
}

/// Whether fills run on the simd128 lanes (`enabled` not 0) or the scalar ones
/// ([`noisefield::simd::set_simd128`]; until called, the scalar ones). The glue
/// (`js/src/core.js`) enables them in the module as shipped, which only an engine with SIMD
/// compiles, and leaves them off in a module whose SIMD functions the loader replaced by
/// `unreachable` (`js/src/strip.js`). The bits are the same either way.
#[unsafe(no_mangle)]
pub extern "C" fn nf_set_simd(enabled: u32) {
    noisefield::simd::set_simd128(enabled != 0);
}

/// The parameter table as JSON (see [`nf_info`]).
pub fn params_json() -> String {
    let rows: Vec<Value> = params::PARAMS
        .iter()
        .map(|p| {
            let (ty, choices): (&str, &[&str]) = match p.ty {
                Type::Integer => ("integer", &[]),
                Type::Number => ("number", &[]),
                Type::Choice(names) => ("choice", names),
                Type::Object => ("object", &[]),
                Type::PerAxis => ("per-axis", &[]),
                Type::IntegerList => ("integer-list", &[]),
                Type::NumberList => ("number-list", &[]),
            };
            serde_json::json!({
                "key": p.key,
                "type": ty,
                "choices": choices,
                "allowed": p.allowed(),
                "description": params::description(p),
            })
        })
        .collect();
    Value::Array(rows).to_string()
}

// ---- fields ------------------------------------------------------------------------------

/// Compile the recipe `text` (UTF-8 JSON, `len` bytes); the field's handle, or 0 on failure.
///
/// # Safety
///
/// `text` points to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_new(text: *const u8, len: usize) -> *mut Field {
    // SAFETY: the caller's contract.
    let bytes = unsafe { slice(text, len) };
    let Ok(text) = std::str::from_utf8(bytes) else {
        fail(
            ErrorKind::Type,
            "recipe: the text is not UTF-8; allowed JSON text".into(),
        );
        return std::ptr::null_mut();
    };
    match Field::from_json(text) {
        Ok(f) => Box::into_raw(Box::new(f)),
        Err(e) => {
            fail_core(&e, Some(text));
            std::ptr::null_mut()
        }
    }
}

/// Free a field.
///
/// # Safety
///
/// `f` came from [`nf_field_new`] and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_free(f: *mut Field) {
    if !f.is_null() {
        // SAFETY: the caller's contract.
        drop(unsafe { Box::from_raw(f) });
    }
}

/// The field's number of coordinates per point (1 to 4).
///
/// # Safety
///
/// `f` is a live handle from [`nf_field_new`] (as for every `nf_field_*` below).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_dims(f: *const Field) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { &*f }.dims() as u32
}

/// The low end of the field's output range (-1 or 0).
///
/// # Safety
///
/// As [`nf_field_dims`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_lo(f: *const Field) -> f32 {
    // SAFETY: the caller's contract.
    unsafe { &*f }.range().0
}

/// The high end of the field's output range (1).
///
/// # Safety
///
/// As [`nf_field_dims`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_hi(f: *const Field) -> f32 {
    // SAFETY: the caller's contract.
    unsafe { &*f }.range().1
}

/// 1 when the field offers analytic gradients, else 0.
///
/// # Safety
///
/// As [`nf_field_dims`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_has_gradient(f: *const Field) -> u32 {
    // SAFETY: the caller's contract.
    unsafe { &*f }.has_gradient() as u32
}

/// The field's recipe as JSON text ([`nf_text_ptr`]), defaults filled in; returns its length.
///
/// # Safety
///
/// As [`nf_field_dims`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_field_recipe(f: *const Field) -> usize {
    // SAFETY: the caller's contract.
    set_text(unsafe { &*f }.recipe().to_json())
}

/// A whole, non-negative count from a float64 argument (`name` for the message).
fn count(name: &str, v: f64) -> Result<usize, u32> {
    if v.fract() == 0.0 && (0.0..=usize::MAX as f64).contains(&v) {
        Ok(v as usize)
    } else {
        Err(fail(
            ErrorKind::Range,
            format!(
                "argument `{name}` is {v}; allowed a whole number from 0 to {}",
                usize::MAX
            ),
        ))
    }
}

/// The grid of `args` (`5 * axes` float64: shape, origin, step, region start, region shape,
/// each x first).
fn grid_of(axes: usize, args: &[f64]) -> Result<Grid, u32> {
    let part = |i: usize| &args[i * axes..(i + 1) * axes];
    let counts = |i: usize, name: &str| -> Result<Vec<usize>, u32> {
        part(i)
            .iter()
            .enumerate()
            .map(|(a, &v)| count(&format!("{name}[{a}]"), v))
            .collect()
    };
    let shape = counts(0, "shape")?;
    let start = counts(3, "start")?;
    let region = counts(4, "region")?;
    Grid::new(&shape)
        .and_then(|g| g.with_origin(part(1)))
        .and_then(|g| g.with_step(part(2)))
        .and_then(|g| g.region(&start, &region))
        .map_err(|e| fail_core(&e, None))
}

/// Fill the region (`start`, `region`) of the grid (`shape`, `origin`, `step`) into `out` (and
/// the gradient, interleaved `grad[s * dims + a]`, into `grad` when `grad_len > 0`). `args`
/// holds `5 * axes` float64 as [`grid_of`] reads them. Samples are row-major with x fastest.
/// Returns 0, or 1 with the failure's message (lengths that do not fit, a grid of the wrong
/// number of axes, a gradient the field does not offer).
///
/// # Safety
///
/// `f` is a live field; `args` points to `5 * axes` float64 values; `out` and `grad` point to
/// `out_len` and `grad_len` writable float32 values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_fill_grid(
    f: *const Field,
    axes: u32,
    args: *const f64,
    out: *mut f32,
    out_len: usize,
    grad: *mut f32,
    grad_len: usize,
) -> u32 {
    // SAFETY: the caller's contract, for all of these.
    let (field, args, out) =
        unsafe { (&*f, slice(args, 5 * axes as usize), slice_mut(out, out_len)) };
    let grid = match grid_of(axes as usize, args) {
        Ok(g) => g,
        Err(e) => return e,
    };
    let r = if grad_len == 0 {
        field.fill_grid_with(Backend::detect(), &grid, out)
    } else {
        // SAFETY: the caller's contract.
        let grad = unsafe { slice_mut(grad, grad_len) };
        field.fill_grid_gradient_with(Backend::detect(), &grid, out, grad)
    };
    match r {
        Ok(()) => 0,
        Err(e) => fail_core(&e, None),
    }
}

/// Values (and, when `grad_len > 0`, gradients) at points: `points[i * dims + a]`, `out[i]`,
/// `grad[i * dims + a]`. Returns 0, or 1 with the failure's message.
///
/// # Safety
///
/// `f` is a live field; the pointers hold the given numbers of values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_fill_points(
    f: *const Field,
    points: *const f64,
    points_len: usize,
    out: *mut f32,
    out_len: usize,
    grad: *mut f32,
    grad_len: usize,
) -> u32 {
    // SAFETY: the caller's contract.
    let (field, points, out) = unsafe { (&*f, slice(points, points_len), slice_mut(out, out_len)) };
    let r = if grad_len == 0 {
        field.fill_points_with(Backend::detect(), points, out)
    } else {
        // SAFETY: the caller's contract.
        let grad = unsafe { slice_mut(grad, grad_len) };
        field.fill_points_gradient_with(Backend::detect(), points, out, grad)
    };
    match r {
        Ok(()) => 0,
        Err(e) => fail_core(&e, None),
    }
}

// ---- colour ------------------------------------------------------------------------------

fn color_fail(e: color::ColorError) -> *mut Gradient {
    fail(ErrorKind::Range, format!("argument `gradient`: {e}"));
    std::ptr::null_mut()
}

/// A gradient from a preset name or stops text (`0:#001040,0.5:#2080ff,1:#ffffff`); its handle,
/// or 0 with the failure's message.
///
/// # Safety
///
/// `text` points to `len` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_gradient_new(text: *const u8, len: usize) -> *mut Gradient {
    // SAFETY: the caller's contract.
    let bytes = unsafe { slice(text, len) };
    let Ok(spec) = std::str::from_utf8(bytes) else {
        fail(
            ErrorKind::Type,
            "argument `gradient` is not UTF-8 text".into(),
        );
        return std::ptr::null_mut();
    };
    match Gradient::parse(spec) {
        Ok(g) => Box::into_raw(Box::new(g)),
        Err(e) => color_fail(e),
    }
}

/// A gradient from `n` stops, four float64 each: position, red, green, blue (the glue has
/// checked that the channels are whole numbers 0 to 255). Its handle, or 0 with the message.
///
/// # Safety
///
/// `stops` points to `4 * n` readable float64 values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_gradient_from_stops(stops: *const f64, n: usize) -> *mut Gradient {
    let Some(len) = n.checked_mul(4) else {
        return color_fail(color::ColorError(format!("{n} stops is too many")));
    };
    // SAFETY: the caller's contract.
    let s = unsafe { slice(stops, len) };
    let stops = s
        .chunks_exact(4)
        .map(|c| {
            let ch = |x: f64| x.clamp(0.0, 255.0) as u8;
            (c[0] as f32, [ch(c[1]), ch(c[2]), ch(c[3])])
        })
        .collect();
    match Gradient::from_stops(stops) {
        Ok(g) => Box::into_raw(Box::new(g)),
        Err(e) => color_fail(e),
    }
}

/// Free a gradient.
///
/// # Safety
///
/// `g` came from a gradient export and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_gradient_free(g: *mut Gradient) {
    if !g.is_null() {
        // SAFETY: the caller's contract.
        drop(unsafe { Box::from_raw(g) });
    }
}

/// The gradient's stops as JSON `[[position, [r, g, b]], ...]` ([`nf_text_ptr`]); its length.
///
/// # Safety
///
/// `g` is a live gradient handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_gradient_stops(g: *const Gradient) -> usize {
    // SAFETY: the caller's contract.
    let stops = unsafe { &*g }.stops();
    set_text(serde_json::to_string(stops).unwrap_or_default())
}

/// `n` values mapped from `[lo, hi]` through the gradient into `rgba` (`4 n` bytes, alpha
/// 255): the pixels of the CLI's 8-bit PNG for that gradient, in `ImageData` layout.
///
/// # Safety
///
/// `g` is a live gradient; `values` holds `n` float32, `rgba` `4 n` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_colorize(
    g: *const Gradient,
    values: *const f32,
    n: usize,
    lo: f32,
    hi: f32,
    rgba: *mut u8,
) {
    // SAFETY: the caller's contract.
    let (g, values, rgba) = unsafe { (&*g, slice(values, n), slice_mut(rgba, 4 * n)) };
    // In pieces, so that the RGB temporary stays small whatever the image's size.
    for (v, px) in values.chunks(4096).zip(rgba.chunks_mut(4 * 4096)) {
        let rgb = color::colorize(v, lo, hi, g);
        write_rgba(&rgb, px);
    }
}

fn write_rgba(rgb: &[[u8; 3]], rgba: &mut [u8]) {
    for (c, p) in rgb.iter().zip(rgba.chunks_exact_mut(4)) {
        p[..3].copy_from_slice(c);
        p[3] = 255;
    }
}

/// Lambert hillshade in `[0, 1]` of `n` samples from their gradients (`grad[s * dims + a]`,
/// axes 0 and 1 used) into `out` (`n` float32).
///
/// # Safety
///
/// `grad` holds `n * dims` float32, `out` `n` writable float32; `dims` is 1 to 4.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_hillshade(
    grad: *const f32,
    n: usize,
    dims: usize,
    z_scale: f32,
    lx: f32,
    ly: f32,
    lz: f32,
    out: *mut f32,
) {
    let dims = dims.clamp(1, 4);
    // SAFETY: the caller's contract.
    let (grad, out) = unsafe { (slice(grad, n * dims), slice_mut(out, n)) };
    let s = color::hillshade(grad, dims, z_scale, [lx, ly, lz]);
    out.copy_from_slice(&s[..n]);
}

/// Colours `rgba` (`4 n` bytes) times `ambient + (1 - ambient) * shade`, in place; alpha kept.
///
/// # Safety
///
/// `rgba` holds `4 n` writable bytes, `shade` `n` float32.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_shade_rgba(rgba: *mut u8, shade: *const f32, n: usize, ambient: f32) {
    // SAFETY: the caller's contract.
    let (rgba, shade) = unsafe { (slice_mut(rgba, 4 * n), slice(shade, n)) };
    for (px, s) in rgba.chunks_mut(4 * 4096).zip(shade.chunks(4096)) {
        let rgb: Vec<[u8; 3]> = px.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
        let out = color::shade_rgb(&rgb, s, ambient);
        for (c, p) in out.iter().zip(px.chunks_exact_mut(4)) {
            p[..3].copy_from_slice(c);
        }
    }
}

/// A tangent-space normal map of `n` samples from their gradients into `rgba` (`4 n` bytes,
/// alpha 255).
///
/// # Safety
///
/// `grad` holds `n * dims` float32, `rgba` `4 n` writable bytes; `dims` is 1 to 4.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_normal_map(
    grad: *const f32,
    n: usize,
    dims: usize,
    z_scale: f32,
    rgba: *mut u8,
) {
    let dims = dims.clamp(1, 4);
    // SAFETY: the caller's contract.
    let (grad, rgba) = unsafe { (slice(grad, n * dims), slice_mut(rgba, 4 * n)) };
    write_rgba(&color::normal_map(grad, dims, z_scale), rgba);
}

// ---- files --------------------------------------------------------------------------------

/// An 8-bit RGB PNG of `rgba` (`4 w h` bytes, row-major, alpha ignored) with the CLI's encoder
/// and settings, so the file is the CLI's byte for byte; the bytes are left at
/// [`nf_text_ptr`]. Returns 0, or 1 with the message.
///
/// # Safety
///
/// `rgba` holds `4 w h` readable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_png_rgba(rgba: *const u8, w: usize, h: usize) -> u32 {
    let Some(n) = w.checked_mul(h) else {
        return fail(
            ErrorKind::Range,
            format!("argument `width` {w} x `height` {h} is too large"),
        );
    };
    // SAFETY: the caller's contract.
    let px = unsafe { slice(rgba, 4 * n) };
    let rgb: Vec<[u8; 3]> = px.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
    match noisefield_image::output::png_rgb8(&rgb, w, h) {
        Ok(bytes) => {
            set_bytes(bytes);
            0
        }
        Err(e) => fail(ErrorKind::Range, e.to_string()),
    }
}

/// A `.npy` file (float32, little-endian, C order) of `n` values with the numpy shape
/// `shape` (`axes` entries, outermost first), as the CLI writes it; the bytes are left at
/// [`nf_text_ptr`]. Returns their length.
///
/// # Safety
///
/// `values` holds `n` float32 and `shape` `axes` float64 whole numbers whose product is `n`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn nf_npy(
    values: *const f32,
    n: usize,
    shape: *const f64,
    axes: usize,
) -> usize {
    // SAFETY: the caller's contract.
    let (v, s) = unsafe { (slice(values, n), slice(shape, axes)) };
    let shape: Vec<usize> = s.iter().map(|&x| x as usize).collect();
    set_bytes(noisefield_image::output::npy_f32(v, &shape))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(text: &str) -> Result<Field, (ErrorKind, String)> {
        let p = unsafe { nf_field_new(text.as_ptr(), text.len()) };
        if p.is_null() {
            return Err(ERROR.with(|e| e.borrow().clone()));
        }
        Ok(*unsafe { Box::from_raw(p) })
    }

    #[test]
    fn errors_carry_the_core_message_and_a_class() {
        let cases = [
            (
                r#"{"kind": "perlin", "fractal": {"octaves": 40}}"#,
                ErrorKind::Range,
                "recipe key `fractal.octaves` is 40; allowed 1 to 32",
            ),
            (
                r#"{"kind": "perlin", "fractal": {"octaves": "six"}}"#,
                ErrorKind::Type,
                "recipe key `fractal.octaves` is \"six\"",
            ),
            (
                r#"{"kind": "perlin", "octavs": 3}"#,
                ErrorKind::Type,
                "recipe key `octavs` is not a recipe key",
            ),
            (r#"{"kind": "perlin","#, ErrorKind::Syntax, "not valid JSON"),
            (
                r#"{"kind": "perlin", "dims": 2, "period": [4, 0]}"#,
                ErrorKind::Range,
                "recipe key `period[1]` is 0",
            ),
            (
                r#"{"kind": "perlin", "dims": 2, "period": [4, "x"]}"#,
                ErrorKind::Type,
                "recipe key `period[1]`",
            ),
            (
                r#"{"kind": "nope"}"#,
                ErrorKind::Range,
                "recipe key `kind` is \"nope\"",
            ),
        ];
        for (text, kind, start) in cases {
            let (k, m) = field(text).unwrap_err();
            assert!(m.contains(start), "{text}: {m}");
            assert_eq!(k, kind, "{text}: {m}");
        }
    }

    #[test]
    fn grid_fill_equals_the_core_and_refuses_bad_lengths() {
        let f = Field::from_json(r#"{"kind": "perlin", "seed": 3, "wavelength": 9}"#).unwrap();
        let args = [5.0, 3.0, 0.5, -2.0, 1.0, 1.0, 0.0, 0.0, 5.0, 3.0];
        let mut out = vec![0.0f32; 15];
        let r = unsafe {
            nf_fill_grid(
                &f,
                2,
                args.as_ptr(),
                out.as_mut_ptr(),
                15,
                std::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(r, 0);
        let g = Grid::new(&[5, 3])
            .unwrap()
            .with_origin(&[0.5, -2.0])
            .unwrap();
        let mut want = vec![0.0f32; 15];
        f.fill_grid(&g, &mut want).unwrap();
        assert_eq!(
            out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let r = unsafe {
            nf_fill_grid(
                &f,
                2,
                args.as_ptr(),
                out.as_mut_ptr(),
                14,
                std::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(r, 1);
        let m = ERROR.with(|e| e.borrow().1.clone());
        assert!(m.starts_with("argument `out`"), "{m}");
        let bad = [5.5, 3.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 5.0, 3.0];
        let r = unsafe {
            nf_fill_grid(
                &f,
                2,
                bad.as_ptr(),
                out.as_mut_ptr(),
                15,
                std::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(r, 1);
    }

    #[test]
    fn the_parameter_table_lists_every_key() {
        let v: Value = serde_json::from_str(&params_json()).unwrap();
        let keys: Vec<&str> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["key"].as_str().unwrap())
            .collect();
        assert_eq!(keys.len(), params::PARAMS.len());
        assert!(keys.contains(&"fractal.octaves"));
    }
}
