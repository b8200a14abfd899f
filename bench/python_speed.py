"""A 2048x2048 fill from Python vs the same fill from Rust. A benchmark, not a test.

    python bench/python_speed.py [--size 2048] [--reps 7] [--threads 1]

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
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
