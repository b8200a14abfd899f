"""Side-by-side benchmark: noisefield against its peers, in one run (see bench/README.md).

Run through `bash bench/peers.sh`, which installs the peers first. This script:

* runs noisefield's `bench_fields` example (Field::fill_grid_with, scalar and AVX2) and the Rust
  peers' binary (`noisefield-peers`: noise-rs, fastnoise-lite, simdnoise), both printing JSON
  lines;
* times the Python peers here: pyfastnoisesimd (FastNoiseSIMD), pyfastnoiselite, opensimplex;
* prints one table: ns/sample per library and path, 1 and 2 threads, and noisefield/peer
  ratios (of ns/sample, so below 1 means noisefield is faster; the issue's target is <= 0.5
  against the fastest peer), and writes every measurement to bench/.cache/results.jsonl.

Every workload: float32 out, frequency 0.01 cycles per sample, seed 1, one octave unless fbm8
(8 octaves, lacunarity 2, gain 0.5); 2D grids 2048 x 2048, 3D grids 256^3 (`--quick`: 512^2
and 64^3, for checking the harness only). Each figure: one warm-up, then `--runs` (default 5)
timed fills, the median. The libraries take turns workload by workload, so that one workload's
figures are timed within about a minute of each other (this machine's speed drifts);
`--rounds R` repeats the sweep R times and takes the median of all R x runs. Beside the median
the table gives each figure's fastest run and the ratio of the fastest runs: on a host whose
speed jumps between two levels (a VM's core shared with another guest; docs/PERFORMANCE.md,
Machines, has such a host), a median depends on how many runs fell in the slow phase, while
the fastest run is the library's uncontended speed. A peer that is not installed, or lacks a workload, is listed as
such.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

WORKLOADS = [
    "value2d",
    "perlin2d",
    "simplex2d",
    "cellular2d",
    "fbm8-perlin2d",
    "fbm8-simplex2d",
    "perlin3d",
    "simplex3d",
]
# noisefield alone (no peer tiles): the tiled forms, set beside the untiled workload of the
# same kind (`TILED_OF`), and the machine's write floor for a float32 2048^2 grid.
OWN = [
    "floor2d",
    "tiled-value2d",
    "tiled-perlin2d",
    "tiled-simplex2d",
    "tiled-cellular2d",
    "fbm4-simplex2d",
    "tiled-fbm4-simplex2d",
    "tiled-simplex3d",
]
TILED_OF = {w: w.removeprefix("tiled-") for w in OWN if w.startswith("tiled-")}
FREQ = 0.01


def shape_of(workload: str, quick: bool) -> tuple[int, ...]:
    if workload.endswith("3d"):
        n = 64 if quick else 256
        return (n, n, n)
    n = 512 if quick else 2048
    return (n, n)


def timed(fn, runs: int) -> list[float]:
    fn()  # warm-up
    out = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def record(lib, path, workload, threads, samples, secs, note=None):
    ns = [s * 1e9 / samples for s in secs]
    r = {
        "lib": lib,
        "path": path,
        "workload": workload,
        "threads": threads,
        "samples": samples,
        "ns": statistics.median(ns),
        "runs": [round(x, 3) for x in ns],
    }
    if note:
        r["note"] = note
    return r


# Set by `--avx2` when no FastNoiseSIMD built without AVX-512 is there: its rows are then
# reported as not measured, never timed at its AVX-512 level in the AVX2 table.
FNS_MISSING: str | None = None


def py_fastnoisesimd(workloads, quick, runs):
    if FNS_MISSING:
        return [{"lib": "pyfastnoisesimd", "unavailable": FNS_MISSING}]
    try:
        import numpy as np

        if not hasattr(np, "product"):
            np.product = np.prod  # removed in numpy 2, still called by pyfastnoisesimd
        import pyfastnoisesimd as fns
    except Exception as e:  # noqa: BLE001 - report whatever stops the import
        return [{"lib": "pyfastnoisesimd", "unavailable": f"import failed: {e!r}"}]
    level = fns.extension.SIMD_LEVEL if hasattr(fns.extension, "SIMD_LEVEL") else "?"
    nt = fns.NoiseType
    kinds = {
        "value2d": nt.Value,
        "perlin2d": nt.Perlin,
        "simplex2d": nt.Simplex,
        "cellular2d": nt.Cellular,
        "fbm8-perlin2d": nt.PerlinFractal,
        "fbm8-simplex2d": nt.SimplexFractal,
        "perlin3d": nt.Perlin,
        "simplex3d": nt.Simplex,
    }
    res = []
    for w in workloads:
        shape = shape_of(w, quick)
        grid = shape[::-1] if len(shape) == 3 else (1, shape[1], shape[0])
        samples = 1
        for s in shape:
            samples *= s
        for threads in (1, 2):
            n = fns.Noise(seed=1, numWorkers=threads)
            n.frequency = FREQ
            n.noiseType = kinds[w]
            if w.startswith("fbm8"):
                n.fractal.fractalType = fns.FractalType.FBM
                n.fractal.octaves = 8
                n.fractal.lacunarity = 2.0
                n.fractal.gain = 0.5
            secs = timed(lambda n=n, grid=grid: n.genAsGrid(shape=list(grid)), runs)
            note = "2D as 3D noise on a plane (FastNoiseSIMD has no 2D); cellular is 3D"
            res.append(
                record(
                    "pyfastnoisesimd",
                    f"FastNoiseSIMD {level} genAsGrid (allocates)",
                    w,
                    threads,
                    samples,
                    secs,
                    note if w.endswith("2d") else None,
                )
            )
    return res


def py_fastnoiselite(workloads, quick, runs):
    try:
        import numpy as np
        from pyfastnoiselite.pyfastnoiselite import (
            FastNoiseLite,
            FractalType,
            NoiseType,
        )
    except Exception as e:  # noqa: BLE001
        return [{"lib": "pyfastnoiselite", "unavailable": f"import failed: {e!r}"}]
    kinds = {
        "value2d": NoiseType.NoiseType_Value,
        "perlin2d": NoiseType.NoiseType_Perlin,
        "simplex2d": NoiseType.NoiseType_OpenSimplex2,
        "cellular2d": NoiseType.NoiseType_Cellular,
        "fbm8-perlin2d": NoiseType.NoiseType_Perlin,
        "fbm8-simplex2d": NoiseType.NoiseType_OpenSimplex2,
        "perlin3d": NoiseType.NoiseType_Perlin,
        "simplex3d": NoiseType.NoiseType_OpenSimplex2,
    }
    res = []
    for w in workloads:
        shape = shape_of(w, quick)
        axes = [np.arange(s, dtype=np.float32) for s in shape]
        mesh = np.meshgrid(*axes[::-1], indexing="ij")[::-1]  # x fastest
        coords = np.ascontiguousarray(
            np.stack([m.ravel() for m in mesh]), dtype=np.float32
        )
        n = FastNoiseLite(1)
        n.noise_type = kinds[w]
        n.frequency = FREQ
        if w.startswith("fbm8"):
            n.fractal_type = FractalType.FractalType_FBm
            n.fractal_octaves = 8
            n.fractal_lacunarity = 2.0
            n.fractal_gain = 0.5
        secs = timed(lambda n=n, coords=coords: n.gen_from_coords(coords), runs)
        res.append(
            record(
                "pyfastnoiselite",
                "gen_from_coords (coordinates prebuilt, not timed)",
                w,
                1,
                coords.shape[1],
                secs,
            )
        )
        res.append(
            {
                "lib": "pyfastnoiselite",
                "workload": w,
                "threads": 2,
                "unsupported": "no threads option",
            }
        )
    return res


def py_opensimplex(workloads, quick, runs):
    try:
        import numpy as np
        import opensimplex
    except Exception as e:  # noqa: BLE001
        return [{"lib": "opensimplex", "unavailable": f"import failed: {e!r}"}]
    jit = "numba" in sys.modules  # opensimplex.internals imports it when installed
    res = []
    for w in workloads:
        if w not in ("simplex2d", "simplex3d"):
            res.append(
                {"lib": "opensimplex", "workload": w, "unsupported": "simplex only"}
            )
            continue
        shape = shape_of(w, quick)
        # Without numba the arrays run in pure Python: time a corner of the grid.
        sub = (
            shape
            if jit
            else tuple(min(s, 96 if len(shape) == 2 else 24) for s in shape)
        )
        opensimplex.seed(1)
        ax = [np.arange(s, dtype=np.float64) * FREQ for s in sub]
        if len(sub) == 2:
            fn = lambda ax=ax: opensimplex.noise2array(ax[0], ax[1])
        else:
            fn = lambda ax=ax: opensimplex.noise3array(ax[0], ax[1], ax[2])
        samples = 1
        for s in sub:
            samples *= s
        secs = timed(fn, runs if jit else 1)
        path = "noise2array/noise3array" + (
            " (numba)" if jit else " (no numba: pure Python)"
        )
        note = None if sub == shape else f"timed on a {sub} corner of the grid"
        res.append(record("opensimplex", path, w, 1, samples, secs, note))
    return res


def run_jsonl(cmd):
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    except OSError as e:
        return [], f"{cmd[0]}: {e}"
    rows = [json.loads(line) for line in p.stdout.splitlines() if line.startswith("{")]
    err = (
        None
        if p.returncode == 0
        else f"{Path(cmd[0]).name} exited {p.returncode}: {p.stderr[-400:]}"
    )
    return rows, err


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--bin", default=str(Path(__file__).parent / ".cache/target/release")
    )
    ap.add_argument("--status", default=None, help="install.tsv written by peers.sh")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument(
        "--rounds",
        type=int,
        default=1,
        help="repeat the sweep over the workloads; each figure is then the median of "
        "all its runs (rounds x runs)",
    )
    ap.add_argument(
        "--avx2",
        action="store_true",
        help="hold every library to 256-bit SIMD (peers.sh sets NOISEFIELD_AVX512=0 and "
        "builds FastNoiseSIMD without AVX-512 into bench/.cache/fns-avx2)",
    )
    ap.add_argument("workloads", nargs="*", default=WORKLOADS + OWN)
    a = ap.parse_args()
    if a.avx2:
        if os.environ.get("NOISEFIELD_AVX512") != "0":
            ap.error("--avx2 needs NOISEFIELD_AVX512=0 (run it through bench/peers.sh --avx2)")
        fns = Path(__file__).parent / ".cache/fns-avx2"
        if (fns / "pyfastnoisesimd").is_dir():
            sys.path.insert(0, str(fns))
        else:
            global FNS_MISSING
            FNS_MISSING = (
                f"--avx2: no FastNoiseSIMD built without AVX-512 in {fns} "
                "(bench/peers.sh --avx2 builds it; see bench/.cache/install.log)"
            )
    for w in a.workloads:
        if w not in WORKLOADS + OWN:
            ap.error(f"unknown workload {w}; choose from {WORKLOADS + OWN}")
    if a.runs < 1 or a.rounds < 1:
        ap.error(f"--runs {a.runs} and --rounds {a.rounds} must both be at least 1")
    rows, problems = [], []
    status = {}
    if a.status and os.path.exists(a.status):
        with open(a.status) as fh:
            for line in fh:
                name, _, st = line.rstrip("\n").partition("\t")
                status[name] = st
                if st != "ok":
                    problems.append(f"{name}: {st}")
    print(
        f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} CPUs"
        + (", every library held to AVX2 (--avx2)" if a.avx2 else ""),
        flush=True,
    )
    # Workload by workload, every library in turn: this machine's speed drifts from minute to
    # minute, and a workload's libraries are then timed within about a minute of each other
    # (a sweep of one library over all workloads first put minutes between them).
    for rnd in range(a.rounds):
        for w in a.workloads:
            one = (["--quick"] if a.quick else []) + ["--runs", str(a.runs), w]
            print(f"# round {rnd + 1}/{a.rounds}: {w}", flush=True)
            cmds = [[f"{a.bin}/examples/bench_fields", *one]]
            if w in OWN:
                r, err = run_jsonl(cmds[0])
                rows += r
                if err and err not in problems:
                    problems.append(err)
                continue
            cmds.append([f"{a.bin}/noisefield-peers", *one])
            for cmd in cmds:
                r, err = run_jsonl(cmd)
                rows += r
                if err and err not in problems:
                    problems.append(err)
            for f in (py_fastnoisesimd, py_fastnoiselite, py_opensimplex):
                rows += f([w], a.quick, a.runs)
    rows = merge(rows)
    out = Path(__file__).parent / ".cache/results.jsonl"
    out.parent.mkdir(exist_ok=True)
    with open(out, "w") as fh:
        for r in rows:
            fh.write(json.dumps(r) + "\n")
    for r in rows:
        if "unavailable" in r:
            problems.append(f"{r['lib']}: {r['unavailable']}")
    report(rows, a.workloads)
    if problems:
        print("\nNot measured (install or run failures):")
        for p in problems:
            print(f"  - {p}")
    print(f"\nAll runs: {out}")
    return 0


def merge(rows):
    """One row per (library, path, workload, threads): the runs of every round together and
    their median; rows without timings (unsupported, unavailable) once each."""
    timed_rows, other, seen = {}, [], set()
    for r in rows:
        if "ns" not in r:
            key = json.dumps(r, sort_keys=True)
            if key not in seen:
                seen.add(key)
                other.append(r)
            continue
        k = (r["lib"], r.get("path"), r["workload"], r["threads"])
        if k in timed_rows:
            timed_rows[k]["runs"] += r["runs"]
        else:
            timed_rows[k] = dict(r, runs=list(r["runs"]))
    for r in timed_rows.values():
        r["ns"] = statistics.median(r["runs"])
        r["fastest"] = min(r["runs"])
    return list(timed_rows.values()) + other


def report(rows, workloads):
    timed_rows = [r for r in rows if "ns" in r]
    report_peers(rows, [w for w in workloads if w in WORKLOADS])
    # noisefield's best path per (workload, threads), by its median and by its fastest run.
    best, quick = {}, {}
    for r in timed_rows:
        k = (r["workload"], r["threads"])
        if r["lib"] in ("noisefield", "floor"):
            best[k] = min(best.get(k, r["ns"]), r["ns"])
            quick[k] = min(quick.get(k, r["fastest"]), r["fastest"])
    print(
        "\n## noisefield tiled / untiled (the same kind and octaves; target <= 1.5): "
        "medians, then fastest runs"
    )
    print(
        f"{'workload':<22} {'threads':>7} {'tiled':>9} {'untiled':>9} {'ratio':>7} "
        f"{'tiled':>9} {'untiled':>9} {'ratio':>7}"
    )
    for w in workloads:
        if w not in TILED_OF:
            continue
        for threads in (1, 2):
            t, u = best.get((w, threads)), best.get((TILED_OF[w], threads))
            tq, uq = quick.get((w, threads)), quick.get((TILED_OF[w], threads))
            if t and u:
                print(
                    f"{w:<22} {threads:>7} {t:>9.2f} {u:>9.2f} {t / u:>7.2f} "
                    f"{tq:>9.2f} {uq:>9.2f} {tq / uq:>7.2f}"
                )
    print(
        "\n## against the write floor (floor2d: memset of the grid; target <= 1.5 on 2 threads): "
        "medians (fastest runs)"
    )
    for threads in (1, 2):
        f = best.get(("floor2d", threads))
        if not f:
            continue
        fq = quick[("floor2d", threads)]
        print(f"floor2d, {threads} thread(s): {f:.3f} ({fq:.3f}) ns/sample")
        for w in ("value2d", "perlin2d"):
            n = best.get((w, threads))
            if n:
                nq = quick[(w, threads)]
                print(
                    f"  {w:<14} {n:>8.3f} ({nq:.3f}) ns/sample  {n / f:>6.2f} ({nq / fq:.2f}) x floor"
                )


def report_peers(rows, workloads):
    timed_rows = [r for r in rows if "ns" in r]
    for threads in (1, 2):
        print(
            f"\n## {threads} thread{'s' if threads > 1 else ''}: ns/sample (median, fastest run), "
            "ratio = noisefield / peer (of the medians, of the fastest runs)"
        )
        print(
            f"{'workload':<16} {'library / path':<58} {'ns/sample':>10} {'ratio':>7} "
            f"{'fastest':>8} {'ratio':>7}"
        )
        for w in workloads:
            here = [
                r for r in timed_rows if r["workload"] == w and r["threads"] == threads
            ]
            nf = [r for r in here if r["lib"] == "noisefield"]
            best_nf = min(nf, key=lambda r: r["ns"]) if nf else None
            fastest_nf = min(r["fastest"] for r in nf) if nf else None
            peers = [r for r in here if r["lib"] != "noisefield"]
            for r in sorted(nf, key=lambda r: r["ns"]) + sorted(
                peers, key=lambda r: r["ns"]
            ):
                ratio = ratio_fast = ""
                if best_nf and r["lib"] != "noisefield":
                    ratio = f"{best_nf['ns'] / r['ns']:.2f}"
                    ratio_fast = f"{fastest_nf / r['fastest']:.2f}"
                label = f"{r['lib']}: {r['path']}"[:58]
                print(
                    f"{w:<16} {label:<58} {r['ns']:>10.2f} {ratio:>7} "
                    f"{r['fastest']:>8.2f} {ratio_fast:>7}"
                )
            if best_nf and peers:
                fastest = min(peers, key=lambda r: r["ns"])
                quickest = min(peers, key=lambda r: r["fastest"])
                print(
                    f"{w:<16} {'=> fastest peer ' + fastest['lib']:<58} {fastest['ns']:>10.2f} "
                    f"{best_nf['ns'] / fastest['ns']:>7.2f} {quickest['fastest']:>8.2f} "
                    f"{fastest_nf / quickest['fastest']:>7.2f}"
                )
            for r in rows:
                if (
                    r.get("workload") == w
                    and "unsupported" in r
                    and r.get("threads", threads) == threads
                ):
                    print(
                        f"{w:<16} {r['lib'] + ': ' + r['unsupported']:<58} {'-':>10} {'':>7}"
                    )


if __name__ == "__main__":
    sys.exit(main())
