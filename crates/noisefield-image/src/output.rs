//! Encoders: PNG (8-bit RGB, 16-bit grey), EXR (float32), TIFF (float32), RAW16 and NPY.
//!
//! Shapes follow numpy: slowest axis first, `(H, W)` for an image and `(D, H, W)` for a volume,
//! the data row-major with x fastest (the core's fill order). The one entry point for front ends
//! (the CLI, the Python binding) is [`save`]; [`encode`] gives the bytes instead.

use crate::color::{self, Gradient};
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

/// What went wrong while encoding or writing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputError {
    /// The request does not make sense (extension, shape, option): exit code 2.
    Usage(String),
    /// The request was fine but writing failed (disk, pipe): exit code 1.
    Io(String),
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputError::Usage(m) | OutputError::Io(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for OutputError {}

/// Output formats, chosen from the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// PNG: 8-bit RGB (grey or a colour gradient), or 16-bit grey.
    Png,
    /// OpenEXR: one float32 channel `Y`, ZIP compressed.
    Exr,
    /// TIFF: one float32 sample per pixel, uncompressed, one strip.
    Tiff,
    /// 16-bit little-endian unsigned samples, no header (Unity / Unreal terrain heightmaps).
    Raw16,
    /// NumPy `.npy`: the raw float32 values, bit for bit.
    Npy,
}

/// The extensions each format answers to, for messages.
pub const EXTENSIONS: &str = ".png, .exr, .tif/.tiff, .r16/.raw, .npy";

impl Format {
    /// The format named by a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Format, OutputError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        Format::from_name(&ext).ok_or_else(|| {
            OutputError::Usage(format!(
                "output `{}`: unknown extension `{}`; allowed {EXTENSIONS}",
                path.display(),
                if ext.is_empty() {
                    "(none)".into()
                } else {
                    format!(".{ext}")
                }
            ))
        })
    }

    /// A format by name or extension without the dot (`png`, `exr`, `tif`, `tiff`, `r16`, `raw`,
    /// `npy`).
    pub fn from_name(name: &str) -> Option<Format> {
        Some(
            match name.trim_start_matches('.').to_ascii_lowercase().as_str() {
                "png" => Format::Png,
                "exr" => Format::Exr,
                "tif" | "tiff" => Format::Tiff,
                "r16" | "raw" => Format::Raw16,
                "npy" => Format::Npy,
                _ => return None,
            },
        )
    }
}

/// How values are mapped to integers for 8- and 16-bit outputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RangeMode {
    /// The data's own minimum and maximum (full contrast; tiles will not line up).
    Auto,
    /// A fixed `[lo, hi]`, normally the field's guaranteed range, so neighbouring tiles line up.
    Fixed(f32, f32),
}

/// Options of [`save`] and [`encode`].
#[derive(Clone, Debug)]
pub struct SaveOptions {
    /// The format; `None` takes it from the path's extension.
    pub format: Option<Format>,
    /// PNG bit depth: 8 (RGB through `gradient`) or 16 (grey).
    pub bits: u8,
    /// Value mapping for PNG and RAW16.
    pub range: RangeMode,
    /// Write rows bottom to top (RAW16 and PNG), for engines whose heightmap origin is the
    /// lower left.
    pub flip_y: bool,
    /// Colour gradient of 8-bit PNG output; `None` is grey.
    pub gradient: Option<Gradient>,
}

impl Default for SaveOptions {
    fn default() -> Self {
        SaveOptions {
            format: None,
            bits: 8,
            range: RangeMode::Auto,
            flip_y: false,
            gradient: None,
        }
    }
}

/// Save `data` of numpy `shape` to `path` (`-` is stdout), the format from `opts.format` or the
/// extension.
pub fn save(
    path: &Path,
    data: &[f32],
    shape: &[usize],
    opts: &SaveOptions,
) -> Result<(), OutputError> {
    let format = match opts.format {
        Some(f) => f,
        None if path == Path::new("-") => Format::Npy,
        None => Format::from_path(path)?,
    };
    let bytes = encode(data, shape, format, opts)?;
    write_bytes(path, &bytes)
}

/// Write bytes to a file, or to stdout when `path` is `-`.
///
/// A file is written whole or not at all: the bytes go to a temporary file in the target's
/// folder ([`TempOutput`]), which is renamed over the target only when every byte is written
/// and flushed to disk. A failed write (a full disk, say) leaves the old file as it was.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        return out
            .write_all(bytes)
            .and_then(|_| out.flush())
            .map_err(|e| OutputError::Io(format!("writing to stdout: {e}")));
    }
    let tmp = TempOutput::new(path)?;
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(tmp.path())?;
        f.write_all(bytes)?;
        f.sync_all()
    };
    write().map_err(|e| OutputError::Io(format!("cannot write `{}`: {e}", path.display())))?;
    tmp.commit()
}

/// Check, before any work, that `path` (an output named on the command line; `-` is stdout)
/// can be written: its folder exists and is a folder, and the path is not a folder. Every
/// output of a command is checked before the first fill, so a bad second output does not
/// leave the first one replaced.
pub fn check_output(path: &Path) -> Result<(), OutputError> {
    if path == Path::new("-") {
        return Ok(());
    }
    if path.is_dir() {
        return Err(OutputError::Io(format!(
            "cannot write `{}`: it is a folder; give a file name",
            path.display()
        )));
    }
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
        && !dir.is_dir()
    {
        return Err(OutputError::Io(format!(
            "cannot write `{}`: folder `{}` does not exist",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}

/// A temporary file beside an output (`.NAME.PID.tmp` in the same folder, so the final rename
/// stays on one filesystem and is atomic), removed on drop unless [`commit`](Self::commit)
/// renamed it over the output. Writers that are not plain bytes (ffmpeg) write to
/// [`path`](Self::path) and commit the same way.
pub struct TempOutput {
    tmp: PathBuf,
    target: PathBuf,
    done: bool,
}

impl TempOutput {
    /// A temporary path for `target`, after [`check_output`].
    pub fn new(target: &Path) -> Result<TempOutput, OutputError> {
        check_output(target)?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let dir = target.parent().unwrap_or(Path::new(""));
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        Ok(TempOutput {
            tmp,
            target: target.to_path_buf(),
            done: false,
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Rename the finished file over the target.
    pub fn commit(mut self) -> Result<(), OutputError> {
        std::fs::rename(&self.tmp, &self.target).map_err(|e| {
            OutputError::Io(format!("cannot write `{}`: {e}", self.target.display()))
        })?;
        self.done = true;
        Ok(())
    }
}

impl Drop for TempOutput {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn check_shape(data: &[f32], shape: &[usize]) -> Result<(), OutputError> {
    if shape.is_empty() || shape.len() > 4 {
        return Err(OutputError::Usage(format!(
            "shape {shape:?}: has {} axes; allowed 1 to 4",
            shape.len()
        )));
    }
    let n = shape.iter().try_fold(1usize, |a, &s| a.checked_mul(s));
    if n != Some(data.len()) {
        return Err(OutputError::Usage(format!(
            "shape {shape:?} holds {} values but the data has {}",
            n.map_or("too many".to_string(), |n| n.to_string()),
            data.len()
        )));
    }
    Ok(())
}

/// `(width, height)` of data that is an image: every axis before the last two has size 1.
fn image_dims(shape: &[usize], what: &str) -> Result<(usize, usize), OutputError> {
    let (w, h) = match shape.len() {
        1 => (shape[0], 1),
        _ => (shape[shape.len() - 1], shape[shape.len() - 2]),
    };
    if shape.len() > 2 && shape[..shape.len() - 2].iter().any(|&s| s != 1) {
        return Err(OutputError::Usage(format!(
            "{what} holds one image, but the shape is {shape:?} (a volume or a stack); write a \
             volume as .npy, or give --size WxH for a 2D slice"
        )));
    }
    if w == 0 || h == 0 {
        return Err(OutputError::Usage(format!(
            "{what}: the image is empty ({w}x{h})"
        )));
    }
    if w > u32::MAX as usize || h > u32::MAX as usize {
        return Err(OutputError::Usage(format!(
            "{what}: {w}x{h} is too large for the format"
        )));
    }
    Ok((w, h))
}

/// The `(lo, hi)` a mode gives for these values (NaNs ignored; all-NaN gives (0, 1)).
pub fn value_range(data: &[f32], mode: RangeMode) -> (f32, f32) {
    match mode {
        RangeMode::Fixed(lo, hi) => (lo, hi),
        RangeMode::Auto => {
            let mut lo = f32::INFINITY;
            let mut hi = f32::NEG_INFINITY;
            for &v in data {
                if v.is_finite() {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            if lo > hi { (0.0, 1.0) } else { (lo, hi) }
        }
    }
}

/// Map to 0..=65535: `round((v - lo) / (hi - lo) * 65535)`, clamped; NaN gives 0.
pub fn to_u16(data: &[f32], lo: f32, hi: f32) -> Vec<u16> {
    let span = hi - lo;
    data.iter()
        .map(|&v| {
            let t = if span > 0.0 { (v - lo) / span } else { 0.0 };
            let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
            (t * 65535.0 + 0.5).floor() as u16
        })
        .collect()
}

fn flip_rows<T: Clone>(v: &[T], w: usize) -> Vec<T> {
    v.chunks(w).rev().flatten().cloned().collect()
}

/// Encode `data` of numpy `shape` in `format`.
pub fn encode(
    data: &[f32],
    shape: &[usize],
    format: Format,
    opts: &SaveOptions,
) -> Result<Vec<u8>, OutputError> {
    check_shape(data, shape)?;
    match format {
        Format::Npy => Ok(npy_f32(data, shape)),
        Format::Png => {
            let (w, h) = image_dims(shape, "PNG")?;
            let (lo, hi) = value_range(data, opts.range);
            match opts.bits {
                8 => {
                    let grad = match &opts.gradient {
                        Some(g) => g.clone(),
                        None => Gradient::preset("gray").expect("gray preset"),
                    };
                    let mut rgb = color::colorize(data, lo, hi, &grad);
                    if opts.flip_y {
                        rgb = flip_rows(&rgb, w);
                    }
                    png_rgb8(&rgb, w, h)
                }
                16 => {
                    if opts.gradient.is_some() {
                        return Err(OutputError::Usage(
                            "--bits 16 writes grey heights; it cannot be combined with --color"
                                .into(),
                        ));
                    }
                    let mut v = to_u16(data, lo, hi);
                    if opts.flip_y {
                        v = flip_rows(&v, w);
                    }
                    png_grey16(&v, w, h)
                }
                b => Err(OutputError::Usage(format!(
                    "--bits is {b}; allowed 8 or 16"
                ))),
            }
        }
        Format::Raw16 => {
            let (w, _h) = image_dims(shape, "RAW16")?;
            let (lo, hi) = value_range(data, opts.range);
            let mut v = to_u16(data, lo, hi);
            if opts.flip_y {
                v = flip_rows(&v, w);
            }
            Ok(v.iter().flat_map(|x| x.to_le_bytes()).collect())
        }
        Format::Tiff => {
            let (w, h) = image_dims(shape, "TIFF")?;
            tiff_f32(data, w, h)
        }
        Format::Exr => {
            let (w, h) = image_dims(shape, "EXR")?;
            exr_f32(data, w, h)
        }
    }
}

/// 8-bit RGB PNG bytes.
pub fn png_rgb8(rgb: &[[u8; 3]], w: usize, h: usize) -> Result<Vec<u8>, OutputError> {
    let flat: Vec<u8> = rgb.iter().flatten().copied().collect();
    png_bytes(&flat, w, h, png::ColorType::Rgb, png::BitDepth::Eight)
}

/// 16-bit grey PNG bytes.
pub fn png_grey16(v: &[u16], w: usize, h: usize) -> Result<Vec<u8>, OutputError> {
    let flat: Vec<u8> = v.iter().flat_map(|x| x.to_be_bytes()).collect();
    png_bytes(
        &flat,
        w,
        h,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
    )
}

fn png_bytes(
    data: &[u8],
    w: usize,
    h: usize,
    color: png::ColorType,
    depth: png::BitDepth,
) -> Result<Vec<u8>, OutputError> {
    let mut buf = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut buf, w as u32, h as u32);
        enc.set_color(color);
        enc.set_depth(depth);
        enc.set_compression(png::Compression::Balanced);
        let mut wr = enc
            .write_header()
            .map_err(|e| OutputError::Io(format!("PNG: {e}")))?;
        wr.write_image_data(data)
            .map_err(|e| OutputError::Io(format!("PNG: {e}")))?;
        wr.finish()
            .map_err(|e| OutputError::Io(format!("PNG: {e}")))?;
    }
    Ok(buf)
}

/// Save an 8-bit RGB image as PNG (`-` is stdout).
pub fn save_rgb(path: &Path, rgb: &[[u8; 3]], w: usize, h: usize) -> Result<(), OutputError> {
    if rgb.len() != w * h {
        return Err(OutputError::Usage(format!(
            "image {w}x{h} needs {} pixels, got {}",
            w * h,
            rgb.len()
        )));
    }
    write_bytes(path, &png_rgb8(rgb, w, h)?)
}

/// A baseline little-endian TIFF: one strip, float32 grey (SampleFormat 3, BitsPerSample 32).
pub fn tiff_f32(data: &[f32], w: usize, h: usize) -> Result<Vec<u8>, OutputError> {
    let bytes = (data.len() as u64) * 4;
    if bytes > u32::MAX as u64 - 4096 {
        return Err(OutputError::Usage(format!(
            "TIFF: {w}x{h} float32 is {bytes} bytes; classic TIFF holds under 4 GiB; write .exr or .npy"
        )));
    }
    const N: u16 = 11;
    let ifd_len = 2 + 12 * N as u32 + 4;
    let data_off = 8 + ifd_len;
    let mut b = Vec::with_capacity(data_off as usize + bytes as usize);
    b.extend_from_slice(b"II*\0");
    b.extend_from_slice(&8u32.to_le_bytes());
    b.extend_from_slice(&N.to_le_bytes());
    let tag = |b: &mut Vec<u8>, id: u16, typ: u16, val: u32| {
        b.extend_from_slice(&id.to_le_bytes());
        b.extend_from_slice(&typ.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes());
        if typ == 3 {
            b.extend_from_slice(&(val as u16).to_le_bytes());
            b.extend_from_slice(&0u16.to_le_bytes());
        } else {
            b.extend_from_slice(&val.to_le_bytes());
        }
    };
    const SHORT: u16 = 3;
    const LONG: u16 = 4;
    tag(&mut b, 256, LONG, w as u32); // ImageWidth
    tag(&mut b, 257, LONG, h as u32); // ImageLength
    tag(&mut b, 258, SHORT, 32); // BitsPerSample
    tag(&mut b, 259, SHORT, 1); // Compression: none
    tag(&mut b, 262, SHORT, 1); // PhotometricInterpretation: BlackIsZero
    tag(&mut b, 273, LONG, data_off); // StripOffsets
    tag(&mut b, 277, SHORT, 1); // SamplesPerPixel
    tag(&mut b, 278, LONG, h as u32); // RowsPerStrip
    tag(&mut b, 279, LONG, bytes as u32); // StripByteCounts
    tag(&mut b, 284, SHORT, 1); // PlanarConfiguration: chunky
    tag(&mut b, 339, SHORT, 3); // SampleFormat: IEEE float
    b.extend_from_slice(&0u32.to_le_bytes()); // no next IFD
    debug_assert_eq!(b.len() as u32, data_off);
    for v in data {
        b.extend_from_slice(&v.to_le_bytes());
    }
    Ok(b)
}

/// OpenEXR with one float32 channel `Y`, ZIP compression (16 scan lines per block).
pub fn exr_f32(data: &[f32], w: usize, h: usize) -> Result<Vec<u8>, OutputError> {
    use exr::prelude::*;
    let ch = AnyChannel::new("Y", FlatSamples::F32(data.to_vec()));
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(SmallVec::from_vec(vec![ch])),
    );
    let image = Image::from_layer(layer);
    let mut cur = Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut cur)
        .map_err(|e| OutputError::Io(format!("EXR: {e}")))?;
    Ok(cur.into_inner())
}

fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {dims}, }}");
    // magic (6) + version (2) + length (2) + header + '\n' is a multiple of 64.
    let total = 10 + h.len() + 1;
    let pad = (64 - total % 64) % 64;
    h.push_str(&" ".repeat(pad));
    h.push('\n');
    let mut b = Vec::with_capacity(10 + h.len());
    b.extend_from_slice(b"\x93NUMPY\x01\x00");
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    b
}

/// `.npy` bytes of float32 data (`<f4`, C order).
pub fn npy_f32(data: &[f32], shape: &[usize]) -> Vec<u8> {
    let mut b = npy_header("<f4", shape);
    b.reserve(data.len() * 4);
    for v in data {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

/// Read a C-order `.npy` array of float64 (`<f8`) or float32 (`<f4`, widened exactly) values.
/// Returns the values and the shape.
pub fn read_npy_f64(bytes: &[u8]) -> Result<(Vec<f64>, Vec<usize>), String> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not a .npy file (no \\x93NUMPY magic)".into());
    }
    let major = bytes[6];
    let (hlen, start): (usize, usize) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err("truncated .npy header".into());
            }
            (
                u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
                12,
            )
        }
        v => return Err(format!(".npy version {v}; allowed 1, 2 or 3")),
    };
    let end = start
        .checked_add(hlen)
        .filter(|&e| e <= bytes.len())
        .ok_or("truncated .npy header")?;
    let header =
        std::str::from_utf8(&bytes[start..end]).map_err(|_| "the .npy header is not text")?;
    let field = |key: &str| -> Option<&str> {
        let i = header.find(&format!("'{key}'"))?;
        let rest = &header[i + key.len() + 2..];
        let rest = rest.trim_start().strip_prefix(':')?.trim_start();
        Some(rest)
    };
    let descr = field("descr").ok_or("the .npy header has no 'descr'")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or("the .npy header's 'descr' is not a string")?;
    let fortran = field("fortran_order").ok_or("the .npy header has no 'fortran_order'")?;
    if fortran.starts_with("True") {
        return Err(
            "the array is in Fortran order; save it C-contiguous (np.ascontiguousarray)".into(),
        );
    }
    let shape_s = field("shape").ok_or("the .npy header has no 'shape'")?;
    let shape_s = shape_s
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or("the .npy header's 'shape' is not a tuple")?;
    let mut shape = Vec::new();
    for part in shape_s.split(',') {
        let p = part.trim();
        if p.is_empty() {
            continue;
        }
        shape.push(
            p.parse::<usize>()
                .map_err(|_| format!("the .npy shape entry `{p}` is not a size"))?,
        );
    }
    let n = shape
        .iter()
        .try_fold(1usize, |a, &s| a.checked_mul(s))
        .ok_or("the .npy shape is too large")?;
    let body = &bytes[end..];
    let (size, f32s) = match descr {
        "<f8" => (8, false),
        "<f4" => (4, true),
        d => {
            return Err(format!(
                "the array's dtype is `{d}`; allowed float64 (<f8) or float32 (<f4), little-endian"
            ));
        }
    };
    if n.checked_mul(size).is_none_or(|need| body.len() < need) {
        return Err(format!(
            "the .npy data is truncated: shape {shape:?} needs {} bytes, the file has {}",
            n.saturating_mul(size),
            body.len()
        ));
    }
    let vals = if f32s {
        body[..n * 4]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
            .collect()
    } else {
        body[..n * 8]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect()
    };
    Ok((vals, shape))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_aligned_and_round_trips() {
        let b = npy_f32(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[2, 3]);
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let (v, s) = read_npy_f64(&b).unwrap();
        assert_eq!(s, vec![2, 3]);
        assert_eq!(v, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = npy_f32(&[1.0], &[1]);
        assert!(String::from_utf8_lossy(&b).contains("(1,)"));
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("nf-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("keep.npy");
        std::fs::write(&target, b"old").unwrap();
        // A folder where the temporary file would go makes the write fail midway.
        let blocker = dir.join(format!(".keep.npy.{}.tmp", std::process::id()));
        std::fs::create_dir(&blocker).unwrap();
        assert!(write_bytes(&target, b"new bytes").is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        std::fs::remove_dir(&blocker).unwrap();
        // Without it the write goes through, and no temporary file is left.
        write_bytes(&target, b"new bytes").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new bytes");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("keep.npy")]);
        // A missing folder or a folder as the target is refused before anything is written.
        assert!(check_output(&dir.join("no/such/x.png")).is_err());
        assert!(check_output(&dir).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_npy_is_an_error_not_a_panic() {
        for bad in [
            &b""[..],
            b"\x93NUMPY",
            b"\x93NUMPY\x01\x00\xff\xff{",
            b"hello world",
        ] {
            assert!(read_npy_f64(bad).is_err());
        }
        let mut b = npy_f32(&[1.0, 2.0], &[2]);
        b.truncate(b.len() - 1);
        assert!(read_npy_f64(&b).is_err());
    }

    #[test]
    fn u16_mapping_hits_the_ends() {
        assert_eq!(
            to_u16(&[-1.0, 0.0, 1.0, f32::NAN], -1.0, 1.0),
            vec![0, 32768, 65535, 0]
        );
    }

    #[test]
    fn shape_mismatch_and_volumes_are_usage_errors() {
        let o = SaveOptions::default();
        assert!(matches!(
            encode(&[0.0; 5], &[2, 3], Format::Npy, &o),
            Err(OutputError::Usage(_))
        ));
        assert!(matches!(
            encode(&[0.0; 8], &[2, 2, 2], Format::Png, &o),
            Err(OutputError::Usage(_))
        ));
        assert!(encode(&[0.0; 8], &[2, 2, 2], Format::Npy, &o).is_ok());
    }
}
