"""noisefield: deterministic, exact, tileable procedural noise for numpy and dask.

A binding of the Rust core (``crates/noisefield``): every number comes from the same code as the
``noisefield`` command and the Rust library, bit for bit.

Conventions
-----------
* **Shapes are numpy shapes**: ``(cols,)``, ``(rows, cols)``, ``(depth, rows, cols)``,
  ``(time, depth, rows, cols)``. ``origin`` and ``step`` are given in the *same order as the
  shape* (one entry per array axis). The sample ``a[j, i]`` of a 2D grid lies at the point
  ``x = origin[1] + i * step[1]``, ``y = origin[0] + j * step[0]``.
* **Points are coordinates**: an ``(N, dims)`` array whose columns are ``x, y, z, w``.
  Gradients are vectors in the same coordinate order: ``grad[..., 0]`` is d value / dx.
* **Values** are float32 in ``field.range``: ``(-1, 1)`` (``range="signed"``, the default) or
  ``(0, 1)`` (``range="unit"``); the ``compat`` recipes may leave it by about 4%.
* **Non-finite coordinates** (NaN, +-inf), and coordinates whose lattice position reaches
  2^52 in magnitude, give NaN (and a NaN gradient); nothing is raised.
* ``threads`` never changes a result: a fill is split into regions of one grid, and a region's
  samples are the same float64 numbers as the whole grid's.
* The interpreter lock is released during every fill.
"""

from __future__ import annotations

import json
import math
import operator
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Final, Literal, Never, TypeAlias

import numpy as np
import numpy.typing as npt

from . import _native

__all__ = [
    "CORE_VERSION",
    "MAX_SAMPLES",
    "Field",
    "FloatArray",
    "__version__",
]

__version__: Final = "0.1.0"
CORE_VERSION: Final[str] = _native.CORE_VERSION
#: The most samples one grid may have (2^40), the core's limit.
MAX_SAMPLES: Final[int] = _native.MAX_SAMPLES

FloatArray: TypeAlias = npt.NDArray[np.float32]
Shape: TypeAlias = int | Sequence[int]
Coords: TypeAlias = float | Sequence[float] | None

#: Top-level recipe keys, from the core's parameter table (``spec/recipe.schema.json``).
RECIPE_KEYS: Final = tuple(k for k, _, _ in _native.RECIPE_PARAMS if "." not in k)
#: Fractal keys that ``Field(...)`` also accepts at the top level (``octaves=6``).
FRACTAL_KEYS: Final = tuple(
    k.removeprefix("fractal.")
    for k, _, _ in _native.RECIPE_PARAMS
    if k.startswith("fractal.") and k != "fractal.type"
)

#: Grid fills are cut into bands of about this many samples (``Field._fill_bands``), so that
#: Ctrl-C is seen between two of them: a band takes milliseconds to about a second. Each band
#: is one core fill, which splits the grid's x axis again (25-40 us for a 2048-sample row, 1-2%
#: of the fastest 2048 x 2048 fills), so a 2048 x 2048 grid is one band.
_BAND_SAMPLES: Final = 1 << 22

#: Fills of fewer samples than this run on one thread when ``threads`` is None.
_AUTO_THREADS_MIN: Final = 1 << 16


#: The allowed values of every recipe key, in words (the core's parameter table).
_ALLOWED: Final = {k: words for k, words, _ in _native.RECIPE_PARAMS}

#: Recipes nest a few levels deep (``warp.fractal.octaves``); deeper is refused by name.
_MAX_DEPTH: Final = 64


def _show_int(v: int) -> str:
    """An integer as a message shows it: in full up to 40 digits, else by its digit count and
    size (``str()`` of an integer past 4300 digits raises)."""
    a = abs(v)
    if a < 10**40:
        return str(v)
    digits = int(math.log10(a)) + 1
    if 10 ** (digits - 1) > a:  # log10 rounded up at a power of ten
        digits -= 1
    elif 10**digits <= a:
        digits += 1
    try:
        about = repr(float(v))
    except OverflowError:
        lead = a // 10 ** (digits - 3)
        about = f"{'-' if v < 0 else ''}{lead // 100}.{lead % 100:02d}e+{digits - 1}"
    return f"an integer of {digits} digits, about {about}"


def _show(v: object) -> str:
    """A value as a message shows it: its repr (shortened past 80 characters) and its type;
    None as None, integers as :func:`_show_int` spells them."""
    if v is None:
        return "None"
    if isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)):
        return _show_int(int(v))
    if isinstance(v, float):
        return repr(v)
    try:
        r = repr(v)
    except ValueError:  # (a container of integers past 4300 digits)
        return f"a {type(v).__name__}"
    if len(r) > 80:
        return f"{r[:60]}...{r[-12:]} ({type(v).__name__}, {len(r)} characters in full)"
    return f"{r} ({type(v).__name__})"


def _allowed(path: str, fallback: str = "") -> str:
    """`; allowed ...` for the recipe key at `path` (`period[1]`: an entry of `period`), from
    the core's parameter table; `fallback` for a key the table does not have."""
    key = re.sub(r"\[\d+\]", "", path)
    words = _ALLOWED.get(key)
    if words is None:
        return f"; allowed {fallback}" if fallback else ""
    return f"; allowed {words}" if key == path else f"; `{key}` allows {words}"


def _plain(v: object, path: str, depth: int = 0) -> object:
    """`v` as plain JSON data (numpy scalars and arrays, tuples made lists), refusing by its key
    path what JSON cannot carry to the core: NaN, infinity, numbers past float64's range
    (about 1.8e308) and values that are not JSON values."""
    if depth > _MAX_DEPTH:
        top = re.split(r"[.\[]", path, maxsplit=1)[0]
        raise ValueError(
            f"recipe key `{top}` is nested too deeply (more than {_MAX_DEPTH} levels); allowed "
            "the recipe's own keys, whose objects hold numbers, strings and lists "
            "(spec/recipe.schema.json)"
        )
    if v is None or isinstance(v, (str, bool)):
        return v
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        i = int(v)
        try:
            float(i)
        except OverflowError:
            raise ValueError(
                f"recipe key `{path}` is {_show_int(i)}, past the largest number a recipe can "
                f"hold (about 1.8e308){_allowed(path)}"
            ) from None
        return i
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if not math.isfinite(x):
            raise ValueError(
                f"recipe key `{path}` is {x!r}{_allowed(path, 'finite numbers')} (a recipe "
                "holds finite numbers only: no NaN or infinity)"
            )
        return x
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return [_plain(x, f"{path}[{i}]", depth + 1) for i, x in enumerate(v)]
    if isinstance(v, Mapping):
        return {k: _plain(x, f"{path}.{k}", depth + 1) for k, x in v.items()}
    raise TypeError(
        f"recipe key `{path}` is {_show(v)}; allowed numbers, strings, true/false, None, lists "
        "and dicts (JSON values)"
    )


def _dumps(recipe: Mapping[str, Any]) -> str:
    plain = {}
    for k, v in recipe.items():
        if not isinstance(k, str):
            raise TypeError(f"recipe keys must be strings; got {_show(k)}")
        plain[k] = _plain(v, k)
    try:
        return json.dumps(plain, allow_nan=False)
    except (TypeError, ValueError) as e:  # (a nested key that JSON cannot hold, e.g. a tuple)
        raise TypeError(f"recipe is not JSON data: {e}") from None


def _load_source(source: object, name: str = "recipe") -> str:
    """JSON text of a recipe given as JSON text, a dict, or a path to a .json/.toml file
    (`name`: the argument that holds it, for the messages)."""
    if isinstance(source, Mapping):
        return _dumps(source)
    if isinstance(source, str) and source.lstrip().startswith("{"):
        return source
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        if not path.is_file():
            raise ValueError(
                f"argument `{name}` is {str(source)!r}: neither JSON text (starting with '{{') "
                "nor the path of an existing .json or .toml file"
            )
        text = path.read_text(encoding="utf-8")
        if path.suffix.lower() == ".toml":
            import tomllib

            try:
                return _dumps(tomllib.loads(text))
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"recipe file {str(path)!r} is not valid TOML: {e}") from None
        return text
    what = "a noisefield.Field, " if name == "field" else ""
    raise TypeError(
        f"argument `{name}` is {_show(source)}; allowed {what}a dict, JSON text, "
        "or a path (str or os.PathLike) to a .json or .toml file"
    )


def _index(name: str, v: object, allowed: str = "a whole number") -> int:
    if isinstance(v, (bool, np.bool_)):
        raise TypeError(f"argument `{name}` is {_show(v)}; allowed {allowed}")
    try:
        return operator.index(v)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"argument `{name}` is {_show(v)}; allowed {allowed}") from None


def _shape(shape: object, dims: int, name: str = "shape") -> tuple[int, ...]:
    if isinstance(shape, (int, np.integer)) and not isinstance(shape, bool):
        items: list[object] = [shape]
    elif isinstance(shape, (Sequence, np.ndarray)) and not isinstance(shape, str):
        items = list(shape)
    else:
        raise TypeError(
            f"argument `{name}` is {_show(shape)}; allowed a tuple of {dims} whole "
            f"numbers in numpy order ({_axes_names(dims)})"
        )
    if len(items) != dims:
        raise ValueError(
            f"argument `{name}` has {len(items)} axes; this field is {dims}D and needs {dims} "
            f"({_axes_names(dims)}; use 1 on an axis to take a slice)"
        )
    out = tuple(_index(f"{name}[{i}]", v) for i, v in enumerate(items))
    for i, v in enumerate(out):
        if v < 0:
            raise ValueError(f"argument `{name}[{i}]` is {_show_int(v)}; allowed 0 or more samples")
    return out


def _axes_names(dims: int) -> str:
    return ", ".join(("time", "depth", "rows", "cols")[4 - dims :])


def _coords(name: str, v: object, dims: int, default: float) -> tuple[float, ...]:
    if v is None:
        return (default,) * dims
    if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
        items: list[object] = [v] * dims
    elif isinstance(v, (Sequence, np.ndarray)) and not isinstance(v, str):
        items = list(v)
    else:
        raise TypeError(
            f"argument `{name}` is {_show(v)}; allowed a number or a sequence of "
            f"{dims} numbers in the shape's order ({_axes_names(dims)})"
        )
    if len(items) != dims:
        raise ValueError(
            f"argument `{name}` has {len(items)} values; this field is {dims}D and needs {dims} "
            f"in the shape's order ({_axes_names(dims)})"
        )
    one = not isinstance(v, (Sequence, np.ndarray))  # (a number for every axis)
    out = []
    for i, x in enumerate(items):
        at = name if one else f"{name}[{i}]"
        if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
            raise TypeError(f"argument `{at}` is {_show(x)}; allowed a finite number")
        try:
            f = float(x)
        except OverflowError:
            f = math.inf
        if not math.isfinite(f):
            shown = _show_int(int(x)) if isinstance(x, (int, np.integer)) else repr(f)
            raise ValueError(
                f"argument `{at}` is {shown}; allowed a finite number (float64: at most about "
                "1.8e308 in magnitude)"
            )
        out.append(f)
    return tuple(out)


def _physical_memory() -> int | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def _fmt_bytes(n: int) -> str:
    for unit, s in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= s:
            return f"{n / s:.1f} {unit}"
    return f"{n} bytes"


def _show_shape(shape: tuple[int, ...]) -> str:
    return "(" + ", ".join(map(_show_int, shape)) + ("," if len(shape) == 1 else "") + ")"


def _check_size(name: str, shape: tuple[int, ...], bytes_per_sample: int) -> int:
    n = math.prod(shape)
    need = n * bytes_per_sample
    if n > MAX_SAMPLES:
        raise ValueError(
            f"argument `{name}` {_show_shape(shape)} has {_show_int(n)} samples "
            f"({_fmt_bytes(need)}); at most 2^40 "
            "samples per grid: use noisefield.dask.grid for larger fields"
        )
    mem = _physical_memory()
    if mem is not None and need > mem:
        raise ValueError(
            f"argument `{name}` {shape} needs {_fmt_bytes(need)} ({n} samples of "
            f"{bytes_per_sample} bytes), more than this machine's {_fmt_bytes(mem)} of memory: "
            "use noisefield.dask.grid (chunked, lazy, writable to Zarr)"
        )
    return n


def _threads(threads: object, n: int) -> int:
    if threads is None:
        if n < _AUTO_THREADS_MIN:
            return 1
        return max(1, min(os.cpu_count() or 1, 64))
    allowed = "a whole number from 1 to 1024, or None (automatic)"
    t = _index("threads", threads, allowed)
    if not 1 <= t <= 1024:
        raise ValueError(f"argument `threads` is {_show_int(t)}; allowed {allowed}")
    return t


def _check_out(out: object, shape: tuple[int, ...], name: str = "out") -> FloatArray:
    if not isinstance(out, np.ndarray):
        raise TypeError(
            f"argument `{name}` is a {type(out).__name__}; allowed a numpy float32 array "
            f"of shape {shape}, or None"
        )
    if out.dtype != np.float32:
        raise TypeError(f"argument `{name}` has dtype {out.dtype}; allowed float32")
    if out.shape != shape:
        raise ValueError(f"argument `{name}` has shape {out.shape}; this call needs {shape}")
    if not out.flags.c_contiguous:
        raise ValueError(f"argument `{name}` must be C-contiguous (np.ascontiguousarray)")
    if not out.flags.writeable:
        raise ValueError(f"argument `{name}` is read-only; allowed a writeable array")
    return out


def _points(points: object, dims: int) -> tuple[npt.NDArray[np.float64], tuple[int, ...]]:
    """(N, dims) C-contiguous float64 points, and the leading shape of the result."""
    if isinstance(points, np.ndarray):
        arr = points
    else:
        try:
            arr = np.asarray(points)
        except (ValueError, TypeError) as e:
            raise TypeError(f"argument `points` cannot be read as an array: {e}") from None
    if arr.dtype.kind not in "fiu":
        raise TypeError(
            f"argument `points` has dtype {arr.dtype}; allowed real numbers "
            "(float64 preferred; float32 and integers are converted exactly)"
        )
    if dims == 1 and arr.ndim == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim == 0 or arr.shape[-1] != dims:
        raise ValueError(
            f"argument `points` has shape {arr.shape}; a {dims}D field needs (N, {dims}) "
            f"(columns {', '.join('xyzw'[:dims])})" + (" or (N,)" if dims == 1 else "")
        )
    lead = arr.shape[:-1]
    flat = np.ascontiguousarray(arr.reshape(-1, dims), dtype=np.float64)
    return flat, lead


class Field:
    """A noise field compiled from a recipe.

    ``Field(kind="perlin", dims=2, seed=1, wavelength=64, octaves=6)``: the keywords are the
    recipe's keys (``spec/recipe.schema.json``); the fractal's keys (``octaves``,
    ``lacunarity``, ``gain``, ``hurst``, ``seed_offset``, ``jitter``, ``offset``) may also be
    given at the top level, and ``fractal`` may be a type name (``"fbm"``, ``"ridged"``,
    ``"billow"``, ``"turbulence"``, ``"hybrid"``) or the whole dict. Giving fractal keys without
    ``fractal`` means fBm (the lecture's pink noise).

    Every key is checked by the core: a bad value raises ``ValueError`` naming the key, the value
    and the allowed range. A ``Field`` is immutable, hashable, picklable (it travels as its
    recipe) and safe to use from many threads at once.
    """

    __slots__ = ("_json", "_native")

    _native: _native.NativeField
    _json: str

    def __init__(
        self,
        kind: str = "perlin",
        dims: int = 2,
        seed: int = 0,
        *,
        hash: Literal["prime", "table"] | None = None,
        table: Mapping[str, Any] | None = None,
        interp: Literal["lerp", "smerp", "quintic", "cosine"] | None = None,
        frequency: float | None = None,
        wavelength: float | None = None,
        range: Literal["signed", "unit"] | None = None,
        fractal: str | Mapping[str, Any] | None = None,
        octaves: int | None = None,
        lacunarity: float | None = None,
        gain: float | None = None,
        hurst: float | None = None,
        seed_offset: int | None = None,
        jitter: float | None = None,
        offset: float | None = None,
        warp: Mapping[str, Any] | None = None,
        period: int | Sequence[int] | None = None,
        cellular: Mapping[str, Any] | None = None,
        sines: Mapping[str, Any] | None = None,
        compat: Literal["perlin2002", "gustavson2005"] | None = None,
        **unknown: Never,
    ) -> None:
        if unknown:
            bad = ", ".join(f"`{k}`" for k in unknown)
            raise TypeError(
                f"Field() got unknown recipe key(s) {bad}; allowed "
                + ", ".join(RECIPE_KEYS + FRACTAL_KEYS)
            )
        recipe: dict[str, Any] = {"kind": kind, "dims": dims, "seed": seed}
        for k, v in (
            ("hash", hash),
            ("table", table),
            ("interp", interp),
            ("frequency", frequency),
            ("wavelength", wavelength),
            ("range", range),
            ("warp", warp),
            ("period", period),
            ("cellular", cellular),
            ("sines", sines),
            ("compat", compat),
        ):
            if v is not None:
                recipe[k] = v
        flat = {
            k: v
            for k, v in (
                ("octaves", octaves),
                ("lacunarity", lacunarity),
                ("gain", gain),
                ("hurst", hurst),
                ("seed_offset", seed_offset),
                ("jitter", jitter),
                ("offset", offset),
            )
            if v is not None
        }
        if fractal is not None or flat:
            if fractal is None:
                fr: dict[str, Any] = {"type": "fbm"}
            elif isinstance(fractal, str):
                fr = {"type": fractal}
            elif isinstance(fractal, Mapping):
                fr = dict(fractal)
            else:
                raise TypeError(
                    f"argument `fractal` is {_show(fractal)}; allowed a type name "
                    "(fbm, ridged, billow, turbulence, hybrid) or a dict"
                )
            for k, v in flat.items():
                if k in fr and fr[k] != v:
                    raise ValueError(
                        f"argument `{k}` is {v!r} but `fractal` has {k} = {fr[k]!r}; give one"
                    )
                fr[k] = v
            recipe["fractal"] = fr
        try:
            self._set(_dumps(recipe))
        except ValueError as e:
            # The JSON is ours, not the caller's: its line and column say nothing to them.
            raise ValueError(re.sub(r" at line \d+ column \d+$", "", str(e))) from None

    def _set(self, text: str) -> None:
        native = _native.NativeField(text)
        object.__setattr__(self, "_native", native)
        object.__setattr__(self, "_json", native.recipe_json())

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("a Field is immutable; make a new one from a changed .recipe")

    @classmethod
    def from_recipe(cls, recipe: str | os.PathLike[str] | Mapping[str, Any]) -> Field:
        """A field from a recipe: a dict, JSON text, or the path of a ``.json`` or ``.toml``
        file (the same files the ``noisefield`` command reads)."""
        return cls._from_source(recipe, "recipe")

    @classmethod
    def _from_source(cls, source: object, name: str) -> Field:
        """:meth:`from_recipe` of a recipe that the argument `name` holds (for the messages)."""
        self = cls.__new__(cls)
        self._set(_load_source(source, name))
        return self

    @property
    def recipe(self) -> dict[str, Any]:
        """The recipe as a dict (a fresh copy): ``Field.from_recipe(f.recipe) == f``."""
        out: dict[str, Any] = json.loads(self._json)
        return out

    def to_json(self) -> str:
        """The recipe as JSON text, readable by the CLI, the Rust core and ``from_recipe``."""
        return self._json

    @property
    def dims(self) -> int:
        """Number of coordinates per point, 1 to 4."""
        return self._native.dims

    @property
    def range(self) -> tuple[float, float]:
        """The output range ``(lo, hi)``: ``(-1.0, 1.0)`` or ``(0.0, 1.0)``."""
        return self._native.range

    @property
    def has_gradient(self) -> bool:
        """Whether :meth:`gradient` is offered (value, perlin, simplex, sines and white kinds;
        no fractal, fbm, billow or turbulence; warp allowed; no compat)."""
        return self._native.has_gradient

    def grid(
        self,
        shape: Shape,
        origin: Coords = None,
        step: Coords = None,
        out: FloatArray | None = None,
        threads: int | None = None,
    ) -> FloatArray:
        """Sample a regular grid.

        ``shape``: numpy order, one entry per dimension: ``(cols,)``, ``(rows, cols)``,
        ``(depth, rows, cols)`` or ``(time, depth, rows, cols)``.
        ``origin`` (default 0) and ``step`` (default 1): a number for every axis, or one per
        axis in the shape's order; sample ``[..., j, i]`` lies at
        ``x = origin[-1] + i * step[-1]``, ``y = origin[-2] + j * step[-2]``, and so on.
        ``out``: an optional C-contiguous float32 array of ``shape`` to fill (and return).
        ``threads``: number of threads (1 to 1024); None picks one for small grids and the
        machine's core count for large ones. The result never depends on it.

        Returns a float32 array of ``shape`` with values in :attr:`range`. Cost: one evaluation
        per sample (octaves x kernel); the lock is released while filling.
        """
        d = self.dims
        shp = _shape(shape, d)
        org = _coords("origin", origin, d, 0.0)
        stp = _coords("step", step, d, 1.0)
        n = _check_size("shape", shp, 4)
        t = _threads(threads, n)
        arr = np.empty(shp, dtype=np.float32) if out is None else _check_out(out, shp)
        self._fill_bands(shp, org, stp, arr, None, t)
        return arr

    def sample(
        self,
        points: npt.ArrayLike,
        out: FloatArray | None = None,
        threads: int | None = None,
    ) -> FloatArray:
        """Values at points.

        ``points``: an ``(N, dims)`` array of coordinates (columns x, y, z, w), or any
        ``(..., dims)`` array (for a 1D field also ``(N,)``); float64, or float32/integers,
        which are converted exactly. Returns float32 of the leading shape (``(N,)``), values in
        :attr:`range`; NaN where a coordinate is not finite.
        """
        d = self.dims
        pts, lead = _points(points, d)
        n = pts.shape[0]
        t = _threads(threads, n)
        res = np.empty((n,), dtype=np.float32)
        if out is not None:
            _check_out(out, lead)
        self._native.fill_points(pts, res, None, t)
        if out is not None:
            out[...] = res.reshape(lead)
            return out
        return res.reshape(lead)

    def gradient(
        self,
        shape: Shape | None = None,
        origin: Coords = None,
        step: Coords = None,
        *,
        points: npt.ArrayLike | None = None,
        threads: int | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Values and analytic gradients, on a grid (``shape``, ``origin``, ``step`` as in
        :meth:`grid`) or at ``points`` (as in :meth:`sample`); give one of them.

        Returns ``(values, grad)``: ``values`` as :meth:`grid` / :meth:`sample` return them,
        ``grad`` with one more trailing axis of length ``dims`` holding d value / d x,
        d value / d y, ... in **coordinate order** (``grad[..., 0]`` is the x derivative, along
        the last array axis). Units: value per input unit. Raises ``ValueError`` for recipes
        without gradients (see :attr:`has_gradient`).
        """
        d = self.dims
        if (shape is None) == (points is None):
            got = "both are None" if shape is None else f"got both (shape {_show(shape)})"
            raise TypeError(f"gradient() needs exactly one of `shape` (a grid) or `points=`; {got}")
        t: int
        if points is not None:
            pts, lead = _points(points, d)
            n = pts.shape[0]
            t = _threads(threads, n)
            vals = np.empty((n,), dtype=np.float32)
            grad = np.empty((n, d), dtype=np.float32)
            self._native.fill_points(pts, vals, grad, t)
            return vals.reshape(lead), grad.reshape((*lead, d))
        shp = _shape(shape, d)
        org = _coords("origin", origin, d, 0.0)
        stp = _coords("step", step, d, 1.0)
        n = _check_size("shape", shp, 4 * (1 + d))
        t = _threads(threads, n)
        vals = np.empty(shp, dtype=np.float32)
        grad = np.empty((*shp, d), dtype=np.float32)
        self._fill_bands(shp, org, stp, vals, grad, t)
        return vals, grad

    def _fill_bands(
        self,
        shp: tuple[int, ...],
        org: tuple[float, ...],
        stp: tuple[float, ...],
        vals: FloatArray,
        grad: FloatArray | None,
        threads: int,
    ) -> None:
        """Fill the grid ``shp`` into ``vals`` (and ``grad``) in bands of the first (outermost)
        axis of about ``_BAND_SAMPLES`` samples each: between two bands the interpreter runs
        its signal handlers, so Ctrl-C stops a long fill within one band's time. Each band is
        a region of the whole grid, so the bits do not depend on the banding."""
        d = len(shp)
        x = shp[::-1]
        if math.prod(shp) == 0:
            self._native.fill_grid(x, org[::-1], stp[::-1], (0,) * d, x, vals, grad, threads)
            return
        per_row = math.prod(shp[1:])
        rows = max(1, _BAND_SAMPLES // max(1, per_row))
        for r0 in range(0, shp[0], rows):
            r1 = min(shp[0], r0 + rows)
            start = (0,) * (d - 1) + (r0,)
            region = (*x[:-1], r1 - r0)
            g = None if grad is None else grad[r0:r1]
            self._native.fill_grid(x, org[::-1], stp[::-1], start, region, vals[r0:r1], g, threads)

    def _fill_region(
        self,
        shape: tuple[int, ...],
        origin: tuple[float, ...],
        step: tuple[float, ...],
        start: tuple[int, ...],
        region: tuple[int, ...],
        threads: int = 1,
    ) -> FloatArray:
        """Fill the block ``region`` at ``start`` of the grid ``shape`` (all numpy order):
        bit-identical to ``grid(shape, origin, step)[start : start + region]``."""
        arr = np.empty(region, dtype=np.float32)
        self._native.fill_grid(
            shape[::-1], origin[::-1], step[::-1], start[::-1], region[::-1], arr, None, threads
        )
        return arr

    def __repr__(self) -> str:
        return f"noisefield.Field.from_recipe({json.dumps(self.recipe, separators=(',', ':'))})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Field):
            return NotImplemented
        return self._json == other._json

    def __hash__(self) -> int:
        return hash(self._json)

    def __reduce__(self) -> tuple[Any, tuple[str]]:
        return (Field.from_recipe, (self._json,))


from ._render import (  # noqa: E402
    DEFAULT_LIGHT,
    GRADIENTS,
    colorize,
    gradient_stops,
    normal_map,
    save,
    shade,
)

__all__ += [
    "DEFAULT_LIGHT",
    "GRADIENTS",
    "colorize",
    "gradient_stops",
    "normal_map",
    "save",
    "shade",
]
