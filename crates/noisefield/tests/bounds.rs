//! The scale constants of perlin and simplex are suprema of the unscaled sums: repeat the search
//! that found them (a grid search over the cell, every corner taking its best gradient) and check
//! that no grid point exceeds them and that the best one comes close.

use noisefield::kinds::{perlin, simplex};
use noisefield::lattice::gradient_set;
use noisefield::recipe::Interp;

fn curve(i: Interp, t: f64) -> f64 {
    match i {
        Interp::Lerp => t,
        Interp::Smerp => 3.0 * t * t - 2.0 * t * t * t,
        Interp::Quintic => t * t * t * (t * (t * 6.0 - 15.0) + 10.0),
        Interp::Cosine => (1.0 - (core::f64::consts::PI * t).cos()) / 2.0,
    }
}

fn best_dot(grads: &[[f32; 4]], d: &[f64]) -> f64 {
    grads
        .iter()
        .map(|g| g.iter().zip(d).map(|(&a, &b)| a as f64 * b).sum::<f64>())
        .fold(f64::MIN, f64::max)
}

/// All points of an n^d grid over [0, 1)^d (cell-centred).
fn points(d: usize, n: usize) -> impl Iterator<Item = Vec<f64>> {
    (0..n.pow(d as u32)).map(move |mut i| {
        (0..d)
            .map(|_| {
                let k = i % n;
                i /= n;
                (k as f64 + 0.5) / n as f64
            })
            .collect()
    })
}

fn perlin_bound(d: usize, interp: Interp, f: &[f64]) -> f64 {
    let (_, grads) = gradient_set(d);
    let mut total = 0.0;
    for c in 0..(1 << d) {
        let mut w = 1.0;
        let mut off = vec![0.0; d];
        for a in 0..d {
            let s = curve(interp, f[a]);
            if (c >> a) & 1 == 1 {
                w *= s;
                off[a] = f[a] - 1.0;
            } else {
                w *= 1.0 - s;
                off[a] = f[a];
            }
        }
        total += w * best_dot(&grads, &off);
    }
    total
}

fn simplex_bound(d: usize, tiling: bool, fv: &[f64]) -> f64 {
    let (_, grads) = gradient_set(d);
    let g = if tiling { 0.0 } else { simplex::skew(d).1 };
    let sum: f64 = fv.iter().sum();
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| fv[b].partial_cmp(&fv[a]).unwrap().then(a.cmp(&b)));
    let mut off = vec![0.0; d];
    let mut total = 0.0;
    for j in 0..=d {
        if j > 0 {
            off[order[j - 1]] = 1.0;
        }
        let dj: Vec<f64> = (0..d)
            .map(|a| fv[a] - g * sum - off[a] + j as f64 * g)
            .collect();
        let t = (0.5 - dj.iter().map(|x| x * x).sum::<f64>()).max(0.0);
        total += t.powi(4) * best_dot(&grads, &dj);
    }
    total
}

#[test]
fn perlin_suprema() {
    for d in 1..=4 {
        let n = [801, 121, 41, 15][d - 1];
        for (ci, interp) in [Interp::Lerp, Interp::Smerp, Interp::Quintic, Interp::Cosine]
            .into_iter()
            .enumerate()
        {
            let sup = perlin::SUP[d - 1][ci];
            let best = points(d, n)
                .map(|p| perlin_bound(d, interp, &p))
                .fold(0.0, f64::max);
            assert!(best <= sup, "{d}D {interp:?}: {best} > {sup}");
            assert!(best > 0.99 * sup, "{d}D {interp:?}: {best} far below {sup}");
        }
    }
}

#[test]
fn simplex_suprema() {
    for d in 1..=4 {
        let n = [4001, 301, 61, 19][d - 1];
        {
            let tiling = false;
            let sup = simplex::SUP[d - 1];
            let best = points(d, n)
                .map(|p| simplex_bound(d, tiling, &p))
                .fold(0.0, f64::max);
            assert!(best <= sup, "{d}D tiling={tiling}: {best} > {sup}");
            assert!(
                best > 0.97 * sup,
                "{d}D tiling={tiling}: {best} far below {sup}"
            );
        }
    }
}
