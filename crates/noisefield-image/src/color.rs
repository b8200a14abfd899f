//! Colour gradients, shading and the classic value effects, as pure functions.
//!
//! This module does no I/O and has no dependencies, so every front end (the CLI, the Python
//! package) turns the same field values into the same pixels. All arithmetic is float32 in a
//! fixed order with only IEEE-754 add, sub, mul, div and sqrt (correctly rounded everywhere) and
//! the project's own sine ([`noisefield::detmath::sin_turns`]), so the bytes do not depend on the
//! platform's libm.
//!
//! * [`Gradient`]: colour stops, the presets `gray sky clouds terrain ocean marble wood fire lava
//!   ice`, and custom stops such as `0:#001040,0.5:#2080ff,1:#ffffff` ([`Gradient::parse`]).
//! * [`colorize`]: values in `[lo, hi]` to 8-bit RGB.
//! * [`hillshade`], [`shade_rgb`], [`normal_map`]: lighting from analytic gradients.
//! * [`marble`], [`wood`]: Perlin's value transforms, `sin(x f + turbulence)` and rings.

use noisefield::detmath::sin_turns;
use noisefield::lanes::Scalar;

/// The names of the built-in gradients, in the order `info` lists them.
pub const PRESETS: [&str; 10] = [
    "gray", "sky", "clouds", "terrain", "ocean", "marble", "wood", "fire", "lava", "ice",
];

/// A piecewise-linear colour gradient over `[0, 1]`: stops `(position, rgb)` with
/// non-decreasing positions, the first at 0 and the last at 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Gradient {
    stops: Vec<(f32, [u8; 3])>,
}

/// A problem with a gradient description; the message names the stop, the value and what is
/// allowed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColorError(pub String);

impl std::fmt::Display for ColorError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ColorError {}

const fn rgb(hex: u32) -> [u8; 3] {
    [(hex >> 16) as u8, (hex >> 8) as u8, hex as u8]
}

fn preset_stops(name: &str) -> Option<&'static [(f32, [u8; 3])]> {
    Some(match name {
        "gray" | "grey" => {
            const S: &[(f32, [u8; 3])] = &[(0.0, rgb(0x000000)), (1.0, rgb(0xffffff))];
            S
        }
        // The lecture's sky: deep blue through light blue to white clouds.
        "sky" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x1848a0)),
                (0.4, rgb(0x3a78d8)),
                (0.62, rgb(0xa8c8f0)),
                (0.8, rgb(0xf0f4fa)),
                (1.0, rgb(0xffffff)),
            ];
            S
        }
        "clouds" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x2a3040)),
                (0.45, rgb(0x7a8498)),
                (0.75, rgb(0xd8dce4)),
                (1.0, rgb(0xffffff)),
            ];
            S
        }
        // Sea level at 0.5: deep water, shallows, sand, grass, forest, rock, snow.
        "terrain" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x001a50)),
                (0.42, rgb(0x1060c0)),
                (0.5, rgb(0x40a0e0)),
                (0.5, rgb(0xe0d090)),
                (0.54, rgb(0xd8c880)),
                (0.58, rgb(0x58a838)),
                (0.7, rgb(0x2a6a20)),
                (0.8, rgb(0x7a6040)),
                (0.9, rgb(0x9a9690)),
                (0.95, rgb(0xf4f4f4)),
                (1.0, rgb(0xffffff)),
            ];
            S
        }
        "ocean" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x000818)),
                (0.5, rgb(0x004890)),
                (0.85, rgb(0x2090d0)),
                (1.0, rgb(0x90e8ff)),
            ];
            S
        }
        "marble" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x2a2a38)),
                (0.12, rgb(0x6a6a7c)),
                (0.35, rgb(0xd2d0ca)),
                (1.0, rgb(0xfcfaf4)),
            ];
            S
        }
        "wood" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x4a2608)),
                (0.55, rgb(0x9a5c26)),
                (1.0, rgb(0xdca060)),
            ];
            S
        }
        "fire" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x000000)),
                (0.3, rgb(0x700000)),
                (0.55, rgb(0xe83800)),
                (0.8, rgb(0xffb000)),
                (1.0, rgb(0xffffd0)),
            ];
            S
        }
        "lava" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x0c0000)),
                (0.45, rgb(0x500000)),
                (0.7, rgb(0xd02800)),
                (0.88, rgb(0xff8800)),
                (1.0, rgb(0xffff80)),
            ];
            S
        }
        "ice" => {
            const S: &[(f32, [u8; 3])] = &[
                (0.0, rgb(0x002038)),
                (0.45, rgb(0x3878b0)),
                (0.75, rgb(0xa8d8f0)),
                (1.0, rgb(0xffffff)),
            ];
            S
        }
        _ => return None,
    })
}

fn parse_hex(s: &str) -> Option<[u8; 3]> {
    let h = s.strip_prefix('#')?;
    if !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let v = u32::from_str_radix(h, 16).ok()?;
    match h.len() {
        6 => Some(rgb(v)),
        3 => {
            let r = ((v >> 8) & 15) as u8;
            let g = ((v >> 4) & 15) as u8;
            let b = (v & 15) as u8;
            Some([r * 17, g * 17, b * 17])
        }
        _ => None,
    }
}

impl Gradient {
    /// A built-in gradient by name (see [`PRESETS`]; `grey` is accepted for `gray`).
    pub fn preset(name: &str) -> Option<Gradient> {
        preset_stops(name).map(|s| Gradient { stops: s.to_vec() })
    }

    /// Build from explicit stops. Positions must be finite, in `[0, 1]` and non-decreasing, with
    /// at least two stops, the first at 0 and the last at 1.
    pub fn from_stops(stops: Vec<(f32, [u8; 3])>) -> Result<Gradient, ColorError> {
        if stops.len() < 2 {
            return Err(ColorError(format!(
                "colour stops: {} given; at least 2 needed (e.g. 0:#000000,1:#ffffff)",
                stops.len()
            )));
        }
        let mut prev = 0.0f32;
        for (i, &(p, _)) in stops.iter().enumerate() {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(ColorError(format!(
                    "colour stop {i}: position {p}; allowed 0 to 1"
                )));
            }
            if p < prev {
                return Err(ColorError(format!(
                    "colour stop {i}: position {p} is below the previous stop's {prev}; positions \
                     must not decrease"
                )));
            }
            prev = p;
        }
        if stops[0].0 != 0.0 || stops[stops.len() - 1].0 != 1.0 {
            return Err(ColorError(format!(
                "colour stops: the first stop must be at 0 and the last at 1 (got {} and {})",
                stops[0].0,
                stops[stops.len() - 1].0
            )));
        }
        Ok(Gradient { stops })
    }

    /// A preset name, or custom stops `POS:#RRGGBB,POS:#RRGGBB,...` (`#RGB` also accepted).
    pub fn parse(spec: &str) -> Result<Gradient, ColorError> {
        let spec = spec.trim();
        if let Some(g) = Gradient::preset(spec) {
            return Ok(g);
        }
        if !spec.contains(':') {
            return Err(ColorError(format!(
                "colour `{spec}` is neither a preset ({}) nor stops like 0:#001040,0.5:#2080ff,1:#ffffff",
                PRESETS.join(", ")
            )));
        }
        let mut stops = Vec::new();
        for (i, part) in spec.split(',').enumerate() {
            let part = part.trim();
            let Some((pos, col)) = part.split_once(':') else {
                return Err(ColorError(format!(
                    "colour stop {i}: `{part}` is not POSITION:#RRGGBB (e.g. 0.5:#2080ff)"
                )));
            };
            let p: f32 = pos.trim().parse().map_err(|_| {
                ColorError(format!(
                    "colour stop {i}: position `{}` is not a number; allowed 0 to 1",
                    pos.trim()
                ))
            })?;
            let c = parse_hex(col.trim()).ok_or_else(|| {
                ColorError(format!(
                    "colour stop {i}: colour `{}` is not #RRGGBB or #RGB hex",
                    col.trim()
                ))
            })?;
            stops.push((p, c));
        }
        Gradient::from_stops(stops)
    }

    /// The stops.
    pub fn stops(&self) -> &[(f32, [u8; 3])] {
        &self.stops
    }

    /// The colour at `t` (clamped to `[0, 1]`; NaN maps to the first stop). Each channel is
    /// `c0 + (c1 - c0) * u` in f32 with `u` the position inside the segment, rounded half up.
    pub fn at(&self, t: f32) -> [u8; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let s = &self.stops;
        // The last segment whose start is <= t (so a repeated position is a hard edge).
        let mut k = 0;
        for (i, w) in s.windows(2).enumerate() {
            if w[0].0 <= t {
                k = i;
            }
            if w[1].0 > t {
                break;
            }
        }
        let (p0, c0) = s[k];
        let (p1, c1) = s[k + 1];
        let u = if p1 > p0 {
            ((t - p0) / (p1 - p0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let mut out = [0u8; 3];
        for ch in 0..3 {
            let a = c0[ch] as f32;
            let b = c1[ch] as f32;
            let v = a + (b - a) * u;
            out[ch] = (v + 0.5).floor().clamp(0.0, 255.0) as u8;
        }
        out
    }
}

/// Map `values` from `[lo, hi]` to `[0, 1]` (clamped; `lo == hi` gives 0) and through the
/// gradient. `t = (v - lo) / (hi - lo)` in f32.
pub fn colorize(values: &[f32], lo: f32, hi: f32, gradient: &Gradient) -> Vec<[u8; 3]> {
    let span = hi - lo;
    values
        .iter()
        .map(|&v| {
            let t = if span > 0.0 { (v - lo) / span } else { 0.0 };
            gradient.at(t)
        })
        .collect()
}

/// The default light: from the upper left (north-west on a map), 45 degrees above the horizon,
/// as a unit vector in image axes (x right, y down, z out of the screen).
pub const DEFAULT_LIGHT: [f32; 3] = [-0.5, -0.5, core::f32::consts::FRAC_1_SQRT_2];

/// The unit surface normal of a height field `z = z_scale * value(x, y)` from its gradient
/// `(gx, gy)` (d value / d x in input units, image axes x right, y down).
#[inline]
pub fn surface_normal(gx: f32, gy: f32, z_scale: f32) -> [f32; 3] {
    let nx = -z_scale * gx;
    let ny = -z_scale * gy;
    let len = (nx * nx + ny * ny + 1.0).sqrt();
    if !(len.is_finite() && len > 0.0) {
        return [0.0, 0.0, 1.0];
    }
    [nx / len, ny / len, 1.0 / len]
}

/// Lambert shading in `[0, 1]` of each sample of a height field: `max(0, n . light)`.
///
/// `grad` is interleaved as the core fills it, `grad[s * dims + a]`; axes 0 and 1 are used.
/// `light` should be a unit vector (see [`DEFAULT_LIGHT`]).
pub fn hillshade(grad: &[f32], dims: usize, z_scale: f32, light: [f32; 3]) -> Vec<f32> {
    if dims < 2 {
        return vec![1.0; grad.len() / dims.max(1)];
    }
    grad.chunks_exact(dims)
        .map(|g| {
            let n = surface_normal(g[0], g[1], z_scale);
            let d = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
            if d > 0.0 { d } else { 0.0 }
        })
        .collect()
}

/// Multiply colours by `ambient + (1 - ambient) * shade`, shade in `[0, 1]`.
pub fn shade_rgb(rgb: &[[u8; 3]], shade: &[f32], ambient: f32) -> Vec<[u8; 3]> {
    rgb.iter()
        .zip(shade)
        .map(|(c, &s)| {
            let k = ambient + (1.0 - ambient) * s;
            let mut o = [0u8; 3];
            for ch in 0..3 {
                o[ch] = (c[ch] as f32 * k + 0.5).floor().clamp(0.0, 255.0) as u8;
            }
            o
        })
        .collect()
}

/// A tangent-space normal map (OpenGL convention: red = +x right, green = +y up, blue = +z),
/// each component `n * 0.5 + 0.5` scaled to 0..255. `grad` as in [`hillshade`] (image axes, y
/// down; the green channel is flipped to y up).
pub fn normal_map(grad: &[f32], dims: usize, z_scale: f32) -> Vec<[u8; 3]> {
    let enc = |c: f32| ((c * 0.5 + 0.5) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8;
    grad.chunks_exact(dims.max(1))
        .map(|g| {
            let gy = if dims >= 2 { g[1] } else { 0.0 };
            let n = surface_normal(g[0], gy, z_scale);
            [enc(n[0]), enc(-n[1]), enc(n[2])]
        })
        .collect()
}

/// Perlin's marble: `0.5 + 0.5 * sin(2 pi (coord * frequency + strength * value))`, in `[0, 1]`.
/// `coord` is the input coordinate along the veins' axis (input units), `frequency` the stripes
/// per input unit, `value` the turbulence. Uses the project's own sine.
#[inline]
pub fn marble(value: f32, coord: f64, frequency: f64, strength: f32) -> f32 {
    // The stripe phase in f64, reduced to [0, 1) before going to f32, so marble far from the
    // origin keeps its precision.
    let ph = coord * frequency;
    let ph = (ph - ph.floor()) as f32;
    let s = sin_turns::<Scalar>(ph + strength * value);
    (0.5 + 0.5 * s).clamp(0.0, 1.0)
}

/// Wood rings: `fract(radius * frequency + strength * value)`, in `[0, 1)`. `radius` is the
/// distance from the trunk's axis (input units), `frequency` rings per input unit.
#[inline]
pub fn wood(value: f32, radius: f64, frequency: f64, strength: f32) -> f32 {
    let ph = radius * frequency;
    let ph = (ph - ph.floor()) as f32;
    let v = ph + strength * value;
    let f = v - v.floor();
    if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_exist_and_span_their_ends() {
        for p in PRESETS {
            let g = Gradient::preset(p).unwrap();
            assert_eq!(g.at(0.0), g.stops()[0].1, "{p}");
            assert_eq!(g.at(1.0), g.stops().last().unwrap().1, "{p}");
        }
        let g = Gradient::preset("gray").unwrap();
        assert_eq!(g.at(0.5), [128, 128, 128]);
    }

    #[test]
    fn custom_stops_parse_and_errors_name_the_stop() {
        let g = Gradient::parse("0:#001040,0.5:#2080ff,1:#fff").unwrap();
        assert_eq!(g.stops().len(), 3);
        assert_eq!(g.at(0.5), [0x20, 0x80, 0xff]);
        assert_eq!(g.at(1.0), [255, 255, 255]);
        let e = Gradient::parse("0:#001040,1.5:#ffffff").unwrap_err();
        assert!(
            e.0.contains("stop 1") && e.0.contains("1.5") && e.0.contains("0 to 1"),
            "{e}"
        );
        let e = Gradient::parse("0:#00104,1:#ffffff").unwrap_err();
        assert!(e.0.contains("#00104"), "{e}");
        let e = Gradient::parse("plasma").unwrap_err();
        assert!(e.0.contains("plasma") && e.0.contains("terrain"), "{e}");
        assert!(Gradient::parse("0:#000000,0.6:#ffffff,0.4:#ff0000,1:#000000").is_err());
    }

    #[test]
    fn colorize_clamps_and_handles_nan() {
        let g = Gradient::preset("gray").unwrap();
        let c = colorize(&[-5.0, -1.0, 1.0, 7.0, f32::NAN], -1.0, 1.0, &g);
        assert_eq!(c, vec![[0; 3], [0; 3], [255; 3], [255; 3], [0; 3]]);
    }

    #[test]
    fn flat_ground_faces_up() {
        let s = hillshade(&[0.0, 0.0], 2, 1.0, DEFAULT_LIGHT);
        assert!((s[0] - DEFAULT_LIGHT[2]).abs() < 1e-6);
        let n = normal_map(&[0.0, 0.0], 2, 1.0);
        assert_eq!(n[0], [128, 128, 255]);
        // A slope rising to the right faces left: red below the middle.
        let n = normal_map(&[1.0, 0.0], 2, 1.0);
        assert!(n[0][0] < 128);
    }

    #[test]
    fn marble_and_wood_stay_in_range() {
        for i in 0..1000 {
            let v = i as f32 / 500.0 - 1.0;
            let m = marble(v, i as f64 * 3.7, 0.05, 4.0);
            let w = wood(v, i as f64 * 1.3, 0.1, 2.0);
            assert!((0.0..=1.0).contains(&m) && (0.0..1.0).contains(&w) || w == 1.0);
        }
    }
}
