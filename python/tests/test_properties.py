"""Hypothesis properties of the numpy API (issue 17, item 11).

The properties the Rust side states (``crates/noisefield/tests/properties.rs``), through Python,
over random recipes:

* a grid fill equals point sampling at the grid's points, bit for bit (values and gradients);
* thread counts, region splits and dask chunkings never change a bit;
* for finite input within 2^20 units of the origin every value is finite and in ``field.range``
  (the compat recipes may pass it by about 4%), and every gradient is finite or refused;
* a tiling recipe repeats to the bit where docs/DETERMINISM.md#tiling promises it (coordinates
  that are exact binary fractions: dyadic wavelengths, origins and steps);
* analytic gradients agree with central finite differences;
* the dispatched SIMD backend equals the scalar reference (``NOISEFIELD_FORCE_SCALAR=1`` and
  ``NOISEFIELD_AVX512=0`` in a subprocess), periods around powers of two included;

and argument validation: random bad values for every recipe key and every fill argument raise
``ValueError`` or ``TypeError`` from noisefield itself, whose message names the key or argument
and the value, in the user's terms (no Rust type names, no line/column of JSON the user never
wrote), never another exception and never a crash.

The hypothesis profile (derandomised when ``CI`` is set; otherwise a printed seed) is in
``conftest.py``.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import subprocess
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import HealthCheck, Phase, assume, given, note, settings
from hypothesis import strategies as st

import noisefield as nf

F32 = npt.NDArray[np.float32]
F64 = npt.NDArray[np.float64]
Recipe = dict[str, Any]

KINDS = ("white", "value", "value-cubic", "perlin", "simplex", "cellular", "sines")
FRACTALS = ("fbm", "ridged", "billow", "turbulence", "hybrid")
INTERPS = ("lerp", "smerp", "quintic", "cosine")
WARP_KINDS = ("value", "perlin", "simplex")
PACKAGE_DIR = Path(nf.__file__).resolve().parent
REPO = Path(__file__).resolve().parents[2]

# Inputs within this distance of the origin keep their fraction at every octave the core accepts
# (the finest octave may have at most 2^32 cells per input unit: 2^20 * 2^32 = 2^52).
EXACT_RADIUS = 2.0**20

# NOISEFIELD_HYPOTHESIS_SCALE=20 runs twenty times the examples (a longer search, by hand).
_SCALE = float(os.environ.get("NOISEFIELD_HYPOTHESIS_SCALE", "1"))


def examples(n: int) -> int:
    return max(1, round(n * _SCALE))


def bits(a: npt.ArrayLike) -> npt.NDArray[np.uint32]:
    """The float32 bit patterns: equal bits are bit-identity, NaN included."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def same_bits(a: npt.ArrayLike, b: npt.ArrayLike) -> bool:
    return np.array_equal(bits(a), bits(b))


def compile_or_skip(recipe: Recipe) -> nf.Field:
    """The field of a generated recipe; recipes the core refuses (a documented combination
    rule, e.g. too many octaves for the exact range) are skipped, not failed: their messages
    are the validation tests' business."""
    note(f"recipe: {json.dumps(recipe)}")
    try:
        return nf.Field.from_recipe(recipe)
    except ValueError as e:
        note(f"refused: {e}")
        assume(False)
        raise AssertionError("unreachable") from None


# ------------------------------------------------------------------------------ strategies


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats from lo to hi (both > 0), spread evenly over the decades."""
    a, b = math.log10(lo), math.log10(hi)
    return st.floats(a, b).map(lambda e: min(hi, max(lo, 10.0**e)))


@st.composite
def recipes(
    draw: st.DrawFn,
    *,
    dims: int | None = None,
    kinds: Sequence[str] = KINDS,
    periodic: bool | None = None,
    max_octaves: int = 5,
    max_lacunarity: float = 3.5,
    warp_amplitude: float = 8.0,
    compat: bool = True,
) -> Recipe:
    """Valid recipes of moderate cost: every kind, dimension, hash, curve, fractal, warp, period
    and kind option, with parameters inside the exact range.

    With a period, wavelengths are powers of two, lacunarities whole (2 or 4 with a warp, so
    every octave's frequency is a power of two) and warp amplitudes whole numbers: the inputs
    docs/DETERMINISM.md#tiling promises exact tiling for."""
    kind = draw(st.sampled_from(list(kinds)))
    d = dims if dims is not None else draw(st.integers(1, 4))
    r: Recipe = {"kind": kind, "dims": d, "seed": draw(st.integers(0, 2**64 - 1))}
    tiles = draw(st.booleans()) if periodic is None else periodic
    use_compat = (
        compat
        and not tiles
        and ((kind == "perlin" and d == 3) or (kind == "simplex" and d in (2, 3)))
        and draw(st.integers(0, 4)) == 0
    )
    if use_compat:
        r["compat"] = "perlin2002" if kind == "perlin" else "gustavson2005"
    elif draw(st.booleans()):
        r["hash"] = "table"
        choice = draw(st.integers(0, 3))
        if choice == 1:
            r["table"] = {"size": draw(st.integers(2, 300))}
        elif choice == 2:
            n = draw(st.integers(2, 12))
            r["table"] = {
                "hash_table": draw(st.permutations(list(range(n)))),
                "noise_table": draw(st.lists(st.floats(0, 1), min_size=2, max_size=12)),
            }
        elif choice == 3:
            r["table"] = {"size": draw(st.integers(2, 64)), "noise_size": draw(st.integers(2, 64))}
    if draw(st.booleans()):
        r["interp"] = draw(st.sampled_from(INTERPS))
    if draw(st.booleans()):
        r["range"] = draw(st.sampled_from(["signed", "unit"]))
    # The base scale: a power-of-two wavelength when tiling (exact binary fractions).
    if tiles:
        wavelength = 2.0 ** draw(st.integers(0, 5))
        r["wavelength"] = wavelength
    else:
        how = draw(st.sampled_from(["default", "wavelength", "frequency"]))
        if how == "wavelength":
            r["wavelength"] = draw(st.floats(0.5, 64))
        elif how == "frequency":
            r["frequency"] = draw(st.floats(1 / 64, 2))
    lacunarity_whole = tiles
    if draw(st.booleans()):
        fr: dict[str, Any] = {"type": draw(st.sampled_from(FRACTALS))}
        fr["octaves"] = draw(st.integers(1, max_octaves))
        if lacunarity_whole:
            if draw(st.booleans()):
                fr["lacunarity"] = draw(st.sampled_from([2, 3, 4]))
        elif draw(st.booleans()):
            fr["lacunarity"] = draw(st.floats(1.25, max_lacunarity))
        gain = draw(st.sampled_from(["default", "gain", "hurst"]))
        if gain == "gain":
            fr["gain"] = draw(st.floats(0.1, 1.0))
        elif gain == "hurst":
            fr["hurst"] = draw(st.floats(0.0, 2.0))
        if draw(st.booleans()):
            fr["seed_offset"] = draw(st.integers(0, 2**64 - 1))
        if not tiles and draw(st.booleans()):
            fr["jitter"] = draw(st.floats(0.0, 0.5))
        if fr["type"] in ("ridged", "hybrid") and draw(st.booleans()):
            fr["offset"] = draw(st.floats(0.0, 2.0))
        r["fractal"] = fr
    if draw(st.integers(0, 2)) == 0:
        w: dict[str, Any] = {}
        if tiles:
            w["amplitude"] = draw(st.integers(0, int(warp_amplitude)))
            if draw(st.booleans()):
                # A whole multiple of the base frequency: the warp tiles with the field.
                w["wavelength"] = r["wavelength"] / 2 ** draw(st.integers(0, 2))
            if "fractal" in r:
                r["fractal"]["lacunarity"] = draw(st.sampled_from([2, 4]))
        else:
            w["amplitude"] = draw(st.floats(0.0, warp_amplitude))
            if draw(st.booleans()):
                w["wavelength"] = draw(st.floats(2.0, 64.0))
        if draw(st.booleans()):
            w["kind"] = draw(st.sampled_from(WARP_KINDS))
        if draw(st.booleans()):
            w["octaves"] = draw(st.integers(1, 3))
        if draw(st.booleans()):
            w["iterations"] = draw(st.integers(1, 2))
        r["warp"] = w
    if tiles:
        one = draw(st.booleans())
        r["period"] = (
            draw(st.integers(1, 6))
            if one
            else draw(st.lists(st.integers(1, 6), min_size=d, max_size=d))
        )
    if kind == "cellular" and draw(st.booleans()):
        c: dict[str, Any] = {}
        if draw(st.booleans()):
            c["metric"] = draw(st.sampled_from(["euclidean", "manhattan", "chebyshev"]))
        if draw(st.booleans()):
            c["return"] = draw(st.sampled_from(["f1", "f2", "f2-f1", "cell"]))
        if draw(st.booleans()):
            c["jitter"] = draw(st.floats(0.0, 1.0))
        r["cellular"] = c
    if kind == "sines" and draw(st.booleans()):
        s: dict[str, Any] = {}
        if draw(st.booleans()):
            s["waves"] = draw(st.integers(1, 16))
        if draw(st.booleans()):
            s["per_octave"] = draw(st.integers(1, 4))
        if draw(st.booleans()):
            s["exponent"] = draw(st.floats(-2.0, 4.0))
        r["sines"] = s
    return r


@st.composite
def wide_recipes(draw: st.DrawFn) -> Recipe:
    """Recipes from the whole range of every key (spec/recipe.schema.json): 32 octaves,
    lacunarity 16, frequencies up to 1e9, warps of 1e6 units iterated 8 times, periods up to
    2^31. The core refuses some of them (a finest octave past 2^32 cells per unit); the rest
    must fill finite values in range near the origin."""
    kind = draw(st.sampled_from(list(KINDS)))
    d = draw(st.integers(1, 4))
    r: Recipe = {"kind": kind, "dims": d, "seed": draw(st.integers(0, 2**64 - 1))}
    if draw(st.booleans()):
        r["hash"] = "table"
        if draw(st.booleans()):
            r["table"] = {"size": draw(st.integers(2, 65536))}
    if draw(st.booleans()):
        r["interp"] = draw(st.sampled_from(INTERPS))
    if draw(st.booleans()):
        r["range"] = draw(st.sampled_from(["signed", "unit"]))
    tiles = draw(st.integers(0, 3)) == 0
    if draw(st.booleans()):
        r["wavelength"] = draw(log_uniform(1e-9, 1e12))
    elif draw(st.booleans()):
        r["frequency"] = draw(log_uniform(1e-9, 1e9))
    if draw(st.booleans()):
        fr: dict[str, Any] = {"type": draw(st.sampled_from(FRACTALS))}
        fr["octaves"] = draw(st.integers(1, 32))
        if tiles:
            fr["lacunarity"] = draw(st.integers(2, 16))
        elif draw(st.booleans()):
            fr["lacunarity"] = draw(st.floats(1.0, 16.0, exclude_min=True))
        g = draw(st.integers(0, 2))
        if g == 1:
            fr["gain"] = draw(st.floats(0.0, 1.0, exclude_min=True))
        elif g == 2:
            fr["hurst"] = draw(st.floats(0.0, 2.0))
        if not tiles and draw(st.booleans()):
            fr["jitter"] = draw(st.floats(0.0, 0.5))
        if draw(st.booleans()):
            fr["offset"] = draw(st.floats(0.0, 2.0))
        r["fractal"] = fr
    if draw(st.booleans()):
        w: dict[str, Any] = {"amplitude": draw(st.floats(0.0, 1e6))}
        if not tiles and draw(st.booleans()):
            w["frequency"] = draw(log_uniform(1e-9, 1e9))
        w["kind"] = draw(st.sampled_from(WARP_KINDS))
        w["octaves"] = draw(st.integers(1, 16))
        w["iterations"] = draw(st.integers(1, 8))
        r["warp"] = w
    if tiles:
        r["period"] = draw(st.lists(st.integers(1, 2**31), min_size=d, max_size=d))
    if kind == "cellular":
        r["cellular"] = {"jitter": draw(st.floats(0.0, 1.0))}
    if kind == "sines":
        r["sines"] = {
            "waves": draw(st.integers(1, 64)),
            "per_octave": draw(st.integers(1, 16)),
            "exponent": draw(st.floats(-2.0, 4.0)),
        }
    return r


def shapes(dims: int, most: int = 600) -> st.SearchStrategy[tuple[int, ...]]:
    """Grid shapes (numpy order) of at most about `most` samples, empty axes included."""
    side = max(1, round(most ** (1 / dims)))
    return st.tuples(*[st.integers(0, side + 3) for _ in range(dims)])


def coords(dims: int, lo: float, hi: float) -> st.SearchStrategy[tuple[float, ...]]:
    return st.tuples(*[st.floats(lo, hi) for _ in range(dims)])


def grid_points(shape: tuple[int, ...], origin: Sequence[float], step: Sequence[float]) -> F64:
    """The coordinates (x first) of every sample of a grid of numpy shape `shape`: sample
    ``[..., j, i]`` is at ``x = origin[-1] + i * step[-1]``, ``y = origin[-2] + j * step[-2]``
    (float64, multiply then add, as docs/DETERMINISM.md defines a grid)."""
    d = len(shape)
    idx = np.meshgrid(*[np.arange(n, dtype=np.float64) for n in shape], indexing="ij")
    cols = [origin[d - 1 - k] + idx[d - 1 - k] * step[d - 1 - k] for k in range(d)]
    return np.stack(cols, axis=-1) if d else np.zeros((0,))


# ------------------------------------------------------------------ grids, points, threads


@settings(max_examples=examples(60), deadline=None)
@given(data=st.data())
def test_grid_equals_points_at_the_grid_points(data: st.DataObject) -> None:
    r = data.draw(recipes())
    f = compile_or_skip(r)
    d = f.dims
    shape = data.draw(shapes(d), label="shape")
    far = data.draw(st.sampled_from([1e3, 1e6, 1e12]), label="origin scale")
    origin = data.draw(coords(d, -far, far), label="origin")
    step = data.draw(coords(d, -4.0, 4.0), label="step")
    g = f.grid(shape, origin=origin, step=step)
    assert g.shape == shape and g.dtype == np.float32
    pts = grid_points(shape, origin, step)
    assert same_bits(f.sample(pts), g)
    if f.has_gradient:
        gv, gg = f.gradient(shape, origin, step)
        pv, pg = f.gradient(points=pts)
        assert gg.shape == (*shape, d)
        assert same_bits(gv, g) and same_bits(pv, g) and same_bits(pg, gg)


@settings(max_examples=examples(40), deadline=None)
@given(data=st.data())
def test_thread_counts_never_change_a_bit(data: st.DataObject) -> None:
    f = compile_or_skip(data.draw(recipes()))
    d = f.dims
    shape = data.draw(shapes(d, most=3000), label="shape")
    origin = data.draw(coords(d, -1e6, 1e6), label="origin")
    step = data.draw(coords(d, -3.0, 3.0), label="step")
    threads = data.draw(st.integers(2, 17), label="threads")
    ref = f.grid(shape, origin, step, threads=1)
    assert same_bits(f.grid(shape, origin, step, threads=threads), ref)
    out = np.full(shape, np.nan, dtype=np.float32)
    assert f.grid(shape, origin, step, out=out, threads=threads) is out
    assert same_bits(out, ref)
    pts = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1))).uniform(-1e4, 1e4, (700, d))
    assert same_bits(f.sample(pts, threads=threads), f.sample(pts, threads=1))
    if f.has_gradient:
        v1, g1 = f.gradient(shape, origin, step, threads=1)
        vt, gt = f.gradient(shape, origin, step, threads=threads)
        assert same_bits(v1, vt) and same_bits(g1, gt)
        p1 = f.gradient(points=pts, threads=1)
        pt = f.gradient(points=pts, threads=threads)
        assert same_bits(p1[0], pt[0]) and same_bits(p1[1], pt[1])


@st.composite
def regions(draw: st.DrawFn, shape: tuple[int, ...]) -> tuple[tuple[int, ...], tuple[int, ...]]:
    start = tuple(draw(st.integers(0, n)) for n in shape)
    size = tuple(draw(st.integers(0, n - s)) for n, s in zip(shape, start, strict=True))
    return start, size


@settings(max_examples=examples(40), deadline=None)
@given(data=st.data())
def test_regions_equal_the_matching_part_of_the_whole(data: st.DataObject) -> None:
    f = compile_or_skip(data.draw(recipes()))
    d = f.dims
    shape = data.draw(shapes(d, most=2000), label="shape")
    origin = data.draw(coords(d, -1e6, 1e6), label="origin")
    step = data.draw(coords(d, -3.0, 3.0), label="step")
    whole = f.grid(shape, origin, step)
    for _ in range(3):
        start, size = data.draw(regions(shape), label="region")
        threads = data.draw(st.integers(1, 5), label="threads")
        part = f._fill_region(shape, origin, step, start, size, threads)
        sl = tuple(slice(s, s + n) for s, n in zip(start, size, strict=True))
        assert same_bits(part, whole[sl])


@st.composite
def chunkings(draw: st.DrawFn, shape: tuple[int, ...]) -> Any:
    """Anything noisefield.dask.grid documents for `chunks`: one size, one per axis, or
    explicit block sizes per axis."""
    how = draw(st.sampled_from(["one", "per-axis", "blocks"]))
    if how == "one":
        return draw(st.integers(1, max(shape) + 2))
    if how == "per-axis":
        return tuple(draw(st.integers(1, n + 2)) for n in shape)
    out = []
    for n in shape:
        cuts = sorted(set(draw(st.lists(st.integers(1, n - 1), max_size=4)))) if n > 1 else []
        edges = [0, *cuts, n]
        out.append(tuple(b - a for a, b in itertools.pairwise(edges)))
    return tuple(out)


@settings(max_examples=examples(25), deadline=None)
@given(data=st.data())
def test_dask_chunkings_equal_one_fill(data: st.DataObject) -> None:
    nfd = pytest.importorskip("noisefield.dask")
    f = compile_or_skip(data.draw(recipes(dims=data.draw(st.integers(1, 3), label="dims"))))
    d = f.dims
    shape = tuple(max(1, n) for n in data.draw(shapes(d, most=1500), label="shape"))
    origin = data.draw(coords(d, -1e6, 1e6), label="origin")
    step = data.draw(coords(d, -3.0, 3.0), label="step")
    chunks = data.draw(chunkings(shape), label="chunks")
    scheduler = data.draw(st.sampled_from(["threads", "synchronous"]), label="scheduler")
    a = nfd.grid(f, shape, chunks=chunks, origin=origin, step=step)
    got = a.compute(scheduler=scheduler)
    assert same_bits(got, f.grid(shape, origin, step))


# ------------------------------------------------------------------------- finite, in range


@settings(
    max_examples=examples(80),
    deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
@given(data=st.data())
def test_finite_input_gives_finite_values_in_range(data: st.DataObject) -> None:
    r = data.draw(wide_recipes())
    f = compile_or_skip(r)
    d = f.dims
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="rng"))
    # A warp moves a point by up to amplitude * iterations before the octaves see it; that
    # case is test_a_warp_cannot_carry_points_out_of_the_exact_range's.
    w = r.get("warp", {})
    radius = max(0.0, EXACT_RADIUS - w.get("amplitude", 0.0) * w.get("iterations", 1))
    scale = data.draw(st.sampled_from([1.0, 1e3, radius]), label="radius")
    pts = rng.uniform(-scale, scale, (48, d))
    pts[:4] = np.array([radius, -radius, 0.0, 0.5])[:, None]  # the edges of the range, and 0
    v = f.sample(pts)
    bad = ~np.isfinite(v)
    assert not bad.any(), f"non-finite values at {pts[bad][:3].tolist()}: {v[bad][:3]}"
    lo, hi = f.range
    slack = 0.05 * (hi - lo) if "compat" in r else 0.0
    assert lo - slack <= v.min() and v.max() <= hi + slack, (v.min(), v.max(), f.range)
    if f.has_gradient:
        try:
            gv, gg = f.gradient(points=pts)
        except ValueError as e:  # a documented refusal (a warp that stretches past float32)
            assert "gradient" in str(e), str(e)
        else:
            assert same_bits(gv, v)
            assert np.isfinite(gg).all(), pts[~np.isfinite(gg).all(axis=-1)][:3].tolist()


def test_a_warp_cannot_carry_points_out_of_the_exact_range() -> None:
    # The finest octave has 2^31 cells per unit (accepted alone); a warp of up to 8e6 units
    # would move points from near the origin to where that octave passes 2^52 cells, where
    # they would give NaN (issue 17 item 5): the core refuses the recipe at compile instead.
    recipe: Recipe = {"octaves": 32, "lacunarity": 2, "warp": {"amplitude": 1e6, "iterations": 8}}
    msg = check_refusal(lambda: nf.Field(kind="perlin", **recipe), "warp.amplitude", 1e6)
    assert "2^52" in msg, msg
    # ... and a smaller warp of the same field is compiled, and stays finite near the origin.
    small = nf.Field(
        kind="perlin", octaves=32, lacunarity=2, warp={"amplitude": 1, "iterations": 8}
    )
    v = small.grid((64, 64))
    assert np.isfinite(v).all(), f"{np.isnan(v).sum()} of {v.size} samples are NaN"


@settings(max_examples=examples(40), deadline=None)
@given(data=st.data())
def test_moderate_recipes_stay_in_range_on_grids(data: st.DataObject) -> None:
    r = data.draw(recipes())
    f = compile_or_skip(r)
    d = f.dims
    shape = data.draw(shapes(d, most=4000), label="shape")
    origin = data.draw(coords(d, -1e6, 1e6), label="origin")
    step = data.draw(coords(d, -3.0, 3.0), label="step")
    v = f.grid(shape, origin, step)
    if v.size:
        lo, hi = f.range
        slack = 0.05 * (hi - lo) if "compat" in r else 0.0
        assert np.isfinite(v).all()
        assert lo - slack <= v.min() and v.max() <= hi + slack, (v.min(), v.max())


# ----------------------------------------------------------------------------------- tiling


@settings(max_examples=examples(60), deadline=None)
@given(data=st.data())
def test_tiling_recipes_repeat_to_the_bit(data: st.DataObject) -> None:
    r = data.draw(recipes(periodic=True))
    f = compile_or_skip(r)
    d = f.dims
    period = r["period"] if isinstance(r["period"], list) else [r["period"]] * d
    # One period in input units per axis (x first): period cells of `wavelength` units.
    tile = [p * r["wavelength"] for p in period]
    j = data.draw(st.integers(0, 2), label="step exponent")
    shape = data.draw(shapes(d, most=500), label="shape")
    # Exact binary fractions: origins on the 2^-j grid within the exact range, steps 2^-j.
    origin = tuple(data.draw(st.integers(-(2**12), 2**12), label="origin") / 2**j for _ in range(d))
    step = tuple(data.draw(st.sampled_from([1.0, 0.5, 2.0**-j, 3.0])) for _ in range(d))
    shift = data.draw(
        st.lists(st.integers(-3, 3), min_size=d, max_size=d).filter(any), label="periods moved"
    )
    # origin is in numpy order (last axis x); tile and shift are x first.
    moved = tuple(origin[a] + shift[d - 1 - a] * tile[d - 1 - a] for a in range(d))
    assert same_bits(f.grid(shape, moved, step), f.grid(shape, origin, step))


# ---------------------------------------------------------------------------------- gradient


def top_frequency(r: Recipe) -> float:
    """An upper estimate of the field's highest spatial frequency (cells per input unit),
    the warp's stretch included: the scale finite differences must resolve."""
    base = float(r.get("frequency", 1.0 / r["wavelength"] if "wavelength" in r else 1.0))
    fr = r.get("fractal")
    top = base
    if r["kind"] == "sines":  # wave j has frequency 2^(j / per_octave), j < waves
        s = r.get("sines", {})
        top *= 2.0 ** ((s.get("waves", 8) - 1) / s.get("per_octave", 1))
    if fr:
        top *= float(fr.get("lacunarity", 2.0)) ** (fr.get("octaves", 6) - 1)
        top *= 1.0 + fr.get("jitter", 0.0)
    w = r.get("warp")
    if w:
        wbase = 1.0 / w["wavelength"] if "wavelength" in w else base
        wtop = wbase * 2.0 ** (w.get("octaves", 1) - 1)
        top *= (1.0 + 7.0 * w["amplitude"] * wtop) ** w.get("iterations", 1)
    return top


@settings(max_examples=examples(60), deadline=None)
@given(data=st.data())
def test_gradients_match_finite_differences(data: st.DataObject) -> None:
    r = data.draw(
        recipes(max_octaves=4, max_lacunarity=2.5, warp_amplitude=1.5, compat=False),
        label="recipe",
    )
    f = compile_or_skip(r)
    assume(f.has_gradient)
    d = f.dims
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="rng"))
    pts = rng.uniform(-1000.0, 1000.0, (64, d))
    v, g = f.gradient(points=pts)
    assert g.shape == (64, d) and np.isfinite(g).all()
    assert same_bits(v, f.sample(pts))
    if r["kind"] == "white":  # piecewise constant: the gradient is zero everywhere
        assert (g == 0).all()
        return
    fr = r.get("fractal", {}).get("type")
    # |noise| in billow and turbulence and lerp's corners (value and perlin) are kinks.
    kinked = fr in ("billow", "turbulence") or (
        r.get("interp") == "lerp" and r["kind"] in ("value", "perlin")
    )
    top = top_frequency(r)
    h = (1e-3 if kinked else 1e-2) / top
    fd = np.empty_like(g, dtype=np.float64)
    for a in range(d):
        e = np.zeros(d)
        e[a] = h
        fd[:, a] = (f.sample(pts + e).astype(np.float64) - f.sample(pts - e)) / (2 * h)
    err = np.abs(fd - g)
    # Values are float32 with an error of a few units in the last place, and the sines kind's
    # phases carry the float32 fraction of the base cell times the wave's frequency: that
    # error over 2h is the noise floor of the difference quotient.
    value_error = 8 * 2.0**-24
    if r["kind"] == "sines":
        base = r.get("frequency", 1.0 / r["wavelength"] if "wavelength" in r else 1.0)
        value_error += 2 * math.pi * (top / base) * 2.0**-24
    tol = 0.03 * max(float(np.abs(g).max()), 1e-12) + value_error / h
    ok = err <= tol
    note(f"h={h:g} tol={tol:g} worst={err.max():g} ok={ok.mean():.3f}")
    # With a kink (|noise| in billow and turbulence, lerp's corners) a few points within h of
    # it may differ; everywhere else the two agree.
    assert ok.mean() >= (0.9 if kinked else 1.0), (err.max(), tol)


# ---------------------------------------------------------------------- SIMD against scalar

_BACKEND_SCRIPT = """
import json, sys
import numpy as np
import noisefield as nf
cases = json.load(open(sys.argv[1]))
out = []
for c in cases:
    f = nf.Field.from_recipe(c["recipe"])
    out.append(f.grid(tuple(c["shape"]), c["origin"], c["step"]).view(np.uint32).ravel().tolist())
json.dump(out, open(sys.argv[2], "w"))
"""


@st.composite
def backend_cases(draw: st.DrawFn) -> dict[str, Any]:
    if draw(st.booleans()):
        r = draw(recipes())
    else:
        # Periods around powers of two, up to 2^31, with lattice positions near them (issue
        # 17, item 1: a period of 2^25 split simplex's SIMD and scalar paths).
        kind = draw(st.sampled_from(list(KINDS)))
        d = draw(st.integers(1, 4))
        k = draw(st.integers(1, 31))
        p = [max(1, min(2**31, 2**k + draw(st.integers(-1, 1)))) for _ in range(d)]
        r = {"kind": kind, "dims": d, "seed": draw(st.integers(0, 2**64 - 1)), "period": p}
        if draw(st.booleans()):
            oct_max = max(1, min(32, 32 - k))
            r["fractal"] = {"type": "fbm", "octaves": draw(st.integers(1, oct_max))}
        r["wavelength"] = draw(st.sampled_from([1.0, 4.0, 32.0]))
    d = r["dims"]
    shape = draw(shapes(d, most=300))
    origin = draw(coords(d, -1e6, 1e6))
    step = draw(coords(d, -3.0, 3.0))
    return {"recipe": r, "shape": shape, "origin": origin, "step": step}


@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases=st.lists(backend_cases(), min_size=25, max_size=25))
def test_simd_backends_equal_the_scalar_reference(
    cases: list[dict[str, Any]], tmp_path_factory: pytest.TempPathFactory
) -> None:
    valid = []
    for c in cases:
        try:
            nf.Field.from_recipe(c["recipe"])
        except ValueError:
            continue
        valid.append(c)
    tmp = tmp_path_factory.mktemp("backends")
    src = tmp / "cases.json"
    src.write_text(json.dumps(valid))
    results = {}
    for name, env in (
        ("dispatched", {}),
        ("no-avx512", {"NOISEFIELD_AVX512": "0"}),
        ("scalar", {"NOISEFIELD_FORCE_SCALAR": "1"}),
    ):
        dst = tmp / f"{name}.json"
        e = {k: v for k, v in os.environ.items() if not k.startswith("NOISEFIELD_")}
        subprocess.run(
            [sys.executable, "-c", _BACKEND_SCRIPT, str(src), str(dst)],
            env={**e, **env},
            check=True,
            timeout=120,
        )
        results[name] = json.loads(dst.read_text())
    for i, c in enumerate(valid):
        for name in ("dispatched", "no-avx512"):
            assert results[name][i] == results["scalar"][i], f"{name} != scalar for {json.dumps(c)}"


# ------------------------------------------------------------------ argument validation
#
# Every recipe key, with a recipe in which it applies, its type and its allowed range
# (spec/recipe.schema.json). Bad values are drawn by class; each must raise ValueError or
# TypeError from noisefield itself, whose message names the key and the value in the user's
# terms.

#: key path -> (context recipe, type, lo, hi); lo/hi inclusive unless marked with "excl".
INT, NUM, ENUM, OBJ, LIST = "int", "num", "enum", "obj", "list"
U64 = 2**64 - 1
KEYS: dict[str, tuple[Recipe, str, Any, Any]] = {
    "kind": ({}, ENUM, KINDS, None),
    "dims": ({}, INT, 1, 4),
    "seed": ({}, INT, 0, U64),
    "hash": ({}, ENUM, ("prime", "table"), None),
    "table": ({"kind": "value", "hash": "table"}, OBJ, None, None),
    "table.size": ({"kind": "value", "hash": "table"}, INT, 2, 65536),
    "table.noise_size": ({"kind": "value", "hash": "table"}, INT, 2, 65536),
    "table.hash_table": ({"kind": "value", "hash": "table"}, LIST, None, None),
    "table.noise_table": ({"kind": "value", "hash": "table"}, LIST, None, None),
    "interp": ({}, ENUM, INTERPS, None),
    "frequency": ({}, NUM, ("excl", 0.0), 1e9),
    "wavelength": ({}, NUM, 1e-9, 1e12),
    "range": ({}, ENUM, ("signed", "unit"), None),
    "fractal": ({}, OBJ, None, None),
    "fractal.type": ({}, ENUM, FRACTALS, None),
    "fractal.octaves": ({}, INT, 1, 32),
    "fractal.lacunarity": ({}, NUM, ("excl", 1.0), 16.0),
    "fractal.gain": ({}, NUM, ("excl", 0.0), 1.0),
    "fractal.hurst": ({}, NUM, 0.0, 2.0),
    "fractal.seed_offset": ({}, INT, 0, U64),
    "fractal.jitter": ({}, NUM, 0.0, 0.5),
    "fractal.offset": ({"fractal": {"type": "ridged"}}, NUM, 0.0, 2.0),
    "warp": ({}, OBJ, None, None),
    "warp.amplitude": ({}, NUM, 0.0, 1e6),
    "warp.frequency": ({}, NUM, ("excl", 0.0), 1e9),
    "warp.wavelength": ({}, NUM, 1e-9, 1e12),
    "warp.kind": ({}, ENUM, WARP_KINDS, None),
    "warp.octaves": ({}, INT, 1, 16),
    "warp.iterations": ({}, INT, 1, 8),
    "period": ({}, INT, 1, 2**31),
    "period[]": ({}, INT, 1, 2**31),
    "cellular": ({"kind": "cellular"}, OBJ, None, None),
    "cellular.metric": ({"kind": "cellular"}, ENUM, ("euclidean", "manhattan", "chebyshev"), None),
    "cellular.return": ({"kind": "cellular"}, ENUM, ("f1", "f2", "f2-f1", "cell"), None),
    "cellular.jitter": ({"kind": "cellular"}, NUM, 0.0, 1.0),
    "sines": ({"kind": "sines"}, OBJ, None, None),
    "sines.waves": ({"kind": "sines"}, INT, 1, 64),
    "sines.per_octave": ({"kind": "sines"}, INT, 1, 16),
    "sines.exponent": ({"kind": "sines"}, NUM, -2.0, 4.0),
    "compat": ({"kind": "perlin", "dims": 3}, ENUM, ("perlin2002", "gustavson2005"), None),
}
#: The fractal keys Field() also takes at the top level.
FLAT = ("octaves", "lacunarity", "gain", "hurst", "seed_offset", "jitter", "offset")


def schema_keys() -> dict[str, dict[str, Any]]:
    """Every key path of spec/recipe.schema.json and its schema."""
    schema = json.loads((REPO / "spec" / "recipe.schema.json").read_text(encoding="utf-8"))
    out: dict[str, dict[str, Any]] = {}

    def walk(props: dict[str, Any], prefix: str) -> None:
        for k, v in props.items():
            out[prefix + k] = v
            walk(v.get("properties", {}), f"{prefix}{k}.")

    walk(schema["properties"], "")
    return out


def test_the_validation_table_is_the_schema() -> None:
    """KEYS covers every recipe key, with the schema's type and limits: a key or a range that
    changes makes the validation properties change with it."""
    schema = schema_keys()
    assert sorted(schema) == sorted(k for k in KEYS if k != "period[]")
    for path, (_, kind, lo, hi) in KEYS.items():
        sch = schema["period"]["items"] if path == "period[]" else schema[path]
        if kind == ENUM:
            assert tuple(sch["enum"]) == lo, path
        elif kind in (INT, NUM):
            if isinstance(lo, tuple):
                assert sch.get("exclusiveMinimum") == lo[1], path
            else:
                assert sch.get("minimum") == lo, path
            assert sch.get("maximum") == hi, path
        else:
            assert ("object" if kind == OBJ else "array") in sch.get("type", ""), path


def place(path: str, value: Any) -> tuple[Recipe, str]:
    """A recipe with `value` at `path` (in the key's context), and the name the message must
    give (`period[1]` for an entry of period)."""
    ctx, _, _, _ = KEYS[path]
    r: Recipe = {"kind": "perlin", **json.loads(json.dumps(ctx))}
    if path == "period[]":
        r["period"] = [4, value]
        return r, "period[1]"
    head, _, leaf = path.partition(".")
    if leaf:
        sub = r.setdefault(
            head, {"fractal": {"type": "fbm"}, "warp": {"amplitude": 1}}.get(head, {})
        )
        sub[leaf] = value
    else:
        r[head] = value
    return r, path


SAFE_TEXT = st.text(alphabet="abcdefghijklmnopqrstuvwxyzXYZ0123456789-_ ", min_size=1, max_size=10)


def bad_values(kind: str, lo: Any, hi: Any, cls: str) -> st.SearchStrategy[Any] | None:
    """The bad values of class `cls` for a key of type `kind` (None: the class does not apply)."""
    lo_excl = isinstance(lo, tuple) and lo[0] == "excl"
    lo_v = lo[1] if lo_excl else lo
    if cls == "bool":
        return st.booleans()
    if cls == "text":
        if kind == ENUM:
            return SAFE_TEXT.filter(lambda t: t not in lo)
        return SAFE_TEXT
    if cls == "array":  # entries of 0 or less: not even a valid `period`
        return st.lists(st.integers(-5, 0), max_size=3) if kind != LIST else None
    if cls == "object":
        return st.dictionaries(SAFE_TEXT, st.integers(0, 9), max_size=2) if kind != OBJ else None
    if cls == "nonfinite":
        return st.sampled_from([math.nan, math.inf, -math.inf])
    if cls == "over 308 digits":
        return st.integers(10**309, 10**400) | st.integers(-(10**400), -(10**309))
    if kind == INT:
        if cls == "below":
            return st.integers(lo - 2**70, lo - 1)
        if cls == "above":
            return st.integers(hi + 1, hi + 2**70)
        if cls == "fraction":
            return st.floats(lo, min(hi, 1e15)).filter(lambda x: x != int(x))
        return None
    if kind == NUM:
        if cls == "below":
            return st.floats(-1e300, lo_v, exclude_max=not lo_excl)
        if cls == "above":
            return st.floats(hi, 1e300, exclude_min=True)
        return None
    if kind == ENUM and cls == "number":
        return st.integers(-10, 10) | st.floats(-1e3, 1e3)
    if kind == OBJ and cls == "unknown key":
        return st.dictionaries(
            SAFE_TEXT.map(lambda t: "x" + t), st.integers(0, 9), min_size=1, max_size=2
        )
    if kind == LIST and cls == "bad entries":
        return st.lists(st.sampled_from([-1, 1.5, "a", 70000, None, 2.0]), min_size=2, max_size=4)
    return None


BAD_CLASSES = (
    "bool",
    "text",
    "array",
    "object",
    "nonfinite",
    "over 308 digits",
    "below",
    "above",
    "fraction",
    "number",
    "unknown key",
    "bad entries",
)

# Rust's and serde's words, and positions in text the user never wrote.
JARGON = re.compile(
    r"\b(?:u8|u16|u32|u64|u128|usize|i8|i16|i32|i64|isize|f32|f64)\b|invalid type|invalid value"
    r"|unknown variant|\bmap\b|\bstruct\b|line \d+ column \d+|panicked|RUST_BACKTRACE"
)


def value_is_named(msg: str, v: Any) -> bool:
    """Whether the message shows the value `v` (in any usual spelling)."""
    low = msg.lower()
    if isinstance(v, bool):
        return str(v).lower() in low
    if v is None:
        return "null" in low or "none" in low
    if isinstance(v, str):
        return v in msg
    numbers = [float(t) for t in re.findall(r"-?\d+(?:\.\d*)?(?:e[-+]?\d+)?", msg, flags=re.I)]
    if isinstance(v, int):
        s = str(v)
        if s in msg:
            return True
        if len(s) > 308:  # past float64: its digit count or exponent will do
            exp = len(s.lstrip("-")) - 1
            return "digit" in low or re.search(rf"e\+?{exp}\b", low) is not None
        # Past 64 bits a JSON reader holds a float64: its spelling of the value will do.
        return abs(v) >= 2**63 and float(v) in numbers
    if isinstance(v, float):
        if math.isnan(v):
            return "nan" in low
        if math.isinf(v):
            return ("-inf" in low) == (v < 0) and "inf" in low
        return v in numbers
    if isinstance(v, complex):
        return str(v).strip("()") in msg
    words = ("array", "list", "object", "dict", "table", "sequence")
    text = re.sub(r"\s", "", msg)
    return re.sub(r"\s", "", json.dumps(v)) in text or any(w in low for w in words)


def check_refusal(call: Callable[[], object], name: str, value: Any, *alternatives: str) -> str:
    """`call()` must raise ValueError or TypeError from noisefield's own code, whose message
    names `name` (or one of the `alternatives`) and `value`, without Rust's words."""
    try:
        call()
    except (ValueError, TypeError) as e:
        msg = str(e)
        frames = traceback.extract_tb(e.__traceback__)
        where = Path(frames[-1].filename).resolve()
        assert PACKAGE_DIR in where.parents, (
            f"{type(e).__name__} raised from {where}:{frames[-1].lineno}, not by noisefield: {msg}"
        )
        names = (name, *alternatives)
        assert any(n in msg for n in names), f"message does not name {' or '.join(names)}: {msg}"
        assert value_is_named(msg, value), f"message does not name the value {value!r}: {msg}"
        bad = JARGON.search(msg.replace(str(value), "") if isinstance(value, str) else msg)
        assert bad is None, f"message speaks Rust ({bad.group(0)!r}): {msg}"
        return msg
    raise AssertionError(f"{name} = {value!r} was accepted")


# NOISEFIELD_IGNORE_KNOWN_GAPS=1 runs the known gaps as ordinary tests (to see what they are).
_IGNORE_GAPS = os.environ.get("NOISEFIELD_IGNORE_KNOWN_GAPS", "") not in ("", "0")


def gap(reason: str | None) -> list[Any]:
    """The marks of a case: a strict xfail where it is a known gap (an unexpected pass fails,
    so the entry must leave its table when the gap is closed)."""
    if reason is None or _IGNORE_GAPS:
        return []
    return [pytest.mark.xfail(strict=True, reason=reason)]


def class_type_pairs() -> list[Any]:
    """Every (class of bad value, type of key) with at least one key, and the pairs whose
    messages are known to fall short today (strict xfail: each one that starts passing must
    leave KNOWN_RECIPE_GAPS)."""
    out = []
    for cls in BAD_CLASSES:
        for t in (INT, NUM, ENUM, OBJ, LIST):
            if any(
                k == t and bad_values(k, lo, hi, cls) is not None for _, k, lo, hi in KEYS.values()
            ):
                marks = gap(KNOWN_RECIPE_GAPS.get((cls, t)))
                out.append(pytest.param(cls, t, marks=marks, id=f"{cls}-{t}"))
    return out


#: (class of bad value, key type) -> why its messages fall short today (none at present: an
#: entry makes the pair a strict xfail, which must leave this table when its gap is closed).
KNOWN_RECIPE_GAPS: dict[tuple[str, str], str] = {}


def checked(known: bool) -> Callable[[Callable[..., None]], Callable[..., None]]:
    """Hypothesis settings for a validation property; a known gap is not shrunk (it fails
    anyway, and shrinking a failure costs seconds)."""
    phases = (
        (Phase.explicit, Phase.reuse, Phase.generate)
        if known and not _IGNORE_GAPS
        else tuple(Phase)
    )
    return settings(max_examples=examples(40), deadline=None, phases=phases)


@pytest.mark.parametrize(("cls", "key_type"), class_type_pairs())
def test_bad_recipe_values_are_refused_by_name(cls: str, key_type: str) -> None:
    """Field.from_recipe(dict) with one bad value at any key of the type."""
    paths = [
        p
        for p, (_, k, lo, hi) in KEYS.items()
        if k == key_type
        and bad_values(k, lo, hi, cls) is not None
        # (an array is a period's own form: period[] covers its entries)
        and not (cls == "array" and p == "period")
    ]

    @checked((cls, key_type) in KNOWN_RECIPE_GAPS)
    @given(data=st.data())
    def prop(data: st.DataObject) -> None:
        path = data.draw(st.sampled_from(paths), label="key")
        _, kind, lo, hi = KEYS[path]
        strategy = bad_values(kind, lo, hi, cls)
        assert strategy is not None
        value = data.draw(strategy, label="value")
        recipe, name = place(path, value)
        if cls == "unknown key":  # the message must name the unknown key
            value = next(iter(value))
            name = f"{path}.{value}"
        check_refusal(lambda: nf.Field.from_recipe(recipe), name, value)

    prop()


def keyword_paths(cls: str) -> list[str]:
    """The keys Field() takes as keywords (the top-level ones and the flat fractal ones) that
    have bad values of class `cls`."""
    out = []
    for p, (_, k, lo, hi) in KEYS.items():
        if cls == "array" and p == "period":
            continue  # an array is a period's own form: period[] covers its entries
        flat = p.startswith("fractal.") and p.rpartition(".")[2] in FLAT and cls != "unknown key"
        if (("." not in p and p != "period[]") or flat) and bad_values(k, lo, hi, cls) is not None:
            out.append(p)
    return out


def keyword_classes() -> list[Any]:
    return [
        pytest.param(cls, marks=gap(KNOWN_KEYWORD_GAPS.get(cls)), id=cls)
        for cls in BAD_CLASSES
        if keyword_paths(cls)
    ]


#: class of bad value -> why Field(**keywords)' messages fall short today (none at present).
KNOWN_KEYWORD_GAPS: dict[str, str] = {}


@pytest.mark.parametrize("cls", keyword_classes())
def test_bad_keywords_are_refused_by_name(cls: str) -> None:
    """Field(**keywords): every top-level key, and the fractal keys Field() takes flat."""
    paths = keyword_paths(cls)

    @checked(cls in KNOWN_KEYWORD_GAPS)
    @given(data=st.data())
    def prop(data: st.DataObject) -> None:
        path = data.draw(st.sampled_from(paths), label="key")
        _, kind, lo, hi = KEYS[path]
        strategy = bad_values(kind, lo, hi, cls)
        assert strategy is not None
        value = data.draw(strategy, label="value")
        recipe, name = place(path, value)
        if cls == "unknown key":
            value = next(iter(value))
            name = f"{path}.{value}"
        if path.startswith("fractal."):
            leaf = path.rpartition(".")[2]
            kw = {k: v for k, v in recipe.items() if k != "fractal"}
            kw[leaf] = value
            check_refusal(lambda: nf.Field(**kw), name, value, f"`{leaf}`")
        else:
            check_refusal(lambda: nf.Field(**recipe), name, value)

    prop()


# Fill arguments: grid, sample, gradient and noisefield.dask.grid. Each strategy gives
# (bad value, the name the message must give, the value it must show).
FIELDS = {d: nf.Field(kind="simplex", dims=d, seed=3, frequency=0.3) for d in (1, 2, 3, 4)}
Bad = tuple[Any, str, Any]


def scalar_junk(name: str) -> st.SearchStrategy[Bad]:
    """Values of a wrong type where a number or sequence belongs (shown by value)."""
    return st.one_of(
        SAFE_TEXT.filter(lambda t: t != "auto"),
        st.booleans(),
        st.complex_numbers(allow_nan=False, allow_infinity=False).filter(lambda z: z.imag != 0),
    ).map(lambda v: (v, name, v))


def container_junk(name: str) -> st.SearchStrategy[Bad]:
    """A dict or None where a shape belongs (shown by its type)."""
    return st.sampled_from([({"a": 1}, name, "dict"), (None, name, "None")])


@st.composite
def bad_shape(draw: st.DrawFn, d: int) -> Bad:
    how = draw(st.sampled_from(["junk", "axes", "negative", "entry", "huge"]))
    if how == "junk":
        return draw(scalar_junk("shape") | container_junk("shape"))
    if how == "axes":
        n = draw(st.integers(0, 6).filter(lambda n: n != d))
        v = tuple(draw(st.integers(1, 4)) for _ in range(n))
        return v, "shape", str(n)
    i = draw(st.integers(0, d - 1))
    good: list[Any] = [2] * d
    if how == "negative":
        good[i] = draw(st.integers(-(2**70), -1))
        return tuple(good), f"shape[{i}]", good[i]
    if how == "entry":
        e = draw(st.floats(0.5, 1e6).filter(lambda x: x != int(x)) | SAFE_TEXT | st.booleans())
        good[i] = e
        return tuple(good), f"shape[{i}]", e
    big = draw(st.integers(2**41, 2**70))
    good[i] = big
    return tuple(good), "shape", big


@st.composite
def bad_coords(draw: st.DrawFn, d: int, name: str) -> Bad:
    how = draw(st.sampled_from(["junk", "count", "nonfinite", "entry", "huge"]))
    if how == "junk":
        return draw(scalar_junk(name) | st.just(({"a": 1}, name, "dict")))
    if how == "count":
        n = draw(st.integers(0, 6).filter(lambda n: n != d))
        return tuple(0.5 for _ in range(n)), name, str(n)
    i = draw(st.integers(0, d - 1))
    good: list[Any] = [0.5] * d
    if how == "nonfinite":
        good[i] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    elif how == "entry":
        good[i] = draw(SAFE_TEXT | st.booleans() | st.none())
    else:
        good[i] = draw(st.integers(10**309, 10**400) | st.integers(-(10**400), -(10**309)))
    if d == 1 and draw(st.booleans()) and not isinstance(good[0], str | bool | None):
        return good[0], name, good[0]
    return tuple(good), f"{name}[{i}]", good[i]


def bad_threads() -> st.SearchStrategy[Bad]:
    return st.one_of(
        st.integers(-(2**70), 0),
        st.integers(1025, 2**70),
        st.floats(0.5, 64).filter(lambda x: x != int(x)),
        SAFE_TEXT,
        st.booleans(),
    ).map(lambda v: (v, "threads", v))


@st.composite
def bad_out(draw: st.DrawFn, shape: tuple[int, ...]) -> Bad:
    how = draw(st.sampled_from(["list", "dtype", "shape", "strided", "read-only"]))
    if how == "list":
        return np.zeros(shape).tolist(), "out", "list"
    if how == "dtype":
        dt = draw(st.sampled_from(["float64", "float16", "int32", "uint8", "complex64", "bool"]))
        return np.zeros(shape, dt), "out", dt
    if how == "shape":
        other = tuple(draw(st.integers(0, 4)) for _ in range(draw(st.integers(0, 4))))
        assume(other != shape)
        return np.zeros(other, np.float32), "out", str(other)
    if how == "strided":
        assume(math.prod(shape) > 1)
        wide = np.zeros((*shape[:-1], shape[-1] * 2), np.float32)
        return wide[..., ::2], "out", "contiguous"
    ro = np.zeros(shape, np.float32)
    ro.flags.writeable = False
    return ro, "out", "read-only"


@st.composite
def bad_points(draw: st.DrawFn, d: int) -> Bad:
    how = draw(st.sampled_from(["columns", "dtype", "ragged", "scalar"]))
    if how == "columns":
        c = draw(st.integers(0, 6).filter(lambda c: c != d and not (d == 1 and c == 0)))
        n = draw(st.integers(1, 5))
        return np.zeros((n, c)), "points", f"({n}, {c})"
    if how == "dtype":
        dt = draw(st.sampled_from(["complex128", "bool", "object", "<U3", "datetime64[s]"]))
        return np.zeros((3, d), dt), "points", np.dtype(dt).name if dt != "<U3" else "<U3"
    if how == "ragged":
        return [[0.0] * d, [0.0] * (d + 1)], "points", "points"
    v = draw(st.floats(-10, 10))
    assume(d != 1)
    return v, "points", "()"


@st.composite
def bad_chunks(draw: st.DrawFn, shape: tuple[int, ...]) -> Bad:
    how = draw(st.sampled_from(["size", "junk", "axes", "sum"]))
    v: Any
    if how == "size":
        v = draw(st.integers(-(2**40), 0))
        return (v if draw(st.booleans()) else (v,) * len(shape)), "chunks", v
    if how == "junk":
        # (text is dask's byte sizes, "10 MiB": not junk)
        v = draw(st.floats(0.5, 100).filter(lambda x: x != int(x)) | st.booleans())
        return v, "chunks", v
    if how == "axes":
        n = draw(st.integers(1, 6).filter(lambda n: n != len(shape)))
        v = (2,) * n
        return v, "chunks", str(v)
    v = tuple((n + 1,) for n in shape)
    return v, "chunks", str(v)


FILL_ARGS = (
    "grid shape",
    "grid origin",
    "grid step",
    "grid threads",
    "grid out",
    "sample points",
    "sample out",
    "sample threads",
    "gradient shape",
    "gradient origin",
    "gradient points",
    "gradient threads",
    "dask shape",
    "dask origin",
    "dask step",
    "dask chunks",
    "dask field",
)
#: fill argument -> why its messages fall short today (none at present).
KNOWN_FILL_GAPS: dict[str, str] = {}


def fill_params() -> list[Any]:
    out = []
    for a in FILL_ARGS:
        out.append(pytest.param(a, marks=gap(KNOWN_FILL_GAPS.get(a)), id=a.replace(" ", "-")))
    return out


@pytest.mark.parametrize("arg", fill_params())
def test_bad_fill_arguments_are_refused_by_name(arg: str) -> None:
    call_name, _, name = arg.partition(" ")
    if call_name == "dask":
        pytest.importorskip("noisefield.dask")
    import noisefield.dask as nfd

    @checked(arg in KNOWN_FILL_GAPS)
    @given(data=st.data())
    def prop(data: st.DataObject) -> None:
        d = data.draw(st.integers(1, 4), label="dims")
        f = FIELDS[d]
        shape = (2,) * d
        kw: dict[str, Any] = {}
        if name == "shape":
            bad = data.draw(bad_shape(d))
        elif name in ("origin", "step"):
            bad = data.draw(bad_coords(d, name))
        elif name == "threads":
            bad = data.draw(bad_threads())
        elif name == "out":
            bad = data.draw(bad_out(shape if call_name == "grid" else (3,)))
        elif name == "points":
            bad = data.draw(bad_points(d))
        elif name == "chunks":
            bad = data.draw(bad_chunks(shape))
        else:
            bad = data.draw(
                st.sampled_from([3, None, 2.5, ["perlin"]]).map(lambda v: (v, "field", v))
            )
        value, must_name, shown = bad
        kw[name] = value
        note(f"{arg} = {value!r}")
        pts = np.zeros((3, d))
        grid_kw: dict[str, Any] = {} if name in ("shape", "points") else {"shape": shape}
        calls: dict[str, Callable[[], object]] = {
            "grid": lambda: f.grid(**{"shape": shape, **kw}),
            "sample": lambda: f.sample(**{"points": pts, **kw}),
            "gradient": lambda: f.gradient(**grid_kw, **kw),
            "dask": lambda: nfd.grid(**{"field": f, "shape": shape, **kw}),
        }
        check_refusal(calls[call_name], must_name, shown)

    prop()


def raised(exc: type[Exception], call: Callable[..., object], *args: Any, **kw: Any) -> str:
    """The message of the `exc` that `call(*args, **kw)` raises."""
    with pytest.raises(exc) as e:
        call(*args, **kw)
    return str(e.value)


def test_the_closed_gaps_give_these_messages() -> None:
    """The messages of the gaps once listed in KNOWN_*_GAPS (issue 17 item 8), as written: the
    full key path or argument, the value (shortened where long), and what is allowed."""
    import noisefield.dask as nfd

    from_recipe, V, T = nf.Field.from_recipe, ValueError, TypeError
    table: Recipe = {"kind": "value", "hash": "table"}
    m = raised(V, from_recipe, {**table, "table": {"size": math.nan}})
    assert m.startswith("recipe key `table.size` is nan; allowed 2 to 65536 (a recipe"), m
    m = raised(V, nf.Field, period=[4, -math.inf])
    assert m.startswith("recipe key `period[1]` is -inf; `period` allows one whole number"), m
    m = raised(V, from_recipe, {"kind": "perlin", "warp": {"amplitude": math.inf}})
    assert m.startswith("recipe key `warp.amplitude` is inf; allowed 0 to 1e6"), m
    # Numbers past float64 never reach the core's JSON reader ("number out of range at line 1").
    m = raised(V, nf.Field, frequency=10**400)
    assert m == (
        "recipe key `frequency` is an integer of 401 digits, about 1.00e+400, past the largest "
        "number a recipe can hold (about 1.8e308); allowed greater than 0, at most 1e9"
    ), m
    m = raised(V, from_recipe, {**table, "table": {"noise_table": [0.5, -(10**400)]}})
    assert m.startswith("recipe key `table.noise_table[1]` is an integer of 401 digits, about -1")
    # (str() of an integer past 4300 digits raises: the message must not need it)
    assert "an integer of 5001 digits" in raised(V, nf.Field, seed=10**5000)
    m = raised(T, from_recipe, {"kind": "perlin", "warp": {"x": {1, 2}}})
    assert m.startswith("recipe key `warp.x` is {1, 2} (set); allowed numbers, strings"), m
    for v, shown in ((False, "False (bool)"), (math.nan, "nan")):
        m = raised(T, nf.Field, fractal=v)
        assert m.startswith(f"argument `fractal` is {shown}; allowed a type name"), m

    f = FIELDS[2]
    m = raised(V, f.grid, (2, 2), origin=10**400)
    assert m.startswith("argument `origin` is an integer of 401 digits, about 1.00e+400; allowed")
    m = raised(V, f.grid, (2, 2), step=(1, -(10**400)))
    assert m.startswith("argument `step[1]` is an integer of 401 digits, about -1.00e+400;"), m
    assert raised(T, f.grid, "ab").startswith("argument `shape` is 'ab' (str); allowed a tuple")
    m = raised(T, f.grid, (2, 2), threads=True)
    assert m.startswith("argument `threads` is True (bool); allowed a whole number from 1 to"), m
    assert raised(T, f.grid, (2, 2), origin="ab").startswith("argument `origin` is 'ab' (str)")
    m = raised(T, f.gradient, None)
    assert m.endswith("exactly one of `shape` (a grid) or `points=`; both are None"), m
    m = raised(T, f.grid, (2, 2), threads="x" * 200)
    assert "xxx' (str, 202 characters in full); allowed" in m and len(m) < 200, m
    for bad in (False, True, (True, 2)):
        m = raised(T, nfd.grid, f, (2, 2), chunks=bad)
        assert m.startswith(f"argument `chunks` is {bad!r}") and "not True or False" in m, m
    assert "at least 1" in raised(V, nfd.grid, f, (2, 2), chunks=np.int64(0))
    m = raised(T, nfd.grid, 3, (2, 2))
    assert m.startswith("argument `field` is 3; allowed a noisefield.Field, a dict"), m
    assert raised(V, nfd.grid, "nope.json", (2, 2)).startswith("argument `field` is 'nope.json'")

    # The render helpers, the same way.
    g = np.zeros((2, 2, 2), np.float32)
    assert raised(V, nf.shade, g, light=(1, 1, 10**400)).startswith("argument `light` is (1, 1,")
    assert raised(T, nf.shade, g, z_scale="a").startswith("argument `z_scale` is 'a' (str)")
    assert raised(V, nf.normal_map, g, z_scale=math.nan).startswith("argument `z_scale` is nan")
    m = raised(V, nf.colorize, g[..., 0], range=(0, 10**400))
    assert m.startswith("argument `range[1]` is an integer of 401 digits"), m
    m = raised(T, nf.colorize, g[..., 0], gradient=5)
    assert m.startswith("argument `gradient` is 5; allowed a preset name"), m
