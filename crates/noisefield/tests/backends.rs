//! Every backend this CPU offers gives the scalar reference's bits for whole fields: every kind,
//! dimension, hash, fractal, warp, tiling and compat mode, values and gradients, grids (with
//! widths that leave a partial last batch) and point arrays.

use noisefield::simd::Backend;
use noisefield::{Field, Grid};
use serde_json::{Value, json};

fn recipes() -> Vec<Value> {
    let mut v = Vec::new();
    for kind in ["white", "value", "perlin", "simplex", "cellular", "sines"] {
        for dims in 1..=4 {
            v.push(json!({"kind": kind, "dims": dims, "seed": 5, "wavelength": 6.5}));
            v.push(
                json!({"kind": kind, "dims": dims, "hash": "table", "wavelength": 3.0,
                          "table": {"size": 32, "noise_size": 20}, "range": "unit"}),
            );
            v.push(
                json!({"kind": kind, "dims": dims, "wavelength": 8, "period": vec![3; dims],
                          "fractal": {"type": "fbm", "octaves": 3}}),
            );
        }
        for fr in ["fbm", "ridged", "billow", "turbulence", "hybrid"] {
            v.push(json!({"kind": kind, "dims": 2, "wavelength": 11,
                          "fractal": {"type": fr, "octaves": 4, "jitter": 0.1}}));
        }
    }
    for interp in ["lerp", "smerp", "quintic", "cosine"] {
        v.push(json!({"kind": "perlin", "dims": 3, "interp": interp, "wavelength": 5}));
        v.push(json!({"kind": "value", "dims": 2, "interp": interp, "wavelength": 5}));
    }
    for m in ["euclidean", "manhattan", "chebyshev"] {
        for r in ["f1", "f2", "f2-f1", "cell"] {
            v.push(json!({"kind": "cellular", "dims": 3, "wavelength": 4,
                          "cellular": {"metric": m, "return": r}}));
        }
    }
    v.push(json!({"kind": "simplex", "dims": 2, "wavelength": 20,
                  "warp": {"amplitude": 7, "octaves": 3, "iterations": 2}}));
    v.push(
        json!({"kind": "value", "dims": 3, "wavelength": 8, "period": [2, 2, 2],
                  "warp": {"amplitude": 3, "kind": "perlin"}}),
    );
    v.push(json!({"kind": "perlin", "dims": 3, "compat": "perlin2002", "frequency": 0.11}));
    v.push(json!({"kind": "simplex", "dims": 2, "compat": "gustavson2005", "frequency": 0.13}));
    v
}

#[test]
fn every_backend_matches_the_scalar_reference() {
    let backends = Backend::available();
    println!("backends on this CPU: {backends:?}");
    for r in recipes() {
        let f = Field::from_json(&r.to_string()).unwrap();
        let d = f.dims();
        let shape: Vec<usize> = [37, 5, 3, 2][..d].to_vec();
        let g = Grid::new(&shape)
            .unwrap()
            .with_origin(&vec![-3.3; d])
            .unwrap()
            .with_step(&vec![0.77; d])
            .unwrap();
        let n = g.len();
        let mut want = vec![0.0f32; n];
        f.fill_grid_with(Backend::Scalar, &g, &mut want).unwrap();
        let mut want_grad = vec![0.0f32; n * d];
        let mut scratch = vec![0.0f32; n];
        if f.has_gradient() {
            f.fill_grid_gradient_with(Backend::Scalar, &g, &mut scratch, &mut want_grad)
                .unwrap();
        }
        // Points: the grid's coordinates plus a NaN and a far one.
        let mut pts: Vec<f64> = (0..n)
            .flat_map(|i| {
                let mut rest = i;
                (0..d)
                    .map(|a| {
                        let k = rest % shape[a];
                        rest /= shape[a];
                        g.coord(a, k)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        pts.extend(vec![f64::NAN; d]);
        pts.extend(vec![1e11 + 0.5; d]);
        let mut want_pts = vec![0.0f32; n + 2];
        f.fill_points_with(Backend::Scalar, &pts, &mut want_pts)
            .unwrap();
        assert!(want_pts[n].is_nan());
        for &b in &backends[1..] {
            let mut got = vec![0.0f32; n];
            f.fill_grid_with(b, &g, &mut got).unwrap();
            for i in 0..n {
                assert_eq!(got[i].to_bits(), want[i].to_bits(), "{b} {r} sample {i}");
            }
            let mut got_pts = vec![0.0f32; n + 2];
            f.fill_points_with(b, &pts, &mut got_pts).unwrap();
            for i in 0..n + 2 {
                assert_eq!(
                    got_pts[i].to_bits(),
                    want_pts[i].to_bits(),
                    "{b} {r} point {i}"
                );
            }
            if f.has_gradient() {
                let mut got_grad = vec![0.0f32; n * d];
                f.fill_grid_gradient_with(b, &g, &mut scratch, &mut got_grad)
                    .unwrap();
                for i in 0..n * d {
                    assert_eq!(
                        got_grad[i].to_bits(),
                        want_grad[i].to_bits(),
                        "{b} {r} gradient {i}"
                    );
                }
            }
        }
    }
}
