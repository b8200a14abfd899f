//! Parallel fills over the core: grids are cut into bands with [`Grid::region`] and points into
//! chunks, filled on a rayon pool. The core guarantees a region's fill equals the matching part
//! of the whole fill bit for bit, so the output never depends on the thread count.

use crate::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use noisefield::{Error, Field, Grid};
use rayon::prelude::*;
use std::io::IsTerminal;

/// Samples per work item: big enough to amortise scheduling, small enough to balance.
const CHUNK: usize = 16 * 1024;

/// A rayon pool with `threads` workers (`None`: one per core).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| format!("cannot start the thread pool: {e}"))
}

/// A progress bar on stderr for `total` units of work, or `None` when quiet, when stderr is
/// not a terminal, or when the work is small (under `min` units).
pub fn progress(quiet: bool, total: u64, min: u64, what: &str) -> Option<ProgressBar> {
    if quiet || total < min || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::new(total);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg:>10} [{bar:40.cyan/blue}] {percent:>3}% {elapsed_precise} eta {eta}",
    ) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    Some(pb)
}

/// The axis bands are cut along (the highest axis with more than one sample) and the number of
/// samples in one step along it.
fn band_axis(grid: &Grid) -> (usize, usize) {
    let shape = grid.shape();
    let k = (0..shape.len()).rev().find(|&a| shape[a] > 1).unwrap_or(0);
    let stride: usize = shape[..k].iter().product();
    (k, stride.max(1))
}

/// `n` zeros, or a usage error (exit 2) when the memory cannot be had: a fill larger than
/// the machine's memory is refused with a message, never aborted.
pub fn zeroed(n: usize, what: &str) -> Result<Vec<f32>, CliError> {
    let refuse = || {
        CliError::usage(format!(
            "cannot allocate {} for {what} ({n} float32 values): not enough memory; render a \
             smaller --size, or tiles with --origin",
            crate::human_bytes(n as u128 * 4)
        ))
    };
    if n == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<f32>(n).map_err(|_| refuse())?;
    // Zeroed pages from the allocator, as `vec![0.0; n]` gets them (nothing is touched before
    // the fill), but a failure is a null pointer rather than an abort.
    // SAFETY: `layout` has a non-zero size (n >= 1).
    let ptr = crate::alloc::fallible(|| unsafe { std::alloc::alloc_zeroed(layout) }).cast::<f32>();
    if ptr.is_null() {
        return Err(refuse());
    }
    // SAFETY: `ptr` was allocated by the global allocator with the layout of `n` f32s, which
    // is the layout a `Vec<f32>` of capacity `n` frees with, and all-zero bytes are `n` valid
    // values 0.0.
    Ok(unsafe { Vec::from_raw_parts(ptr, n, n) })
}

/// A core error from a fill: what it refuses (a recipe without gradients, an argument that
/// does not fit) is the user's to change, a usage error (exit 2).
fn fill_error(e: Error) -> CliError {
    CliError::usage(e.to_string())
}

/// Fill a grid in parallel; with `grad`, also the interleaved gradient (`grad[s * dims + a]`).
pub fn fill_grid(
    field: &Field,
    grid: &Grid,
    pool: &rayon::ThreadPool,
    grad: bool,
    pb: Option<&ProgressBar>,
) -> Result<(Vec<f32>, Option<Vec<f32>>), CliError> {
    let n = grid.len();
    let dims = field.dims();
    let mut out = zeroed(n, "the values")?;
    let mut g = if grad {
        zeroed(n * dims, "the gradients")?
    } else {
        Vec::new()
    };
    if n == 0 {
        return Ok((out, grad.then_some(g)));
    }
    let (k, stride) = band_axis(grid);
    let shape = grid.shape().to_vec();
    let band = (CHUNK / stride).max(1).min(shape[k]);
    let samples = band * stride;
    let region = |j: usize| -> Result<Grid, Error> {
        let mut start = vec![0usize; shape.len()];
        let mut sh = shape.clone();
        start[k] = j * band;
        sh[k] = band.min(shape[k] - j * band);
        grid.region(&start, &sh)
    };
    pool.install(|| {
        if grad {
            out.par_chunks_mut(samples)
                .zip(g.par_chunks_mut(samples * dims))
                .enumerate()
                .try_for_each(|(j, (o, gg))| {
                    let r = region(j)?;
                    field.fill_grid_gradient(&r, o, gg)?;
                    if let Some(pb) = pb {
                        pb.inc(o.len() as u64);
                    }
                    Ok(())
                })
        } else {
            out.par_chunks_mut(samples)
                .enumerate()
                .try_for_each(|(j, o)| {
                    let r = region(j)?;
                    field.fill_grid(&r, o)?;
                    if let Some(pb) = pb {
                        pb.inc(o.len() as u64);
                    }
                    Ok(())
                })
        }
    })
    .map_err(fill_error)?;
    Ok((out, grad.then_some(g)))
}

/// Values (and optionally gradients) at points `points[i * dims + a]`, in parallel chunks.
pub fn fill_points(
    field: &Field,
    points: &[f64],
    pool: &rayon::ThreadPool,
    grad: bool,
    pb: Option<&ProgressBar>,
) -> Result<(Vec<f32>, Option<Vec<f32>>), CliError> {
    let dims = field.dims();
    let n = points.len() / dims;
    let mut out = zeroed(n, "the values")?;
    let mut g = if grad {
        zeroed(n * dims, "the gradients")?
    } else {
        Vec::new()
    };
    let per = 4096usize;
    pool.install(|| {
        if grad {
            out.par_chunks_mut(per)
                .zip(g.par_chunks_mut(per * dims))
                .enumerate()
                .try_for_each(|(j, (o, gg))| {
                    let p = &points[j * per * dims..(j * per + o.len()) * dims];
                    field.fill_points_gradient(p, o, gg)?;
                    if let Some(pb) = pb {
                        pb.inc(o.len() as u64);
                    }
                    Ok(())
                })
        } else {
            out.par_chunks_mut(per).enumerate().try_for_each(|(j, o)| {
                let p = &points[j * per * dims..(j * per + o.len()) * dims];
                field.fill_points(p, o)?;
                if let Some(pb) = pb {
                    pb.inc(o.len() as u64);
                }
                Ok(())
            })
        }
    })
    .map_err(fill_error)?;
    Ok((out, grad.then_some(g)))
}

/// Central-difference gradient of a 2D image of values (d value / d x per input unit), for
/// recipes without an analytic gradient. Interleaved like the core's, 2 per sample.
pub fn finite_gradient(v: &[f32], w: usize, h: usize, step: [f64; 2]) -> Vec<f32> {
    let mut g = vec![0.0f32; w * h * 2];
    for y in 0..h {
        for x in 0..w {
            let (x0, x1) = (x.saturating_sub(1), (x + 1).min(w - 1));
            let (y0, y1) = (y.saturating_sub(1), (y + 1).min(h - 1));
            let dx = ((x1 - x0) as f64 * step[0]) as f32;
            let dy = ((y1 - y0) as f64 * step[1]) as f32;
            let i = y * w + x;
            g[i * 2] = if dx != 0.0 {
                (v[y * w + x1] - v[y * w + x0]) / dx
            } else {
                0.0
            };
            g[i * 2 + 1] = if dy != 0.0 {
                (v[y1 * w + x] - v[y0 * w + x]) / dy
            } else {
                0.0
            };
        }
    }
    g
}
