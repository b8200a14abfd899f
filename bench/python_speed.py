"""A 2048x2048 fill from Python vs the same fill from Rust. A benchmark, not a test.

    python bench/python_speed.py [--size 2048] [--reps 7] [--threads 1]
    python bench/python_speed.py --issue4 [--reps 5]

With `--issue4`, the same python / rust comparison (no CLI) for each workload of the issue-4
set (bench/README.md: 2048^2 one-octave value, perlin, simplex, cellular; 8-octave perlin and
simplex fBm; 256^3 perlin and simplex; frequency 0.01, seed 1), one line per workload, as
two like-for-like ratios: `Field.grid` (a fresh array, its pages faulted in by the fill)
against one Rust fill into a fresh `Vec`, and `Field.grid(out=)` (a warm array) against the
better of two Rust fills into one `Vec` (the second warm).

Measures, interleaved so that both see the same machine load, the best of `reps` runs of:

* **python**: `Field.grid((size, size), threads=T)` (allocation, argument checks, the fill);
* **python out=**: the same into a preallocated array (`out=`), the fill and the checks only;
* **rust**: `Field::fill_grid` on `Grid::new(&[size, size])` into a preallocated `Vec<f32>`,
  timed inside Rust (no Python involved; same compiled core, same recipe; single-threaded,
  so compare it with `--threads 1`);
* **cli** (if a built `noisefield` binary renders .npy; `NOISEFIELD_CLI` or
  target/release/noisefield): the whole `noisefield render --threads T` command, process start
  and file write included, and whether its .npy is bit-identical to the Python fill.

Prints each time and the ratio python / rust (the issue's target: within 5%, i.e. <= 1.05).
Needs the package installed (`pip install ./python`).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import noisefield as nf
from noisefield import _native

REPO = Path(__file__).resolve().parents[1]
RECIPE = {
    "kind": "perlin",
    "dims": 2,
    "seed": 7,
    "wavelength": 256,
    "fractal": {"type": "fbm", "octaves": 6},
}


def best(ts: list[float]) -> str:
    return f"{min(ts) * 1e3:8.2f} ms (median {statistics.median(ts) * 1e3:8.2f})"


def find_cli() -> str | None:
    env = os.environ.get("NOISEFIELD_CLI")
    if env:
        return env
    built = [p for p in (REPO / "target/release/noisefield",) if p.is_file()]
    return str(built[0]) if built else shutil.which("noisefield")


def issue4() -> list[tuple[str, dict[str, object], tuple[int, ...]]]:
    """The issue-4 workloads: (name, recipe, shape)."""

    def one(kind: str, dims: int) -> dict[str, object]:
        return {"kind": kind, "dims": dims, "seed": 1, "frequency": 0.01}

    def fbm8(kind: str) -> dict[str, object]:
        fractal = {"type": "fbm", "octaves": 8, "lacunarity": 2, "gain": 0.5}
        return {**one(kind, 2), "fractal": fractal}

    sq, cube = (2048, 2048), (256, 256, 256)
    return [
        ("value2d", one("value", 2), sq),
        ("perlin2d", one("perlin", 2), sq),
        ("simplex2d", one("simplex", 2), sq),
        ("cellular2d", one("cellular", 2), sq),
        ("fbm8-perlin2d", fbm8("perlin"), sq),
        ("fbm8-simplex2d", fbm8("simplex"), sq),
        ("perlin3d", one("perlin", 3), cube),
        ("simplex3d", one("simplex", 3), cube),
    ]


def run_issue4(reps: int) -> None:
    """Python (`Field.grid`, 1 thread) against Rust (`Field::fill_grid`) per issue-4 workload."""
    print(f"best of {reps}, 1 thread, interleaved; ratios python / rust (target <= 1.05)")
    head = ("workload", "python", "rust", "ratio", "out=", "rust warm", "ratio")
    print("{:<16} {:>10} {:>10} {:>6} {:>10} {:>10} {:>6}   (ms)".format(*head))
    worst = 0.0
    for name, recipe, shape in issue4():
        f = nf.Field.from_recipe(recipe)
        text = f.to_json()
        out = np.empty(shape, np.float32)
        f.grid(shape, out=out, threads=1)
        py, py_out, rs, rs_warm = [], [], [], []
        for _ in range(reps):
            t = time.perf_counter()
            f.grid(shape, threads=1)
            py.append(time.perf_counter() - t)
            t = time.perf_counter()
            f.grid(shape, out=out, threads=1)
            py_out.append(time.perf_counter() - t)
            rs.append(_native.rust_fill_seconds(text, list(shape[::-1]), 1))
            rs_warm.append(_native.rust_fill_seconds(text, list(shape[::-1]), 2))
        fresh, warm = min(py) / min(rs), min(py_out) / min(rs_warm)
        worst = max(worst, fresh, warm)
        ms = [min(x) * 1e3 for x in (py, rs)]
        ms_warm = [min(x) * 1e3 for x in (py_out, rs_warm)]
        print(
            f"{name:<16} {ms[0]:10.2f} {ms[1]:10.2f} {fresh:6.3f} "
            f"{ms_warm[0]:10.2f} {ms_warm[1]:10.2f} {warm:6.3f}",
            flush=True,
        )
    print(f"largest ratio {worst:.3f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--issue4", action="store_true")
    a = ap.parse_args()
    if a.issue4:
        run_issue4(a.reps)
        sys.exit(0)
    n = a.size
    f = nf.Field.from_recipe(RECIPE)
    text = f.to_json()
    out = np.empty((n, n), np.float32)
    f.grid((n, n), out=out, threads=a.threads)  # warm up (page faults, thread pool)
    py, py_out, rs = [], [], []
    for _ in range(a.reps):
        t = time.perf_counter()
        f.grid((n, n), threads=a.threads)
        py.append(time.perf_counter() - t)
        t = time.perf_counter()
        f.grid((n, n), out=out, threads=a.threads)
        py_out.append(time.perf_counter() - t)
        rs.append(_native.rust_fill_seconds(text, [n, n], 1))
    print(f"recipe: {json.dumps(RECIPE)}")
    print(f"grid {n}x{n}, best of {a.reps}, python threads={a.threads}, rust 1 thread")
    print(f"python       {best(py)}")
    print(f"python out=  {best(py_out)}")
    print(f"rust         {best(rs)}")
    cli = find_cli()
    if cli:
        with tempfile.TemporaryDirectory() as d:
            rp = Path(d) / "r.json"
            rp.write_text(text)
            o = Path(d) / "o.npy"
            ts = []
            for _ in range(3):
                t = time.perf_counter()
                r = subprocess.run(
                    [
                        cli,
                        "render",
                        str(rp),
                        "--size",
                        f"{n}x{n}",
                        "-o",
                        str(o),
                        "-q",
                        "--threads",
                        str(a.threads),
                    ],
                    capture_output=True,
                    check=False,
                )
                ts.append(time.perf_counter() - t)
            if r.returncode == 0 and o.is_file():
                same = np.array_equal(np.load(o).view(np.uint32), out.view(np.uint32))
                print(
                    f"cli (whole)  {best(ts)}  (--threads {a.threads}; process start and .npy "
                    f"write included) bit-identical to python: {same}"
                )
                print(f"ratio python / cli = {min(py) / min(ts):.3f}")
            else:
                print("cli          (could not render .npy; skipped)")
    ratio = min(py) / min(rs)
    print(f"ratio python / rust = {ratio:.3f}  (python out= / rust = {min(py_out) / min(rs):.3f})")
    sys.exit(0)


if __name__ == "__main__":
    main()
