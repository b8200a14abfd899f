"""Type-checked with `mypy --strict` by python/test.sh: ordinary use must type-check cleanly."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

import noisefield
import noisefield.dask

f: noisefield.Field = noisefield.Field(kind="perlin", dims=2, seed=1, octaves=6, wavelength=64)
g = noisefield.Field.from_recipe({"kind": "simplex", "dims": 3})
h = noisefield.Field.from_recipe('{"kind": "value"}')
a: npt.NDArray[np.float32] = f.grid((256, 512), origin=(0.0, 10.0), step=0.5, threads=2)
out = np.empty((256, 512), dtype=np.float32)
b: npt.NDArray[np.float32] = f.grid((256, 512), out=out)
v: npt.NDArray[np.float32] = g.sample(np.zeros((10, 3)))
vals, grad = f.gradient((64, 64))
pv, pg = f.gradient(points=[[0.0, 1.0]])
lo, hi = f.range
dims: int = f.dims
ok: bool = f.has_gradient
recipe: dict[str, object] = f.recipe
text: str = f.to_json()
lazy = noisefield.dask.grid(f, (100_000, 100_000), chunks=4096)
same: bool = f == g
