"""Lazy dask arrays of noise fields: larger than one machine, seamless by construction.

Every chunk of :func:`grid` is a *region of one global grid*, filled by the native core: a region's
samples are the same float64 coordinates as the whole grid's, so any chunking, any scheduler and
any number of workers give the bytes of one big :meth:`noisefield.Field.grid` call.

Needs ``dask[array]`` (and ``distributed`` for clusters, ``zarr`` for ``.to_zarr``)::

    import noisefield, noisefield.dask
    f = noisefield.Field(kind="simplex", wavelength=512, octaves=8)
    a = noisefield.dask.grid(f, (100_000, 100_000), chunks=4096)
    a.to_zarr("terrain.zarr")
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import (
    Coords,
    Field,
    FloatArray,
    Shape,
    _coords,
    _native,
    _shape,
    _show,
    _show_int,
    _show_shape,
)

if TYPE_CHECKING:
    import dask.array

__all__ = ["grid"]


@functools.lru_cache(maxsize=32)
def _compiled(recipe_json: str) -> _native.NativeField:
    return _native.NativeField(recipe_json)


def _fill_chunk(
    recipe_json: str,
    shape: tuple[int, ...],
    origin: tuple[float, ...],
    step: tuple[float, ...],
    start: tuple[int, ...],
    region: tuple[int, ...],
) -> FloatArray:
    """One chunk (all arguments x-first): the region (start, region) of the grid."""
    arr = np.empty(region[::-1], dtype=np.float32)
    _compiled(recipe_json).fill_grid(shape, origin, step, start, region, arr, None, 1)
    return arr


def grid(
    field: Field | Mapping[str, Any] | str,
    shape: Shape,
    chunks: int | str | Sequence[int] | Sequence[Sequence[int]] = 4096,
    origin: Coords = None,
    step: Coords = None,
) -> dask.array.Array:
    """A lazy ``dask.array.Array`` (float32) equal, bit for bit, to
    ``field.grid(shape, origin, step)``.

    ``field``: a :class:`noisefield.Field` or a recipe (dict, JSON text, path).
    ``shape``, ``origin``, ``step``: numpy order, as in :meth:`noisefield.Field.grid`.
    ``chunks``: anything ``dask.array`` accepts (an int for every axis, a tuple per axis,
    ``"auto"``); default 4096 (64 MiB float32 chunks in 2D). Each task fills one chunk natively
    on one thread (the scheduler supplies the parallelism); the lock is released meanwhile, so
    the threaded scheduler runs chunks in parallel too.
    """
    import dask.array as da
    from dask.array.core import normalize_chunks
    from dask.base import tokenize
    from dask.highlevelgraph import HighLevelGraph

    f = field if isinstance(field, Field) else Field._from_source(field, "field")
    d = f.dims
    shp = _shape(shape, d)
    org = _coords("origin", origin, d, 0.0)
    stp = _coords("step", step, d, 1.0)
    n = math.prod(shp)
    if n > _native.MAX_SAMPLES:
        raise ValueError(
            f"argument `shape` {_show_shape(shp)} has {_show_int(n)} samples; at most 2^40 "
            "samples per grid (the core's limit on one grid's indices)"
        )
    if _has_bool(chunks):
        raise TypeError(
            f"argument `chunks` is {_show(chunks)}; allowed a whole number of samples per chunk "
            "(at least 1) for every axis, one per axis, a tuple of chunk sizes per axis, or "
            "'auto' (not True or False)"
        )
    if any(x <= 0 for x in _chunk_sizes(chunks)):
        raise ValueError(
            f"argument `chunks` is {_show(chunks)}; chunk sizes must be at least 1 (or 'auto')"
        )
    try:
        norm = normalize_chunks(chunks, shp, dtype=np.float32)
    except (ValueError, TypeError, ArithmeticError) as e:
        raise ValueError(f"argument `chunks` is {_show(chunks)}: {e}") from None
    recipe_json = f.to_json()
    name = "noisefield-grid-" + tokenize(recipe_json, shp, norm, org, stp)
    xs, xo, xt = shp[::-1], org[::-1], stp[::-1]
    starts = [tuple(int(s) for s in np.cumsum((0, *c[:-1]))) for c in norm]
    dsk: dict[Any, Any] = {}
    for idx in np.ndindex(*(len(c) for c in norm)):
        st = tuple(starts[a][i] for a, i in enumerate(idx))
        rg = tuple(norm[a][i] for a, i in enumerate(idx))
        dsk[(name, *idx)] = (_fill_chunk, recipe_json, xs, xo, xt, st[::-1], rg[::-1])
    graph = HighLevelGraph.from_collections(name, dsk, dependencies=())
    meta = np.empty((0,) * d, dtype=np.float32)
    return da.Array(graph, name, norm, dtype=np.float32, meta=meta)


def _chunk_sizes(chunks: object) -> list[int]:
    """Every whole-number chunk size in a ``chunks`` argument (an int, or sequences of them)."""
    if isinstance(chunks, (bool, np.bool_)):
        return []
    if isinstance(chunks, (int, np.integer)):
        return [int(chunks)]
    if isinstance(chunks, (tuple, list)):
        return [x for c in chunks for x in _chunk_sizes(c)]
    return []


def _has_bool(chunks: object) -> bool:
    """Whether a ``chunks`` argument holds True or False anywhere (dask would read them as 1
    and 0)."""
    if isinstance(chunks, (bool, np.bool_)):
        return True
    if isinstance(chunks, (tuple, list)):
        return any(_has_bool(c) for c in chunks)
    return False
