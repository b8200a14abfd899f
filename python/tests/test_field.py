"""The numpy API: construction, recipes, grids, points, gradients, threads, errors."""

from __future__ import annotations

import json
import pickle
import re
import threading
import time

import numpy as np
import pytest
from conftest import bits
from hypothesis import given, settings
from hypothesis import strategies as st

import noisefield as nf

FBM = {
    "kind": "perlin",
    "dims": 2,
    "seed": 7,
    "wavelength": 16,
    "fractal": {"type": "fbm", "octaves": 4},
}


def test_keywords_make_the_recipe() -> None:
    f = nf.Field(kind="perlin", dims=2, seed=1, octaves=6, wavelength=64)
    r = f.recipe
    assert r["kind"] == "perlin" and r["dims"] == 2 and r["seed"] == 1
    assert r["fractal"]["type"] == "fbm" and r["fractal"]["octaves"] == 6
    assert r["wavelength"] == 64
    g = nf.Field(kind="simplex", fractal="ridged", octaves=3)
    assert g.recipe["fractal"]["type"] == "ridged"


@pytest.mark.parametrize(
    "recipe",
    [
        FBM,
        {"kind": "value", "dims": 1, "hash": "table", "table": {"size": 8}, "interp": "smerp"},
        {"kind": "cellular", "dims": 3, "cellular": {"metric": "manhattan", "return": "f2-f1"}},
        {"kind": "simplex", "dims": 4, "range": "unit", "period": [4, 4, 4, 4]},
        {"kind": "sines", "dims": 2, "sines": {"waves": 5}},
        {"kind": "perlin", "dims": 2, "warp": {"amplitude": 4, "octaves": 2}, "frequency": 0.05},
    ],
)
def test_recipe_round_trips(recipe: dict, tmp_path) -> None:
    f = nf.Field.from_recipe(recipe)
    assert nf.Field.from_recipe(f.recipe) == f
    assert nf.Field.from_recipe(f.to_json()) == f
    assert nf.Field.from_recipe(json.dumps(recipe)) == f
    p = tmp_path / "r.json"
    p.write_text(json.dumps(recipe))
    assert nf.Field.from_recipe(p) == f
    assert nf.Field.from_recipe(str(p)) == f
    assert pickle.loads(pickle.dumps(f)) == f
    assert eval(repr(f), {"noisefield": nf}) == f
    a = f.grid((3,) * f.dims)
    assert np.array_equal(bits(pickle.loads(pickle.dumps(f)).grid((3,) * f.dims)), bits(a))


def test_toml_recipe(tmp_path) -> None:
    p = tmp_path / "r.toml"
    p.write_text(
        'kind = "perlin"\ndims = 2\nseed = 7\nwavelength = 16\n'
        '[fractal]\ntype = "fbm"\noctaves = 4\n'
    )
    assert nf.Field.from_recipe(p) == nf.Field.from_recipe(FBM)


def test_grid_shape_order_and_coordinates() -> None:
    f = nf.Field.from_recipe(FBM)
    a = f.grid((5, 7), origin=(100.0, -3.0), step=(0.5, 2.0))
    assert a.shape == (5, 7) and a.dtype == np.float32 and a.flags.c_contiguous
    # a[j, i] is the field at x = origin[1] + i*step[1], y = origin[0] + j*step[0]
    j, i = np.mgrid[0:5, 0:7]
    pts = np.stack([-3.0 + i * 2.0, 100.0 + j * 0.5], axis=-1)
    assert np.array_equal(bits(f.sample(pts)), bits(a))
    assert f.sample(pts.reshape(-1, 2)).shape == (35,)
    lo, hi = f.range
    assert lo <= a.min() and a.max() <= hi


def test_3d_and_1d_shapes() -> None:
    f3 = nf.Field(kind="simplex", dims=3, seed=2, frequency=0.1)
    a = f3.grid((2, 3, 4))
    assert a.shape == (2, 3, 4)
    k, j, i = 1, 2, 3
    assert bits(f3.sample([[i, j, k]]))[0] == bits(a)[k, j, i]
    f1 = nf.Field(kind="value", dims=1, frequency=0.3)
    b = f1.grid(10)
    assert b.shape == (10,)
    assert np.array_equal(bits(f1.sample(np.arange(10))), bits(b))


def test_out_buffer_is_filled_and_returned() -> None:
    f = nf.Field.from_recipe(FBM)
    out = np.full((6, 9), 5.0, dtype=np.float32)
    r = f.grid((6, 9), out=out)
    assert r is out
    assert np.array_equal(bits(out), bits(f.grid((6, 9))))


def test_threads_never_change_a_grid() -> None:
    f = nf.Field(kind="perlin", seed=3, wavelength=20, octaves=5, warp={"amplitude": 3})
    ref = f.grid((257, 301), origin=(1e9, -7.25), step=(0.37, 1.5), threads=1)
    for t in (2, 3, 7, 64, 300):
        assert np.array_equal(
            bits(f.grid((257, 301), origin=(1e9, -7.25), step=(0.37, 1.5), threads=t)), bits(ref)
        )


@settings(max_examples=40, deadline=None)
@given(
    kind=st.sampled_from(["value", "perlin", "simplex", "cellular", "white", "sines"]),
    dims=st.integers(1, 3),
    seed=st.integers(0, 2**64 - 1),
    n=st.lists(st.integers(0, 17), min_size=3, max_size=3),
    threads=st.integers(2, 9),
    origin=st.floats(-1e6, 1e6),
    step=st.floats(-3, 3),
)
def test_threads_and_regions_property(kind, dims, seed, n, threads, origin, step) -> None:
    f = nf.Field(kind=kind, dims=dims, seed=seed, frequency=0.21, octaves=3)
    shape = tuple(n[:dims])
    ref = f.grid(shape, origin=origin, step=step, threads=1)
    assert np.array_equal(bits(f.grid(shape, origin=origin, step=step, threads=threads)), bits(ref))
    # a region (a dask chunk) is the matching part of the whole fill
    start = tuple(s // 3 for s in shape)
    reg = tuple(s - s // 3 - s // 4 for s in shape)
    o, s_ = (origin,) * dims, (step,) * dims
    part = f._fill_region(shape, o, s_, start, reg)
    sl = tuple(slice(a, a + b) for a, b in zip(start, reg, strict=True))
    assert np.array_equal(bits(part), bits(ref[sl]))


def test_threads_never_change_points() -> None:
    f = nf.Field(kind="simplex", dims=3, seed=11, octaves=4)
    pts = np.random.default_rng(0).uniform(-1e5, 1e5, (10001, 3))
    ref = f.sample(pts, threads=1)
    for t in (2, 5, 16):
        assert np.array_equal(bits(f.sample(pts, threads=t)), bits(ref))


def test_points_dtypes_convert_exactly() -> None:
    f = nf.Field.from_recipe(FBM)
    ints = np.array([[1, 2], [30, -4]], dtype=np.int32)
    assert np.array_equal(bits(f.sample(ints)), bits(f.sample(ints.astype(np.float64))))
    f32 = np.array([[0.1, 0.2]], dtype=np.float32)
    assert np.array_equal(bits(f.sample(f32)), bits(f.sample(f32.astype(np.float64))))
    assert f.sample([[0.5, 0.25]]).shape == (1,)
    assert f.sample(np.zeros((2, 3, 2))).shape == (2, 3)
    nc = np.asfortranarray(np.random.default_rng(1).normal(size=(50, 2)) * 10)
    assert np.array_equal(bits(f.sample(nc)), bits(f.sample(np.ascontiguousarray(nc))))


def test_non_finite_coordinates_give_nan() -> None:
    f = nf.Field.from_recipe(FBM)
    v = f.sample([[np.nan, 0.0], [np.inf, 1.0], [0.0, -np.inf], [1e300, 0.0], [1.0, 2.0]])
    assert np.isnan(v[:4]).all() and np.isfinite(v[4])
    g = nf.Field(kind="perlin")
    vals, grad = g.gradient(points=[[np.nan, 1.0]])
    assert np.isnan(vals).all() and np.isnan(grad).all()


def test_gradient_matches_finite_differences() -> None:
    f = nf.Field(kind="perlin", dims=2, seed=5, wavelength=8, octaves=3)
    assert f.has_gradient
    rng = np.random.default_rng(2)
    pts = rng.uniform(-50, 50, (200, 2))
    v, g = f.gradient(points=pts)
    assert g.shape == (200, 2)
    assert np.array_equal(bits(v), bits(f.sample(pts)))
    h = 1e-3
    for a in range(2):
        e = np.zeros(2)
        e[a] = h
        fd = (f.sample(pts + e).astype(np.float64) - f.sample(pts - e)) / (2 * h)
        assert np.allclose(fd, g[:, a], atol=2e-2), a


def test_gradient_grid_equals_gradient_points() -> None:
    f = nf.Field(kind="simplex", dims=3, seed=9, frequency=0.2)
    v, g = f.gradient((3, 4, 5), origin=(1, 2, 3), step=0.5, threads=3)
    assert v.shape == (3, 4, 5) and g.shape == (3, 4, 5, 3)
    k, j, i = np.mgrid[0:3, 0:4, 0:5]
    pts = np.stack([3 + i * 0.5, 2 + j * 0.5, 1 + k * 0.5], axis=-1)
    pv, pg = f.gradient(points=pts)
    assert np.array_equal(bits(pv), bits(v)) and np.array_equal(bits(pg), bits(g))
    assert np.array_equal(bits(v), bits(f.grid((3, 4, 5), origin=(1, 2, 3), step=0.5)))


def test_gradient_refused_with_reason() -> None:
    with pytest.raises(ValueError, match="cellular"):
        nf.Field(kind="cellular").gradient((4, 4))
    with pytest.raises(ValueError, match="ridged"):
        nf.Field(kind="perlin", fractal="ridged").gradient(points=[[0.0, 0.0]])
    with pytest.raises(TypeError, match="exactly one"):
        nf.Field().gradient()


# ---- bad input: a ValueError/TypeError naming the argument and what is allowed -----------


def test_keywords_are_the_parameter_tables_keys() -> None:
    """Field(...) takes every top-level key of the core's table and the fractal's keys, and
    nothing else: a key added to the table fails here until Python offers it."""
    import inspect

    from noisefield import _native

    params = inspect.signature(nf.Field).parameters
    keywords = [k for k, p in params.items() if p.kind is not inspect.Parameter.VAR_KEYWORD]
    table = [k for k, _, _ in _native.RECIPE_PARAMS]
    top = [k for k in table if "." not in k]
    fractal = [k.removeprefix("fractal.") for k in table if k.startswith("fractal.")]
    assert sorted(keywords) == sorted(top + [k for k in fractal if k != "type"])
    assert tuple(top) == nf.RECIPE_KEYS
    # Each key's allowed range is what the core reports for a bad value.
    allowed = {k: a for k, a, _ in _native.RECIPE_PARAMS}
    with pytest.raises(ValueError, match=re.escape(allowed["fractal.octaves"])):
        nf.Field(octaves=40)


def test_unknown_recipe_keys() -> None:
    with pytest.raises(TypeError, match=r"`octave`.*allowed.*octaves"):
        nf.Field(kind="perlin", octave=3)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="octave"):
        nf.Field.from_recipe({"kind": "perlin", "fractal": {"type": "fbm", "octave": 3}})
    with pytest.raises(ValueError, match="colour"):
        nf.Field.from_recipe({"kind": "perlin", "colour": "red"})


def test_bad_recipe_values_name_key_and_range() -> None:
    with pytest.raises(ValueError, match=r"fractal.octaves.*40.*1 to 32"):
        nf.Field(octaves=40)
    with pytest.raises(ValueError, match=r"dims.*5.*1 to 4"):
        nf.Field(dims=5)
    with pytest.raises(ValueError, match="kind"):
        nf.Field(kind="plasma")
    with pytest.raises(ValueError, match="seed") as e:
        nf.Field(seed=-1)
    assert "line 1" not in str(e.value)
    with pytest.raises(ValueError, match=r"`frequency`.*nan.*finite"):
        nf.Field(frequency=float("nan"))
    with pytest.raises(TypeError, match="period"):
        nf.Field(period=[object(), 1])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="octaves"):
        nf.Field(fractal={"type": "fbm", "octaves": 3}, octaves=4)
    with pytest.raises(ValueError, match="recipe"):
        nf.Field.from_recipe("/no/such/file.json")
    with pytest.raises(TypeError, match="recipe"):
        nf.Field.from_recipe(42)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        nf.Field.from_recipe("{not json")


def test_bad_grid_arguments() -> None:
    f = nf.Field.from_recipe(FBM)
    with pytest.raises(ValueError, match=r"`shape` has 3 axes.*2D"):
        f.grid((2, 3, 4))
    with pytest.raises(TypeError, match=r"shape\[1\]"):
        f.grid((2, 3.5))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"shape\[0\].*-1"):
        f.grid((-1, 3))
    with pytest.raises(ValueError, match=r"origin\[1\].*nan"):
        f.grid((2, 2), origin=(0, float("nan")))
    with pytest.raises(ValueError, match="`step` has 3 values"):
        f.grid((2, 2), step=(1, 1, 1))
    with pytest.raises(TypeError, match="`origin`"):
        f.grid((2, 2), origin="0,0")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="threads"):
        f.grid((2, 2), threads=0)
    with pytest.raises(TypeError, match=r"`out`.*float32"):
        f.grid((2, 2), out=np.zeros((2, 2)))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="`out` has shape"):
        f.grid((2, 2), out=np.zeros((2, 3), np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        f.grid((4, 4), out=np.zeros((4, 8), np.float32)[:, ::2])
    ro = np.zeros((2, 2), np.float32)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        f.grid((2, 2), out=ro)


def test_absurd_sizes_are_refused_with_the_size_needed() -> None:
    f = nf.Field.from_recipe(FBM)
    with pytest.raises(ValueError, match=r"needs 372\.5 GiB.*dask"):
        f.grid((100_000, 1_000_000))
    with pytest.raises(ValueError, match=r"2\^40"):
        f.grid((2**21, 2**21))
    with pytest.raises(ValueError, match="GiB"):
        nf.Field(kind="perlin", dims=3).gradient((10_000, 10_000, 1000))


def test_bad_points() -> None:
    f = nf.Field.from_recipe(FBM)
    with pytest.raises(ValueError, match=r"`points` has shape \(4, 3\).*\(N, 2\)"):
        f.sample(np.zeros((4, 3)))
    with pytest.raises(TypeError, match="`points` has dtype complex128"):
        f.sample(np.zeros((4, 2), complex))
    with pytest.raises(TypeError, match="`points` has dtype"):
        f.sample([["a", "b"]])
    with pytest.raises(TypeError, match="`points` has dtype bool"):
        f.sample(np.zeros((1, 2), bool))
    with pytest.raises(ValueError, match="points"):
        f.sample(3.0)


def test_field_is_immutable() -> None:
    f = nf.Field()
    with pytest.raises(AttributeError):
        f.seed = 3  # type: ignore[attr-defined]


def test_lock_is_released_during_fills() -> None:
    f = nf.Field(kind="simplex", seed=1, octaves=8, warp={"amplitude": 2, "octaves": 2})
    t0 = time.perf_counter()
    f.grid((300, 300), threads=1)
    once = time.perf_counter() - t0
    reps = max(1, int(0.4 / max(once, 1e-4)))
    stamps: list[float] = []
    stop = threading.Event()

    def ticker() -> None:
        while not stop.is_set():
            stamps.append(time.perf_counter())

    th = threading.Thread(target=ticker)
    th.start()
    time.sleep(0.02)
    t0 = time.perf_counter()
    for _ in range(reps):
        f.grid((300, 300), threads=1)
    t1 = time.perf_counter()
    stop.set()
    th.join()
    during = [s for s in stamps if t0 <= s <= t1]
    # If the fill held the lock, the ticker would stall for a whole fill (`once` seconds) and
    # barely run; released, it ticks throughout.
    assert len(during) > 1000
    gaps = np.diff(np.array([t0, *during, t1]))
    assert gaps.max() < max(once * 0.8, 0.05), (gaps.max(), once)


def test_empty_and_4d_grids() -> None:
    f = nf.Field()
    assert f.grid((0, 5)).shape == (0, 5)
    assert f.grid((5, 0), threads=4).shape == (5, 0)
    assert f.sample(np.zeros((0, 2))).shape == (0,)
    v, g = f.gradient((0, 3))
    assert v.shape == (0, 3) and g.shape == (0, 3, 2)
    f4 = nf.Field(kind="simplex", dims=4, frequency=0.3, octaves=2)
    a = f4.grid((2, 3, 4, 5), threads=3)
    assert np.array_equal(bits(a), bits(f4.grid((2, 3, 4, 5))))
    assert bits(f4.sample([[4, 3, 2, 1]]))[0] == bits(a)[1, 2, 3, 4]


def test_messages_name_the_argument_and_what_is_allowed() -> None:
    with pytest.raises(ValueError, match=r"`seed` is 18446744073709551616; allowed a whole number"):
        nf.Field(seed=2**64)
    with pytest.raises(TypeError, match=r"argument `light` is 5; allowed a non-zero 3-vector"):
        nf.shade(np.zeros((2, 2, 2), np.float32), light=5)  # type: ignore[arg-type]
    deep: dict[str, object] = {"amplitude": 1}
    for _ in range(5000):
        deep = {"x": deep}
    with pytest.raises(ValueError, match=r"recipe key `warp` is nested too deeply"):
        nf.Field.from_recipe({"kind": "perlin", "warp": deep})
    with pytest.raises(ValueError, match=r"recipe key `interp` is 3; allowed \"lerp\""):
        nf.Field.from_recipe({"kind": "perlin", "interp": 3})
    with pytest.raises(ValueError, match=r"`wavelength` is 1e300; allowed 1e-9 to 1e12"):
        nf.Field(wavelength=1e300)


def test_a_single_period_means_every_axis_as_in_the_cli() -> None:
    a = nf.Field(kind="perlin", dims=3, wavelength=8, period=4)
    b = nf.Field(kind="perlin", dims=3, wavelength=8, period=[4, 4, 4])
    assert a.to_json() == b.to_json()
    assert np.array_equal(a.grid((4, 8, 8)), b.grid((4, 8, 8)))


class _Stop(Exception):
    pass


def test_a_signal_stops_a_long_fill_between_bands() -> None:
    # 2^28 samples of 8-octave simplex fBm on one thread: seconds of work. A timer signal 0.2 s
    # in must stop it part-way (signal handlers run between two bands), leaving rows unfilled.
    import signal

    def stop(signum: int, frame: object) -> None:
        raise _Stop

    f = nf.Field(kind="simplex", wavelength=64, octaves=8)
    out = np.full((16384, 16384), np.nan, dtype=np.float32)
    old = signal.signal(signal.SIGALRM, stop)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.2)
        with pytest.raises(_Stop):
            f.grid((16384, 16384), out=out, threads=1)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert np.isnan(out[-1]).all(), "the fill ran to the end before the signal was handled"
    assert not np.isnan(out[0]).any()
    # Banding changes no bit: a banded fill equals region fills of the same grid, across the
    # first band's last row.
    rows = nf._BAND_SAMPLES // 1000
    g = f.grid((rows + 100, 1000))
    assert np.array_equal(
        g[rows - 1 : rows + 1],
        f._fill_region((rows + 100, 1000), (0, 0), (1, 1), (rows - 1, 0), (2, 1000)),
    )
