"""``python -m noisefield zarr RECIPE --shape 100000x100000 --chunks 4096 -o out.zarr``

Writes a field far larger than memory to a Zarr array, chunk by chunk, each chunk filled
natively as a region of one global grid (so the result is seamless and bit-identical to one
big fill). Without ``--scheduler`` it runs on this machine's threads; with
``--scheduler ADDRESS`` on an existing dask.distributed cluster (whose workers must see the
output path, e.g. a shared file system). A progress bar goes to stderr (on a terminal, or with
``--progress``).

Exit codes: 0 done, 2 bad arguments or recipe, 1 other failure.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import json
import math
import os
import sys
import time
import uuid
from collections.abc import Iterator, Sequence
from typing import Any, TextIO

import numpy as np

from . import Field, _coords, _shape
from .dask import _fill_chunk

USAGE_ERROR = 2


def _parse_dims(text: str, what: str) -> list[int]:
    try:
        vals = [int(p) for p in text.lower().replace(",", "x").split("x")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{what} {text!r} is not whole numbers joined by 'x' (e.g. 4096x4096)"
        ) from None
    if not vals or any(v <= 0 for v in vals):
        raise argparse.ArgumentTypeError(f"{what} {text!r}: every entry must be 1 or more")
    return vals


def _parse_floats(text: str) -> list[float]:
    try:
        return [float(p) for p in text.replace("x", ",").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not numbers separated by commas (e.g. 0,0)"
        ) from None


def _blocks(
    shape: Sequence[int], chunks: Sequence[int]
) -> Iterator[tuple[tuple[int, ...], tuple[int, ...]]]:
    counts = [math.ceil(s / c) for s, c in zip(shape, chunks, strict=True)]
    for idx in np.ndindex(*counts):
        start = tuple(i * c for i, c in zip(idx, chunks, strict=True))
        region = tuple(min(c, s - st) for c, s, st in zip(chunks, shape, start, strict=True))
        yield start, region


def _write_chunk(
    path: str,
    recipe_json: str,
    shape: tuple[int, ...],
    origin: tuple[float, ...],
    step: tuple[float, ...],
    start: tuple[int, ...],
    region: tuple[int, ...],
) -> int:
    """Fill one chunk (numpy order) and write it into the Zarr array at ``path``."""
    import zarr

    block = _fill_chunk(
        recipe_json, shape[::-1], origin[::-1], step[::-1], start[::-1], region[::-1]
    )
    z = zarr.open_array(path, mode="r+")
    z[tuple(slice(s, s + r) for s, r in zip(start, region, strict=True))] = block
    return block.size


class _Bar:
    def __init__(self, total: int, out: TextIO, enabled: bool) -> None:
        self.total, self.done, self.out, self.enabled = total, 0, out, enabled
        self.t0 = time.monotonic()
        self.last = 0.0
        self.draw(force=True)

    def step(self, n: int = 1) -> None:
        self.done += n
        self.draw(force=self.done == self.total)

    def draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self.last < 0.1:
            return
        self.last = now
        frac = self.done / self.total if self.total else 1.0
        el = now - self.t0
        eta = f" ETA {el / frac - el:5.0f}s" if 0 < frac < 1 else ""
        bar = "#" * int(30 * frac)
        self.out.write(
            f"\r[{bar:<30}] {100 * frac:5.1f}% {self.done}/{self.total} chunks {el:6.1f}s{eta}"
        )
        if self.done == self.total:
            self.out.write("\n")
        self.out.flush()


def _run_local(jobs: list[tuple[Any, ...]], workers: int, bar: _Bar) -> None:
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as ex:
        futs = [ex.submit(_write_chunk, *j) for j in jobs]
        try:
            for f in concurrent.futures.as_completed(futs):
                f.result()
                bar.step()
        except BaseException:
            for f in futs:
                f.cancel()
            raise


def _run_distributed(address: str, jobs: list[tuple[Any, ...]], bar: _Bar) -> None:
    from distributed import Client, as_completed

    run = uuid.uuid4().hex[:12]
    with Client(address) as client:
        futs = [
            client.submit(_write_chunk, *j, key=f"noisefield-zarr-{run}-{i}", pure=False)
            for i, j in enumerate(jobs)
        ]
        for f in as_completed(futs):
            f.result()
            bar.step()


def _free_bytes(folder: str) -> int | None:
    """Free bytes for an unprivileged writer in ``folder`` (its nearest existing parent), or
    None where the platform cannot tell."""
    d = folder or "."
    while not os.path.isdir(d) and os.path.dirname(d) != d:
        d = os.path.dirname(d)
    try:
        st = os.statvfs(d)
    except (AttributeError, OSError):
        return None
    return st.f_bavail * st.f_frsize


def _human(n: int) -> str:
    """Bytes in binary units, e.g. ``3.6 TiB``."""
    x = float(n)
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if x < 1024 or unit == "PiB":
            return f"{x:.0f} {unit}" if unit == "bytes" else f"{x:.1f} {unit}"
        x /= 1024
    raise AssertionError("unreachable")


def zarr_command(argv: Sequence[str] | None = None, stderr: TextIO = sys.stderr) -> int:
    p = argparse.ArgumentParser(
        prog="python -m noisefield zarr",
        description="Write a noise field to a Zarr array, chunk by chunk (seamless, "
        "bit-identical to one big fill).",
    )
    p.add_argument("recipe", help="recipe file (.json or .toml) or JSON text")
    p.add_argument(
        "--shape",
        required=True,
        type=lambda s: _parse_dims(s, "--shape"),
        help="array shape in numpy order: rows x cols (depth x rows x cols in 3D), "
        "e.g. 100000x100000",
    )
    p.add_argument(
        "--chunks",
        default="4096",
        type=lambda s: _parse_dims(s, "--chunks"),
        help="chunk size: one number for every axis or one per axis (default 4096)",
    )
    p.add_argument("-o", "--output", required=True, help="output .zarr directory")
    p.add_argument("--origin", type=_parse_floats, help="origin per axis in the shape's order")
    p.add_argument("--step", type=_parse_floats, help="step per axis in the shape's order")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address")
    p.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="local threads (default: cores)"
    )
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument(
        "--no-space-check",
        action="store_true",
        help="write even when the output's folder has less free space than the array needs",
    )
    p.add_argument("--progress", action="store_true", help="draw the progress bar even off a TTY")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    a = p.parse_args(argv)
    try:
        import zarr
    except ImportError:
        stderr.write("noisefield zarr: needs the zarr package (pip install zarr)\n")
        return 1
    try:
        field = Field.from_recipe(a.recipe)
        d = field.dims
        shape = _shape(a.shape, d, "--shape")
        chunks = a.chunks * d if len(a.chunks) == 1 else a.chunks
        chunks = tuple(
            min(c, s) if s else c for c, s in zip(_shape(chunks, d, "--chunks"), shape, strict=True)
        )
        origin = _coords("--origin", a.origin, d, 0.0)
        step = _coords("--step", a.step, d, 1.0)
        if a.workers < 1:
            raise ValueError(f"--workers is {a.workers}; allowed 1 or more")
    except (ValueError, TypeError) as e:
        stderr.write(f"noisefield zarr: {e}\n")
        return USAGE_ERROR
    path = os.path.abspath(a.output)
    if os.path.exists(path) and not a.overwrite:
        stderr.write(f"noisefield zarr: {a.output} exists; pass --overwrite to replace it\n")
        return USAGE_ERROR
    if not a.no_space_check:
        need = 4 * math.prod(shape)  # float32, before compression: noise barely compresses
        free = _free_bytes(os.path.dirname(path))
        if free is not None and need > free:
            stderr.write(
                f"noisefield zarr: {a.output} would need up to {_human(need)} and its folder has "
                f"{_human(free)} free; write a smaller --shape, elsewhere, or pass "
                "--no-space-check\n"
            )
            return USAGE_ERROR
    z = zarr.open_array(path, mode="w", shape=shape, chunks=chunks, dtype="float32")
    z.attrs.update(
        {
            "noisefield": {
                "recipe": json.loads(field.to_json()),
                "origin": list(origin),
                "step": list(step),
                "axes": "numpy order (last axis is x)",
            }
        }
    )
    recipe_json = field.to_json()
    jobs = [(path, recipe_json, shape, origin, step, s, r) for s, r in _blocks(shape, chunks)]
    show = not a.quiet and (a.progress or stderr.isatty())
    bar = _Bar(len(jobs), stderr, show)
    try:
        if a.scheduler:
            _run_distributed(a.scheduler, jobs, bar)
        else:
            _run_local(jobs, a.workers, bar)
    except KeyboardInterrupt:
        stderr.write("\nnoisefield zarr: interrupted; the output is incomplete\n")
        return 130
    except Exception as e:  # a worker or store failure: report it without a traceback
        stderr.write(f"\nnoisefield zarr: failed: {type(e).__name__}: {e}\n")
        return 1
    if not a.quiet:
        stderr.write(
            f"wrote {a.output}: shape {shape}, chunks {chunks}, {len(jobs)} chunks, "
            f"{time.monotonic() - bar.t0:.1f}s\n"
        )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        sys.stdout.write(
            "usage: python -m noisefield zarr RECIPE --shape ROWSxCOLS [--chunks N] -o OUT.zarr "
            "[--scheduler ADDRESS]\n\ncommands:\n  zarr   write a field to a Zarr array, chunk "
            "by chunk (python -m noisefield zarr --help)\n"
        )
        return 0 if args else USAGE_ERROR
    if args[0] == "zarr":
        return zarr_command(args[1:])
    sys.stderr.write(f"python -m noisefield: unknown command {args[0]!r}; allowed: zarr\n")
    return USAGE_ERROR


if __name__ == "__main__":
    sys.exit(main())
