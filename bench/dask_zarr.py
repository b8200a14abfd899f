"""A wide-area fill written to zarr: noisefield.dask on a LocalCluster against one in-process
fill plus the same zarr write. A benchmark, not a test.

    python bench/dask_zarr.py [--side 32768] [--chunk 4096] [--workers 2] [--reps 1]
                              [--dir DIR] [--no-check]

The field is the issue-4 fBm (perlin, 8 octaves, lacunarity 2, gain 0.5, frequency 0.01,
seed 1) on a `side` x `side` float32 grid, stored as a zarr array of `chunk` x `chunk` chunks
with zarr's default codecs, in a fresh directory under `--dir` (default: a temporary one):

* **dask**: `noisefield.dask.grid(field, (side, side), chunks=chunk).to_zarr(path)` on a
  `distributed.Client(LocalCluster(n_workers=W, threads_per_worker=1))`: each worker fills its
  chunks natively and writes them itself. The cluster is started before the clock starts;
  graph submission, scheduling, the fills and the writes are timed.
* **in-process**: `Field.grid((side, side), threads=W)` (one native fill on W threads), then
  the same zarr array created and written from that numpy array (`array[...] = a`, zarr's own
  concurrent chunk writes).

The two runs alternate (`--reps` rounds, best of each reported) and every chunk of the two
stores is compared to the bit afterwards (`--no-check` skips that). Prints both times and the
ratio dask / in-process (the issue's target: within 1.3x).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import noisefield as nf
import noisefield.dask as nfd

RECIPE = {
    "kind": "perlin",
    "dims": 2,
    "seed": 1,
    "frequency": 0.01,
    "fractal": {"type": "fbm", "octaves": 8, "lacunarity": 2, "gain": 0.5},
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=32768)
    ap.add_argument("--chunk", type=int, default=4096)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--dir", type=Path, default=None)
    ap.add_argument("--no-check", action="store_true")
    args = ap.parse_args()
    for name in ("side", "chunk", "workers", "reps"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be at least 1, got {getattr(args, name)}")

    import zarr
    from distributed import Client, LocalCluster

    root = Path(tempfile.mkdtemp(prefix="noisefield-zarr-", dir=args.dir))
    field = nf.Field.from_recipe(RECIPE)
    side, chunk, workers = args.side, args.chunk, args.workers
    gib = side * side * 4 / 2**30
    print(
        f"# {side} x {side} fBm-8 perlin ({gib:.1f} GiB float32), chunks {chunk}^2, "
        f"{workers} workers / threads, zarr {zarr.__version__}, store under {root}"
    )

    def in_process(path: Path) -> float:
        t = time.perf_counter()
        a = field.grid((side, side), threads=workers)
        z = zarr.create_array(
            store=str(path), shape=a.shape, chunks=(chunk, chunk), dtype="float32"
        )
        z[...] = a
        return time.perf_counter() - t

    times: dict[str, list[float]] = {"dask": [], "in-process": []}
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        # Warm the workers (imports, the compiled field's cache) on a small grid.
        nfd.grid(field, (chunk, chunk), chunks=chunk).sum().compute()
        for rep in range(args.reps):
            for which in ("dask", "in-process"):
                path = root / f"{which}.zarr"
                shutil.rmtree(path, ignore_errors=True)
                if which == "dask":
                    t = time.perf_counter()
                    lazy = nfd.grid(field, (side, side), chunks=chunk)
                    lazy.to_zarr(str(path), compute=True)
                    dt = time.perf_counter() - t
                else:
                    dt = in_process(path)
                times[which].append(dt)
                print(f"round {rep + 1}: {which:>10} {dt:8.2f} s", flush=True)
        client.close()

    if not args.no_check:
        a = zarr.open_array(str(root / "dask.zarr"), mode="r")
        b = zarr.open_array(str(root / "in-process.zarr"), mode="r")
        if a.shape != b.shape or a.chunks != b.chunks:
            print(f"stores differ in shape or chunks: {a.shape} {a.chunks} / {b.shape} {b.chunks}")
            return 1
        for y in range(0, side, chunk):
            for x in range(0, side, chunk):
                ca = a[y : y + chunk, x : x + chunk]
                cb = b[y : y + chunk, x : x + chunk]
                if not np.array_equal(ca.view(np.uint32), cb.view(np.uint32)):
                    print(f"stores differ in the chunk at ({y}, {x})")
                    return 1
        print("both stores hold the same bits")
    shutil.rmtree(root, ignore_errors=True)

    best = {k: min(v) for k, v in times.items()}
    ratio = best["dask"] / best["in-process"]
    print(
        f"best of {args.reps}: dask {best['dask']:.2f} s, in-process fill + write "
        f"{best['in-process']:.2f} s, ratio {ratio:.2f} (target <= 1.3)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
