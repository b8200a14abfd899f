"""The noise lecture, walked in Python: makes the pictures of docs/PYTHON.md.

    python python/examples/tutorial.py [OUTDIR]      (default docs/python)

Each step checks what the lecture says (asserts), then draws a small PNG. Pictures are written
with `noisefield.save` when the build has it, else with the few lines of PNG below.
"""

from __future__ import annotations

import struct
import sys
import zlib
from pathlib import Path

import numpy as np
import numpy.typing as npt

import noisefield as nf

OUT = (
    Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "docs/python"
)

# The lecture's n = 8 tables.
HASH_TABLE = [5, 2, 7, 1, 0, 3, 4, 6]
NOISE_TABLE = [k / 7 for k in range(8)]  # 0.00, 0.14, ..., 1.00
TABLES = {"hash_table": HASH_TABLE, "noise_table": NOISE_TABLE}


def write_png(path: Path, img: npt.NDArray[np.uint8]) -> None:
    """8-bit RGB PNG (rows, cols, 3)."""
    h, w, _ = img.shape
    raw = b"".join(b"\x00" + img[y].tobytes() for y in range(h))

    def chunk(t: bytes, d: bytes) -> bytes:
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))

    path.write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )
    print(f"wrote {path} ({path.stat().st_size // 1024} KB)")


def plot(
    curves: list[tuple[npt.NDArray[np.float32], tuple[int, int, int]]], h: int = 150
) -> npt.NDArray[np.uint8]:
    """Draw curves with values in [0, 1] (one sample per pixel column) on a white image."""
    w = len(curves[0][0])
    img = np.full((h, w, 3), 255, np.uint8)
    img[[0, -1], :] = 200  # a light frame
    img[:, [0, -1]] = 200
    for ys, col in curves:
        rows = np.round((1 - np.clip(ys, 0, 1)) * (h - 5) + 2).astype(int)
        for i in range(w):
            a, b = rows[i], rows[min(i + 1, w - 1)]
            lo, hi = min(a, b), max(a, b)
            img[lo : hi + 1, i] = col
    return img


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)

    # 1. latticeNoise(x) = noiseTable[hashTable[x % n]]: the "white" kind on the table hash.
    lattice = nf.Field(kind="white", dims=1, hash="table", table=TABLES, range="unit")
    xs = np.arange(-8, 24)
    want = np.array([NOISE_TABLE[HASH_TABLE[x % 8]] for x in xs], np.float32)
    assert np.array_equal(lattice.sample(xs), want)

    # 2. lerpNoise and smerpNoise: the "value" kind, interpolating the same lattice values.
    #    smerp is the lecture's S-curve x = 2t - 1, 0.5 + 0.75x - 0.25x^3 (= 3t^2 - 2t^3).
    lerp = nf.Field(kind="value", dims=1, hash="table", table=TABLES, range="unit", interp="lerp")
    smerp = nf.Field(kind="value", dims=1, hash="table", table=TABLES, range="unit", interp="smerp")
    assert np.array_equal(smerp.sample(xs), want)  # through the lattice values...
    t = 0.3
    s = 3 * t * t - 2 * t**3
    mid = want[8] + s * (want[9] - want[8])  # ...and the S-curve between them
    assert abs(float(smerp.sample([0.3])[0]) - mid) < 1e-6
    # One picture: x from 0 to 16 (two periods of n = 8), 32 pixels per lattice step.
    x = np.arange(512) / 32.0
    img = plot(
        [
            (lattice.sample(x), (170, 170, 170)),
            (lerp.sample(x), (60, 120, 220)),
            (smerp.sample(x), (220, 60, 40)),
        ]
    )
    write_png(OUT / "lattice_lerp_smerp.png", img)

    # 3. Pink noise: sum of smerpNoise(x * 2^i) / 2^i, i = 0..5, normalised (the lecture
    #    divides by 2). fbm with gain 1/2; seed_offset 0 keeps one table for every octave, so
    #    the sum still repeats every 8; jitter rescales each wavelength a little, so it doesn't.
    octave_curves = []
    colours = [
        (220, 60, 40),
        (230, 140, 30),
        (160, 160, 20),
        (40, 160, 80),
        (40, 120, 200),
        (120, 70, 180),
    ]
    for i in range(6):
        oct_i = nf.Field(
            kind="value",
            dims=1,
            hash="table",
            table=TABLES,
            range="unit",
            interp="smerp",
            frequency=2.0**i,
        )
        octave_curves.append((0.5 + (oct_i.sample(x) - 0.5) / 2**i, colours[i]))
    write_png(OUT / "pink_octaves.png", plot(octave_curves))
    pink = nf.Field(
        kind="value",
        dims=1,
        hash="table",
        table=TABLES,
        range="unit",
        interp="smerp",
        fractal={"type": "fbm", "octaves": 6, "seed_offset": 0},
    )
    x_long = np.arange(512) / 32.0  # 0..16: two periods
    p = pink.sample(x_long)
    assert np.array_equal(p[:256], p[256:])  # it repeats every n = 8
    nojit = nf.Field(
        kind="value",
        dims=1,
        hash="table",
        table=TABLES,
        range="unit",
        interp="smerp",
        fractal={"type": "fbm", "octaves": 6, "seed_offset": 0, "jitter": 0.1},
    )
    q = nojit.sample(x_long)
    assert not np.array_equal(q[:256], q[256:])  # rescaled wavelengths: no repeat
    write_png(OUT / "pink_1d.png", plot([(p, (40, 40, 40)), (q, (220, 60, 40))]))

    # 4. 2D: latticeNoise(x, y) = noiseTable[hashTable[(x + hashTable[y % n]) % n]],
    #    smerpNoise2 and 2D pink noise; here with the default n = 256 tables.
    l2 = nf.Field(kind="white", dims=2, hash="table", table=TABLES, range="unit")
    assert float(l2.sample([[3, 5]])[0]) == np.float32(
        NOISE_TABLE[HASH_TABLE[(3 + HASH_TABLE[5]) % 8]]
    )
    smooth2 = nf.Field(kind="value", dims=2, seed=3, hash="table", interp="smerp", wavelength=32)
    pink2 = nf.Field(
        kind="value", dims=2, seed=3, hash="table", interp="smerp", wavelength=64, octaves=6
    )
    a = smooth2.grid((192, 192))
    b = pink2.grid((192, 192))
    grey = [(0.0, (0, 0, 0)), (1.0, (255, 255, 255))]
    write_png(
        OUT / "smooth_and_pink_2d.png",
        np.concatenate(
            [
                nf.colorize(a, grey, range=(a.min(), a.max())),
                np.full((192, 6, 3), 255, np.uint8),
                nf.colorize(b, grey, range=(b.min(), b.max())),
            ],
            axis=1,
        ),
    )

    # 5. Colourise: the same kind of field through the sky and terrain gradients, and terrain
    #    lit by its analytic gradient (hillshade).
    sky = nf.Field(kind="perlin", seed=11, wavelength=96, octaves=6).grid((104, 156))
    terrain_f = nf.Field(kind="perlin", seed=5, wavelength=128, octaves=7)
    tv, tg = terrain_f.gradient((104, 156))
    lit = nf.shade(tg, nf.colorize(tv, "terrain"), z_scale=60.0)
    gap = np.full((104, 4, 3), 255, np.uint8)
    write_png(
        OUT / "colorize.png",
        np.concatenate(
            [
                nf.colorize(sky, "sky", range=(sky.min(), sky.max())),
                gap,
                nf.colorize(tv, "terrain"),
                gap,
                lit,
            ],
            axis=1,
        ),
    )

    # 6. Tileable noise: a period (in lattice cells) on every axis, through every octave. Four
    #    copies side by side show no seam; the fill of one tile equals the next tile bit for bit.
    tile = nf.Field(kind="perlin", seed=2, wavelength=32, period=[4, 4], octaves=5)
    one = tile.grid((128, 128))
    assert np.array_equal(
        one.view(np.uint32), tile.grid((128, 128), origin=(128, 256)).view(np.uint32)
    )
    write_png(
        OUT / "tile.png", nf.colorize(np.tile(one, (2, 2)), "ocean", range=(one.min(), one.max()))
    )


if __name__ == "__main__":
    main()
