//! Reference compatibility: reproduce two published implementations value for value.
//!
//! * `perlin2002`: Ken Perlin's "Improved Noise" reference (Java, 2002): his permutation of
//!   0..255, the 12 cube-edge gradients chosen by `hash & 15` (with 4 repeated), the quintic
//!   fade, unscaled output (about [-1.04, 1.04]); 3D only. Repeats every 256 cells.
//! * `gustavson2005`: Stefan Gustavson's "Simplex noise demystified" reference (Java, 2005):
//!   the same permutation, `grad3` (the 12 edges) chosen by `perm[...] % 12`, kernel radius
//!   0.5 (2D) and 0.6 (3D), scale 70 (2D) and 32 (3D), and its `fastfloor`, which puts exact
//!   non-positive integers in the cell below. 2D and 3D.
//!
//! Unlike the project's own kernels, these follow their references in float64 throughout and
//! round the result once to float32, so they match the references to float32 rounding (well
//! within the 1e-6 promised). They are scalar-only by design: they exist for comparison, not
//! for speed. They take the lattice coordinate `u = x * frequency` directly.

use crate::error::Error;
use crate::hash::LatticeHash;
use crate::kinds::LayerSpec;
use crate::kinds::{Batch, Kernel};
use crate::lanes::Lane;
use crate::lattice::MAX_LATTICE;
use crate::recipe::OutputRange;

/// Ken Perlin's permutation of 0..255, as published with Improved Noise (2002).
pub const PERLIN_PERMUTATION: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// `p[i] = PERLIN_PERMUTATION[i & 255]` for i < 512, as the references double the table.
#[inline(always)]
fn p(i: usize) -> usize {
    PERLIN_PERMUTATION[i & 255] as usize
}

/// Perlin 2002 `grad`: the low 4 bits of the hash pick one of 12 edge gradients (4 repeated).
#[inline(always)]
fn grad_perlin(hash: usize, x: f64, y: f64, z: f64) -> f64 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

#[inline(always)]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline(always)]
fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

/// The domain every kind has: lattice coordinates below 2^52 in magnitude (NaN outside, as for
/// the project's own kernels). Within it the references' integer cells and sums of cells stay
/// far inside 64 bits.
#[inline(always)]
fn in_domain(u: &[f64]) -> bool {
    u.iter().all(|x| x.abs() < MAX_LATTICE)
}

/// Improved Noise at lattice coordinate `u` (3D; other dimensions are refused by the recipe).
pub fn perlin2002<const D: usize, const GRAD: bool>(u: &[f64; D]) -> Option<(f32, [f32; D])> {
    let c = |a: usize| if a < D { u[a] } else { 0.0 };
    let (mut x, mut y, mut z) = (c(0), c(1), c(2));
    if !in_domain(&[x, y, z]) {
        return None;
    }
    let (fx, fy, fz) = (x.floor(), y.floor(), z.floor());
    let xi = (fx.rem_euclid(256.0)) as usize;
    let yi = (fy.rem_euclid(256.0)) as usize;
    let zi = (fz.rem_euclid(256.0)) as usize;
    x -= fx;
    y -= fy;
    z -= fz;
    let (uu, vv, ww) = (fade(x), fade(y), fade(z));
    let a = p(xi) + yi;
    let aa = p(a) + zi;
    let ab = p(a + 1) + zi;
    let b = p(xi + 1) + yi;
    let ba = p(b) + zi;
    let bb = p(b + 1) + zi;
    let r = lerp(
        ww,
        lerp(
            vv,
            lerp(
                uu,
                grad_perlin(p(aa), x, y, z),
                grad_perlin(p(ba), x - 1.0, y, z),
            ),
            lerp(
                uu,
                grad_perlin(p(ab), x, y - 1.0, z),
                grad_perlin(p(bb), x - 1.0, y - 1.0, z),
            ),
        ),
        lerp(
            vv,
            lerp(
                uu,
                grad_perlin(p(aa + 1), x, y, z - 1.0),
                grad_perlin(p(ba + 1), x - 1.0, y, z - 1.0),
            ),
            lerp(
                uu,
                grad_perlin(p(ab + 1), x, y - 1.0, z - 1.0),
                grad_perlin(p(bb + 1), x - 1.0, y - 1.0, z - 1.0),
            ),
        ),
    );
    Some((r as f32, [0.0; D]))
}

/// Gustavson's `grad3`: the 12 cube edges, in his order.
const GRAD3: [[f64; 3]; 12] = [
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, -1.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
];

/// Gustavson's `fastfloor`: `(int) x` for x > 0, else `(int) x - 1` (so 0 and the negative
/// integers land one cell low; reproduced on purpose).
#[inline(always)]
fn fastfloor(x: f64) -> i64 {
    let t = x as i64;
    if x > 0.0 { t } else { t - 1 }
}

/// Simplex noise as in "Simplex noise demystified" at lattice coordinate `u` (2D or 3D).
pub fn gustavson2005<const D: usize>(u: &[f64; D]) -> Option<(f32, [f32; D])> {
    if !in_domain(u) {
        return None;
    }
    let v = if D == 2 {
        simplex2(u[0], u[1])
    } else {
        simplex3(u[0], u[1], u.get(2).copied().unwrap_or(0.0))
    };
    Some((v as f32, [0.0; D]))
}

fn simplex2(xin: f64, yin: f64) -> f64 {
    let f2 = 0.5 * (3.0f64.sqrt() - 1.0);
    let g2 = (3.0 - 3.0f64.sqrt()) / 6.0;
    let s = (xin + yin) * f2;
    let i = fastfloor(xin + s);
    let j = fastfloor(yin + s);
    let t = (i + j) as f64 * g2;
    let x0 = xin - (i as f64 - t);
    let y0 = yin - (j as f64 - t);
    let (i1, j1) = if x0 > y0 { (1, 0) } else { (0, 1) };
    let x1 = x0 - i1 as f64 + g2;
    let y1 = y0 - j1 as f64 + g2;
    let x2 = x0 - 1.0 + 2.0 * g2;
    let y2 = y0 - 1.0 + 2.0 * g2;
    let ii = (i & 255) as usize;
    let jj = (j & 255) as usize;
    let gi0 = p(ii + p(jj)) % 12;
    let gi1 = p(ii + i1 + p(jj + j1)) % 12;
    let gi2 = p(ii + 1 + p(jj + 1)) % 12;
    let corner = |g: usize, x: f64, y: f64| {
        let t = 0.5 - x * x - y * y;
        if t < 0.0 {
            0.0
        } else {
            let t = t * t;
            t * t * (GRAD3[g][0] * x + GRAD3[g][1] * y)
        }
    };
    70.0 * (corner(gi0, x0, y0) + corner(gi1, x1, y1) + corner(gi2, x2, y2))
}

fn simplex3(xin: f64, yin: f64, zin: f64) -> f64 {
    let f3 = 1.0 / 3.0;
    let g3 = 1.0 / 6.0;
    let s = (xin + yin + zin) * f3;
    let i = fastfloor(xin + s);
    let j = fastfloor(yin + s);
    let k = fastfloor(zin + s);
    let t = (i + j + k) as f64 * g3;
    let x0 = xin - (i as f64 - t);
    let y0 = yin - (j as f64 - t);
    let z0 = zin - (k as f64 - t);
    let (i1, j1, k1, i2, j2, k2) = if x0 >= y0 {
        if y0 >= z0 {
            (1, 0, 0, 1, 1, 0)
        } else if x0 >= z0 {
            (1, 0, 0, 1, 0, 1)
        } else {
            (0, 0, 1, 1, 0, 1)
        }
    } else if y0 < z0 {
        (0, 0, 1, 0, 1, 1)
    } else if x0 < z0 {
        (0, 1, 0, 0, 1, 1)
    } else {
        (0, 1, 0, 1, 1, 0)
    };
    let x1 = x0 - i1 as f64 + g3;
    let y1 = y0 - j1 as f64 + g3;
    let z1 = z0 - k1 as f64 + g3;
    let x2 = x0 - i2 as f64 + 2.0 * g3;
    let y2 = y0 - j2 as f64 + 2.0 * g3;
    let z2 = z0 - k2 as f64 + 2.0 * g3;
    let x3 = x0 - 1.0 + 3.0 * g3;
    let y3 = y0 - 1.0 + 3.0 * g3;
    let z3 = z0 - 1.0 + 3.0 * g3;
    let ii = (i & 255) as usize;
    let jj = (j & 255) as usize;
    let kk = (k & 255) as usize;
    let gi0 = p(ii + p(jj + p(kk))) % 12;
    let gi1 = p(ii + i1 + p(jj + j1 + p(kk + k1))) % 12;
    let gi2 = p(ii + i2 + p(jj + j2 + p(kk + k2))) % 12;
    let gi3 = p(ii + 1 + p(jj + 1 + p(kk + 1))) % 12;
    let corner = |g: usize, x: f64, y: f64, z: f64| {
        let t = 0.6 - x * x - y * y - z * z;
        if t < 0.0 {
            0.0
        } else {
            let t = t * t;
            t * t * (GRAD3[g][0] * x + GRAD3[g][1] * y + GRAD3[g][2] * z)
        }
    };
    32.0 * (corner(gi0, x0, y0, z0)
        + corner(gi1, x1, y1, z1)
        + corner(gi2, x2, y2, z2)
        + corner(gi3, x3, y3, z3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_permutation() {
        let mut s: Vec<u8> = PERLIN_PERMUTATION.to_vec();
        s.sort();
        assert_eq!(s, (0..=255).collect::<Vec<u8>>());
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is the reference's test input, not pi
    fn perlin_reference_value() {
        // The value Ken Perlin's reference gives at (3.14, 42, 7), widely quoted with it.
        let (v, _) = perlin2002::<3, false>(&[3.14, 42.0, 7.0]).unwrap();
        assert!((v as f64 - 0.136_919_958_784_000_12).abs() < 1e-7, "{v}");
    }
}

/// The references' own kernels, evaluated lane by lane in f64 on the octave's lattice
/// coordinates (they split nothing and read no noisefield hash); a lane beyond their domain is
/// marked NaN.
macro_rules! reference_kernel {
    ($(#[$doc:meta])* $name:ident, $eval:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name;

        impl Kernel for $name {
            const GRADIENT: bool = false;
            const HASHED: bool = false;
            const CLAMPED: bool = false;

            fn compile(_: &LayerSpec) -> Result<Self, Error> {
                Ok($name)
            }

            /// Signed, as the references are, and not clamped ([`Kernel::CLAMPED`]).
            const NATIVE: OutputRange = OutputRange::Signed;

            #[inline(always)]
            fn octave<L: Lane, H: LatticeHash, const D: usize, const GRAD: bool>(
                &self,
                b: Batch<'_, L, H, D>,
            ) -> (L::F, [L::F; D]) {
                let mut v = L::scratch(0.0f32);
                for i in 0..L::N {
                    let mut x = [0.0f64; D];
                    for a in 0..D {
                        x[a] = b.u[a].as_ref()[i];
                    }
                    match $eval(&x) {
                        Some((value, _)) => v.as_mut()[i] = value,
                        None => b.nan.as_mut()[i] = true,
                    }
                }
                (L::load(v.as_ref()), [L::splat(0.0); D])
            }
        }
    };
}

reference_kernel!(
    /// `compat: "perlin2002"`: Ken Perlin's Improved Noise, 3D ([`perlin2002`]).
    Perlin2002,
    perlin2002::<D, false>
);
reference_kernel!(
    /// `compat: "gustavson2005"`: Gustavson's simplex reference, 2D and 3D ([`gustavson2005`]).
    Gustavson2005,
    gustavson2005::<D>
);
