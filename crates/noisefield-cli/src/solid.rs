//! `solid`: the lecture's 3D solid textures. A sphere or a cube is ray-cast orthographically;
//! each visible surface point samples 3D noise at its position in the object (so the texture is
//! carved out of a solid block, not wrapped around it), is coloured and lit.

use crate::recipe_args::RecipeFlags;
use crate::render::{EffectArg, Look, report_seed};
use crate::{CliError, Common, fill, output};
use clap::{Args, ValueEnum};
use noisefield::Field;
use noisefield_image::color::{self, Gradient};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shape {
    Sphere,
    Cube,
}

#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SolidArgs {
    #[command(flatten)]
    pub recipe: RecipeFlags,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// The object.
    #[arg(long, value_enum, default_value = "sphere")]
    pub shape: Shape,
    /// Image width and height in pixels, 8 to 8192.
    #[arg(long, short = 's', default_value_t = 512)]
    pub size: usize,
    /// The object's radius (half the cube's side) in the field's input units (default: 3
    /// lattice cells).
    #[arg(long)]
    pub radius: Option<f64>,
    /// Turn the object about the vertical axis, in degrees.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub yaw: f64,
    /// Tilt the object towards the viewer, in degrees.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub pitch: f64,
    #[command(flatten)]
    pub look: Look,
}

/// A rendered object: per pixel, the object-space surface point and the world normal, or none.
pub struct Hits {
    pub size: usize,
    /// Object-space points of the hit pixels, 3 per hit (unit object).
    pub points: Vec<f64>,
    /// World-space unit normals of the hit pixels.
    pub normals: Vec<[f32; 3]>,
    /// Pixel index of each hit.
    pub pixels: Vec<usize>,
}

fn rot(yaw: f64, pitch: f64) -> [[f64; 3]; 3] {
    let (sy, cy) = yaw.to_radians().sin_cos();
    let (sp, cp) = pitch.to_radians().sin_cos();
    // R = Rx(pitch) * Ry(yaw): object -> world.
    let ry = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (0..3).map(|k| rx[i][k] * ry[k][j]).sum();
        }
    }
    r
}

/// Ray-cast the unit sphere or the cube `[-0.6, 0.6]^3` (fits the frame when turned).
pub fn cast(shape: Shape, size: usize, yaw: f64, pitch: f64) -> Hits {
    let r = rot(yaw, pitch);
    let to_obj = |v: [f64; 3]| -> [f64; 3] {
        // R^T v
        [
            r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
            r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
            r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
        ]
    };
    let to_world = |v: [f64; 3]| -> [f64; 3] {
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    };
    let mut hits = Hits {
        size,
        points: Vec::new(),
        normals: Vec::new(),
        pixels: Vec::new(),
    };
    let margin = 1.08;
    for py in 0..size {
        for px in 0..size {
            let u = ((px as f64 + 0.5) / size as f64 * 2.0 - 1.0) * margin;
            let v = -((py as f64 + 0.5) / size as f64 * 2.0 - 1.0) * margin;
            let (p, n) = match shape {
                Shape::Sphere => {
                    let q = 1.0 - u * u - v * v;
                    if q < 0.0 {
                        continue;
                    }
                    let w = [u, v, q.sqrt()];
                    (to_obj(w), w)
                }
                Shape::Cube => {
                    let s = 0.6;
                    let o = to_obj([u, v, 5.0]);
                    let d = to_obj([0.0, 0.0, -1.0]);
                    let mut tmin = f64::NEG_INFINITY;
                    let mut tmax = f64::INFINITY;
                    let mut axis = 0;
                    for a in 0..3 {
                        if d[a].abs() < 1e-12 {
                            if o[a].abs() > s {
                                tmin = f64::INFINITY;
                            }
                            continue;
                        }
                        let t1 = (-s - o[a]) / d[a];
                        let t2 = (s - o[a]) / d[a];
                        let (lo, hi) = if t1 < t2 { (t1, t2) } else { (t2, t1) };
                        if lo > tmin {
                            tmin = lo;
                            axis = a;
                        }
                        tmax = tmax.min(hi);
                    }
                    if !(tmin <= tmax && tmin.is_finite()) {
                        continue;
                    }
                    let p = [o[0] + tmin * d[0], o[1] + tmin * d[1], o[2] + tmin * d[2]];
                    let mut nn = [0.0; 3];
                    nn[axis] = if d[axis] > 0.0 { -1.0 } else { 1.0 };
                    (p, to_world(nn))
                }
            };
            hits.points.extend_from_slice(&p);
            hits.normals.push([n[0] as f32, n[1] as f32, n[2] as f32]);
            hits.pixels.push(py * size + px);
        }
    }
    hits
}

/// Light and colour the hits: Lambert plus a little Blinn-Phong highlight, on a dark backdrop.
pub fn shade(hits: &Hits, rgb: &[[u8; 3]]) -> Vec<[u8; 3]> {
    let n = hits.size;
    let mut img: Vec<[u8; 3]> = (0..n * n)
        .map(|i| {
            let y = (i / n) as f32 / n as f32;
            let g = (38.0 - 18.0 * y) as u8;
            [g, g, g + 6]
        })
        .collect();
    let l = {
        let v = [-0.45f32, 0.6, 0.66];
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / len, v[1] / len, v[2] / len]
    };
    let hv = {
        let v = [l[0], l[1], l[2] + 1.0];
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / len, v[1] / len, v[2] / len]
    };
    for (k, &pix) in hits.pixels.iter().enumerate() {
        let nm = hits.normals[k];
        let d = (nm[0] * l[0] + nm[1] * l[1] + nm[2] * l[2]).max(0.0);
        let s = (nm[0] * hv[0] + nm[1] * hv[1] + nm[2] * hv[2])
            .max(0.0)
            .powi(40);
        let c = rgb[k];
        let mut o = [0u8; 3];
        for ch in 0..3 {
            let v = c[ch] as f32 * (0.22 + 0.78 * d) + 70.0 * s;
            o[ch] = v.round().clamp(0.0, 255.0) as u8;
        }
        img[pix] = o;
    }
    img
}

/// Render a solid texture image: hits, noise at the scaled points, effect, colour, light.
#[allow(clippy::too_many_arguments)]
pub fn render_solid(
    field: &Field,
    shape: Shape,
    size: usize,
    radius: f64,
    yaw: f64,
    pitch: f64,
    look: &Look,
    gradient: &Gradient,
    pool: &rayon::ThreadPool,
) -> Result<Vec<[u8; 3]>, CliError> {
    let hits = cast(shape, size, yaw, pitch);
    let pts: Vec<f64> = hits.points.iter().map(|p| p * radius).collect();
    let (mut v, _) = fill::fill_points(field, &pts, pool, false, None)?;
    let base = field.recipe().base_frequency();
    match look.effect {
        // Wood rings around the vertical axis of the object: (x, z) in the plane.
        Some(EffectArg::Wood) => {
            look.apply_effect(&mut v, |i| (pts[i * 3], pts[i * 3 + 2]), base, (0.0, 0.0))
        }
        _ => look.apply_effect(&mut v, |i| (pts[i * 3], pts[i * 3 + 1]), base, (0.0, 0.0)),
    }
    let (lo, hi) = look.value_range(&v, field);
    let rgb = color::colorize(&v, lo, hi, gradient);
    Ok(shade(&hits, &rgb))
}

pub fn solid(a: &SolidArgs, c: &Common) -> Result<(), CliError> {
    a.look.check()?;
    if !(8..=8192).contains(&a.size) {
        return Err(CliError::usage(format!(
            "--size is {}; allowed 8 to 8192",
            a.size
        )));
    }
    for (name, v) in [("--yaw", a.yaw), ("--pitch", a.pitch)] {
        if !(v.is_finite() && v.abs() <= 360.0) {
            return Err(CliError::usage(format!(
                "{name} is {v}; allowed -360 to 360 degrees"
            )));
        }
    }
    if !output::Format::from_path(&a.output).is_ok_and(|f| f == output::Format::Png) {
        return Err(CliError::usage(format!(
            "--output `{}`: solid writes a .png image",
            a.output.display()
        )));
    }
    output::check_output(&a.output)?;
    c.check_memory(
        // Bytes per pixel at the peak: points, values, gradients, shading and RGB (measured
        // 53, rounded up).
        (a.size * a.size) as u128 * 64,
        &format!("--size {}", a.size),
    )?;
    let gradient = a
        .look
        .gradient()?
        .unwrap_or_else(|| Gradient::preset("marble").expect("marble"));
    let built = a.recipe.build(3, "perlin")?;
    if built.field.dims() != 3 {
        return Err(CliError::usage(format!(
            "--dims is {}; solid textures sample 3D noise: allowed 3",
            built.field.dims()
        )));
    }
    report_seed(c, built.random_seed);
    let radius = match a.radius {
        Some(r) if r.is_finite() && r > 0.0 && r <= 1e12 => r,
        Some(r) => {
            return Err(CliError::usage(format!(
                "--radius is {r}; allowed greater than 0, at most 1e12"
            )));
        }
        None => 3.0 / built.field.recipe().base_frequency(),
    };
    let pool = c.pool()?;
    let img = render_solid(
        &built.field,
        a.shape,
        a.size,
        radius,
        a.yaw,
        a.pitch,
        &a.look,
        &gradient,
        &pool,
    )?;
    Ok(output::save_rgb(&a.output, &img, a.size, a.size)?)
}
