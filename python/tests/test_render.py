"""colorize / shade / normal_map: the core's colour functions through numpy."""

from __future__ import annotations

import numpy as np
import pytest

import noisefield as nf

F = nf.Field(kind="perlin", seed=2, wavelength=16, octaves=4)


def test_colorize_shapes_and_presets() -> None:
    a = F.grid((20, 30))
    for name in nf.GRADIENTS:
        img = nf.colorize(a, name)
        assert img.shape == (20, 30, 3) and img.dtype == np.uint8
    # a preset equals its own stops given explicitly, and the stop-string form
    stops = nf.gradient_stops("terrain")
    assert np.array_equal(nf.colorize(a, stops), nf.colorize(a, "terrain"))
    text = ",".join(f"{p}:#{c[0]:02x}{c[1]:02x}{c[2]:02x}" for p, c in nf.gradient_stops("sky"))
    assert np.array_equal(nf.colorize(a, text), nf.colorize(a, "sky"))


def test_colorize_maps_the_range_ends_and_clamps() -> None:
    g = [(0.0, (0, 0, 0)), (1.0, "#ffffff")]
    v = np.array([-1.0, 1.0, -5.0, 5.0, np.nan, 0.0], np.float32)
    img = nf.colorize(v, g)
    assert img[:, 0].tolist() == [0, 255, 0, 255, 0, 128]
    u = nf.Field(kind="value", range="unit")
    assert nf.colorize(np.array([0.0, 1.0]), g, range=u)[:, 0].tolist() == [0, 255]
    assert nf.colorize(np.array([0.0, 1.0]), g, range=(0, 1))[:, 0].tolist() == [0, 255]


def test_colorize_errors() -> None:
    a = F.grid((4, 4))
    with pytest.raises(ValueError, match=r"gradient.*terrain"):
        nf.colorize(a, "terrian")
    with pytest.raises(ValueError, match="gradient"):
        nf.colorize(a, [(0.0, (0, 0, 0)), (0.5, (1, 1, 1))])
    with pytest.raises(ValueError, match="stop 1"):
        nf.colorize(a, [(0.0, (0, 0, 0)), (1.0, (1, 1, 300))])
    with pytest.raises(TypeError, match="gradient"):
        nf.colorize(a, 3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="range"):
        nf.colorize(a, range=(1, 1))
    with pytest.raises(TypeError, match="values"):
        nf.colorize(np.array(["x"]))


def test_shade_and_normal_map() -> None:
    v, g = F.gradient((32, 32))
    s = nf.shade(g, z_scale=8.0)
    assert s.shape == (32, 32) and s.dtype == np.float32
    assert s.min() >= 0.0 and s.max() <= 1.0 and s.std() > 0
    lit = nf.shade(g, nf.colorize(v), z_scale=8.0)
    assert lit.shape == (32, 32, 3) and lit.dtype == np.uint8
    # a flat field faces straight up
    flat = np.zeros((2, 2, 2), np.float32)
    assert nf.normal_map(flat).reshape(-1, 3).tolist() == [[128, 128, 255]] * 4
    assert np.allclose(nf.shade(flat, light=(0, 0, 5)), 1.0)
    with pytest.raises(ValueError, match="grad"):
        nf.shade(np.zeros((4, 4, 5), np.float32))
    with pytest.raises(ValueError, match="light"):
        nf.shade(g, light=(0, 0, 0))
    with pytest.raises(ValueError, match="rgb"):
        nf.shade(g, np.zeros((3, 3, 3), np.uint8))


def test_tutorial_runs_and_its_lecture_checks_hold(tmp_path) -> None:
    """python/examples/tutorial.py asserts the lecture's formulas (n = 8 tables, smerp, pink
    noise repeating every n, tiling) and writes the docs' pictures."""
    import runpy
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "examples" / "tutorial.py"
    old = sys.argv
    sys.argv = [str(script), str(tmp_path)]
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.argv = old
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 6
    for p in tmp_path.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size < 100_000


def test_save_formats(tmp_path) -> None:
    a = F.grid((40, 60))
    nf.save(tmp_path / "a.npy", a)
    back = np.load(tmp_path / "a.npy")
    assert back.dtype == np.float32 and np.array_equal(back.view(np.uint32), a.view(np.uint32))
    vol = nf.Field(kind="simplex", dims=3).grid((3, 4, 5))
    nf.save(tmp_path / "v.npy", vol)
    assert np.array_equal(np.load(tmp_path / "v.npy"), vol)
    for name in ("a.png", "a.exr", "a.tif", "a.r16"):
        nf.save(tmp_path / name, a, range=F)
        assert (tmp_path / name).stat().st_size > 100
    assert (tmp_path / "a.r16").stat().st_size == 40 * 60 * 2
    nf.save(tmp_path / "g.png", a, gradient="terrain", range=(-1, 1))
    nf.save(tmp_path / "h.png", a, bits=16)
    assert (tmp_path / "g.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    nf.save(tmp_path / "c.png", nf.colorize(a, "sky"))
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match=r"extension.*\.png"):
        nf.save(tmp_path / "a.jpg", a)
    with pytest.raises(ValueError, match="bits"):
        nf.save(tmp_path / "a.png", a, bits=12)
    with pytest.raises(ValueError, match="range"):
        nf.save(tmp_path / "a.png", a, range="full")
    with pytest.raises(ValueError, match="RGB image"):
        nf.save(tmp_path / "c.npy", nf.colorize(a))
    with pytest.raises(OSError):
        nf.save(tmp_path / "no" / "such" / "dir.npy", a)
