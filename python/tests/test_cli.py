"""`python -m noisefield zarr`, and bit-identity with the Rust CLI's .npy output."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, bits

import noisefield as nf

zarr = pytest.importorskip("zarr")

RECIPE = {
    "kind": "perlin",
    "dims": 2,
    "seed": 3,
    "wavelength": 20,
    "fractal": {"type": "fbm", "octaves": 5},
}


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "noisefield", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).parent,
    )


def test_zarr_command_writes_the_field_with_a_progress_bar(tmp_path: Path) -> None:
    rp = tmp_path / "r.json"
    rp.write_text(json.dumps(RECIPE))
    out = tmp_path / "o.zarr"
    r = run(
        "zarr",
        str(rp),
        "--shape",
        "300x250",
        "--chunks",
        "64",
        "-o",
        str(out),
        "--origin",
        "10,-5",
        "--step",
        "0.5,2",
        "--progress",
        "--workers",
        "2",
    )
    assert r.returncode == 0, r.stderr
    assert "100.0%" in r.stderr and "20/20 chunks" in r.stderr
    z = zarr.open_array(str(out), mode="r")
    assert z.shape == (300, 250) and z.chunks == (64, 64)
    f = nf.Field.from_recipe(RECIPE)
    assert np.array_equal(bits(z[...]), bits(f.grid((300, 250), origin=(10, -5), step=(0.5, 2))))
    assert z.attrs["noisefield"]["recipe"] == f.recipe
    # refuses to overwrite by default; 3D works
    r = run("zarr", str(rp), "--shape", "3x3", "-o", str(out))
    assert r.returncode == 2 and "--overwrite" in r.stderr
    f3 = {"kind": "simplex", "dims": 3, "seed": 1, "frequency": 0.1}
    r = run(
        "zarr",
        json.dumps(f3),
        "--shape",
        "5x30x20",
        "--chunks",
        "2x16x16",
        "-o",
        str(out),
        "--overwrite",
        "-q",
    )
    assert r.returncode == 0 and r.stderr == ""
    assert np.array_equal(
        bits(zarr.open_array(str(out), mode="r")[...]),
        bits(nf.Field.from_recipe(f3).grid((5, 30, 20))),
    )


@pytest.mark.parametrize(
    ("args", "msg"),
    [
        (["--shape", "10x10x10"], "`--shape` has 3 axes"),
        (["--shape", "10xa"], "--shape"),
        (["--shape", "10x10", "--chunks", "0"], "--chunks"),
        (["--shape", "10x10", "--origin", "1,2,3"], "--origin"),
    ],
)
def test_zarr_command_errors(tmp_path: Path, args: list[str], msg: str) -> None:
    r = run("zarr", json.dumps(RECIPE), *args, "-o", str(tmp_path / "x.zarr"))
    assert r.returncode == 2
    assert msg in r.stderr
    assert "Traceback" not in r.stderr and "panicked" not in r.stderr


def test_bad_recipe_and_command(tmp_path: Path) -> None:
    r = run(
        "zarr", '{"kind": "perlin", "octaves": 3}', "--shape", "4x4", "-o", str(tmp_path / "x.zarr")
    )
    assert r.returncode == 2 and "octaves" in r.stderr and "Traceback" not in r.stderr
    r = run("render")
    assert r.returncode == 2 and "zarr" in r.stderr


def _cli() -> str | None:
    env = os.environ.get("NOISEFIELD_CLI")
    if env:
        return env
    built = [
        p
        for p in (REPO / "target/release/noisefield", REPO / "target/debug/noisefield")
        if p.is_file()
    ]
    if built:
        return str(max(built, key=lambda p: p.stat().st_mtime))  # the freshest build
    return shutil.which("noisefield")


def test_bit_identical_to_the_rust_cli_npy(tmp_path: Path) -> None:
    cli = _cli()
    if cli is None:
        pytest.skip("no `noisefield` CLI binary built (target/*/noisefield or NOISEFIELD_CLI)")
    rp = tmp_path / "r.json"
    rp.write_text(json.dumps(RECIPE))
    out = tmp_path / "o.npy"
    r = subprocess.run(
        [cli, "render", str(rp), "--size", "96x64", "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    if r.returncode != 0 or not out.is_file():
        pytest.skip(f"the CLI did not render .npy here: {(r.stderr or r.stdout).strip()[:200]}")
    a = np.load(out)
    assert a.dtype == np.float32 and a.shape == (64, 96)
    assert np.array_equal(bits(a), bits(nf.Field.from_recipe(RECIPE).grid((64, 96))))


def test_zarr_command_checks_free_space_first(tmp_path: Path) -> None:
    # 10^6 x 10^6 float32 is about 3.6 TiB: more than this disk has.
    out = tmp_path / "huge.zarr"
    r = run("zarr", json.dumps(RECIPE), "--shape", "1000000x1000000", "-o", str(out))
    assert r.returncode == 2, r.stderr
    assert "3.6 TiB" in r.stderr and "--no-space-check" in r.stderr
    assert not out.exists()
