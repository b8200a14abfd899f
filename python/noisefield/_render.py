"""Colour gradients, hillshade and normal maps (bindings of the core's pure ``noisefield::color``,
the same functions the CLI renders with, so the pixels are the CLI's), and ``save``."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Final, TypeAlias

import numpy as np
import numpy.typing as npt

from . import _native, _show

if TYPE_CHECKING:
    from . import Field

#: A colour: ``(r, g, b)`` with 0..255 integers, or ``"#rrggbb"`` / ``"#rgb"``.
Color: TypeAlias = tuple[int, int, int] | str
#: A gradient: a preset name (see :data:`GRADIENTS`), a stop string
#: ``"0:#001040,0.5:#2080ff,1:#ffffff"``, or a list of ``(position, colour)`` stops with
#: positions non-decreasing from 0 to 1.
GradientSpec: TypeAlias = str | Sequence[tuple[float, Color]]

#: The built-in gradients.
GRADIENTS: Final[tuple[str, ...]] = tuple(_native.PRESETS)
#: The default light of :func:`shade`: from the upper left, 45 degrees up (x right, y down, z up).
DEFAULT_LIGHT: Final[tuple[float, float, float]] = tuple(_native.DEFAULT_LIGHT)  # type: ignore[assignment]


def _number(name: str, v: object, allowed: str = "a finite number") -> float:
    """`v` as a float, refused by name and value where it is not a finite number."""
    if isinstance(v, (bool, np.bool_)):
        raise TypeError(f"argument `{name}` is {_show(v)}; allowed {allowed}")
    try:
        x = float(v)  # type: ignore[arg-type]
    except OverflowError:
        x = math.inf
    except (TypeError, ValueError):
        raise TypeError(f"argument `{name}` is {_show(v)}; allowed {allowed}") from None
    if not math.isfinite(x):
        raise ValueError(f"argument `{name}` is {_show(v)}; allowed {allowed}")
    return x


def _rgb(i: int, c: object) -> tuple[int, int, int]:
    if isinstance(c, str):
        h = c.strip().lstrip("#")
        if len(h) == 3:
            h = "".join(ch * 2 for ch in h)
        try:
            if len(h) != 6:
                raise ValueError
            v = int(h, 16)
        except ValueError:
            raise ValueError(
                f"argument `gradient` stop {i}: colour {c!r} is not #RRGGBB or #RGB"
            ) from None
        return (v >> 16) & 255, (v >> 8) & 255, v & 255
    if isinstance(c, (Sequence, np.ndarray)) and len(c) == 3:
        out = []
        for x in c:
            if isinstance(x, bool) or not isinstance(x, (int, np.integer)) or not 0 <= x <= 255:
                raise ValueError(
                    f"argument `gradient` stop {i}: colour {c!r}; allowed three integers 0 to 255"
                )
            out.append(int(x))
        return out[0], out[1], out[2]
    raise TypeError(f"argument `gradient` stop {i}: colour {c!r}; allowed (r, g, b) or '#rrggbb'")


def _stops(gradient: object) -> tuple[str | None, list[tuple[float, tuple[int, int, int]]] | None]:
    if isinstance(gradient, str):
        return gradient, None
    if isinstance(gradient, Sequence):
        stops = []
        for i, s in enumerate(gradient):
            if not (isinstance(s, Sequence) and not isinstance(s, str) and len(s) == 2):
                raise TypeError(
                    f"argument `gradient` stop {i} is {s!r}; allowed (position, colour) pairs"
                )
            pos, col = s
            if isinstance(pos, bool) or not isinstance(pos, (int, float, np.integer, np.floating)):
                raise TypeError(f"argument `gradient` stop {i}: position {pos!r} is not a number")
            try:
                p = float(pos)
            except OverflowError:
                p = math.inf
            if not math.isfinite(p):
                raise ValueError(
                    f"argument `gradient` stop {i}: position {_show(pos)}; allowed 0 to 1"
                )
            stops.append((p, _rgb(i, col)))
        return None, stops
    raise TypeError(
        f"argument `gradient` is {_show(gradient)}; allowed a preset name "
        f"({', '.join(GRADIENTS)}), a stop string like '0:#001040,1:#ffffff', or a list of "
        "(position, colour) pairs"
    )


def _float32(name: str, a: npt.ArrayLike) -> npt.NDArray[np.float32]:
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"argument `{name}` has dtype {arr.dtype}; allowed real numbers (float32)")
    return np.ascontiguousarray(arr, dtype=np.float32)


def _range(range: object) -> tuple[float, float]:
    from . import Field

    if isinstance(range, Field):
        return range.range
    if isinstance(range, (Sequence, np.ndarray)) and not isinstance(range, str) and len(range) == 2:
        allowed = "finite (lo, hi) with lo < hi"
        lo, hi = (_number(f"range[{i}]", x, allowed) for i, x in enumerate(range))
        if not lo < hi:
            raise ValueError(f"argument `range` is {_show(range)}; allowed {allowed}")
        return lo, hi
    raise TypeError(f"argument `range` is {_show(range)}; allowed (lo, hi) or a Field (its range)")


def colorize(
    values: npt.ArrayLike,
    gradient: GradientSpec = "terrain",
    range: tuple[float, float] | Field = (-1.0, 1.0),
) -> npt.NDArray[np.uint8]:
    """Map field values to sRGB colours through a gradient.

    ``values``: any array (normally ``(rows, cols)`` from :meth:`Field.grid`), converted to
    float32. ``range``: the values mapped to the gradient's ends, default ``(-1, 1)`` (the signed
    range); pass the field itself (or ``field.range``) for ``range="unit"`` fields. Values
    outside are clamped, NaN takes the first stop. Returns uint8 of shape
    ``values.shape + (3,)``, the same pixels as the CLI's 8-bit PNG for that gradient.
    """
    lo, hi = _range(range)
    v = _float32("values", values)
    spec, stops = _stops(gradient)
    out: npt.NDArray[np.uint8] = _native.colorize(v, lo, hi, spec, stops)
    return out


def gradient_stops(gradient: str) -> list[tuple[float, tuple[int, int, int]]]:
    """The stops of a preset or stop string: ``[(position, (r, g, b)), ...]``."""
    return [(p, (c[0], c[1], c[2])) for p, c in _native.gradient_stops(gradient)]


def _grad(grad: npt.ArrayLike) -> npt.NDArray[np.float32]:
    g = _float32("grad", grad)
    if g.ndim < 2 or not 1 <= g.shape[-1] <= 4:
        raise ValueError(
            f"argument `grad` has shape {g.shape}; allowed (..., dims) as Field.gradient returns "
            "it, e.g. (rows, cols, 2)"
        )
    return g


def shade(
    grad: npt.ArrayLike,
    rgb: npt.ArrayLike | None = None,
    *,
    z_scale: float = 1.0,
    light: Sequence[float] | None = None,
    ambient: float = 0.35,
) -> Any:
    """Hillshade a height field from its analytic gradient.

    ``grad``: ``(rows, cols, dims)`` from :meth:`Field.gradient` (x derivative first; image axes,
    x right, y down). The height is ``z_scale * value`` (``z_scale`` in input units per unit of
    value: larger is steeper). ``light``: a direction (normalised here), default
    :data:`DEFAULT_LIGHT`.

    Without ``rgb``: the Lambert term ``max(0, n . light)``, float32 ``(rows, cols)`` in [0, 1].
    With ``rgb`` (uint8 ``(rows, cols, 3)``, e.g. from :func:`colorize`): the colours lit by
    ``ambient + (1 - ambient) * shade``, uint8 ``(rows, cols, 3)``.
    """
    g = _grad(grad)
    if light is None:
        lt = DEFAULT_LIGHT
    else:
        try:
            lv = [float(x) for x in light]
        except OverflowError:
            lv = [math.inf]
        except (TypeError, ValueError):
            raise TypeError(
                f"argument `light` is {_show(light)}; allowed a non-zero 3-vector of numbers, "
                "e.g. (-1, -1, 1.4)"
            ) from None
        n = math.sqrt(sum(x * x for x in lv))
        if len(lv) != 3 or not (math.isfinite(n) and n > 0):
            raise ValueError(f"argument `light` is {_show(light)}; allowed a non-zero 3-vector")
        lt = (lv[0] / n, lv[1] / n, lv[2] / n)
    z = _number("z_scale", z_scale)
    s: npt.NDArray[np.float32] = _native.hillshade(g, z, lt)
    if rgb is None:
        return s
    c = np.asarray(rgb)
    if c.dtype != np.uint8:
        raise TypeError(f"argument `rgb` has dtype {c.dtype}; allowed uint8 (from colorize)")
    if c.shape != (*s.shape, 3):
        raise ValueError(f"argument `rgb` has shape {c.shape}; this gradient needs {(*s.shape, 3)}")
    a = _number("ambient", ambient, "0 to 1")
    if not 0.0 <= a <= 1.0:
        raise ValueError(f"argument `ambient` is {_show(ambient)}; allowed 0 to 1")
    out: npt.NDArray[np.uint8] = _native.shade_rgb(np.ascontiguousarray(c), s, a)
    return out


def normal_map(grad: npt.ArrayLike, z_scale: float = 1.0) -> npt.NDArray[np.uint8]:
    """A tangent-space normal map (OpenGL convention: red +x, green +y up, blue +z), uint8
    ``(rows, cols, 3)``, from ``grad`` as in :func:`shade`."""
    out: npt.NDArray[np.uint8] = _native.normal_map(_grad(grad), _number("z_scale", z_scale))
    return out


def save(
    path: str | os.PathLike[str],
    array: npt.ArrayLike,
    *,
    format: str | None = None,
    bits: int = 8,
    range: tuple[float, float] | Field | str = "auto",
    gradient: GradientSpec | None = None,
    flip_y: bool = False,
) -> None:
    """Write an array with the CLI's encoders (the same bytes as ``noisefield render``).

    The format comes from ``format`` or the extension of ``path``: ``.npy`` (float32, bit for
    bit), ``.exr`` / ``.tif`` (float32 images), ``.png`` (8-bit RGB through ``gradient``, grey by
    default, or ``bits=16`` grey), ``.r16`` / ``.raw`` (16-bit heightmaps). ``array``: float
    values ``(rows, cols)`` (``.npy`` takes any shape), or a uint8 ``(rows, cols, 3)`` image (from
    :func:`colorize` / :func:`shade`), written as PNG. ``range``: the values mapped to black and
    white for PNG and RAW16: ``"auto"`` (the data's min and max), ``(lo, hi)``, or a Field (its
    guaranteed range, so neighbouring tiles line up). ``flip_y``: rows bottom to top.
    """
    p = os.fspath(path)
    a = np.asarray(array)
    if a.dtype == np.uint8:
        if a.ndim != 3 or a.shape[-1] != 3:
            raise ValueError(
                f"argument `array` is uint8 of shape {a.shape}; an RGB image is (rows, cols, 3)"
            )
        fmt = (format or os.path.splitext(p)[1].lstrip(".")).lower()
        if fmt != "png":
            raise ValueError(f"argument `path`: an RGB image is written as .png, not {fmt!r}")
        _native.save_rgb(p, np.ascontiguousarray(a))
        return
    v = _float32("array", a)
    if isinstance(range, str):
        if range != "auto":
            raise ValueError(f"argument `range` is {range!r}; allowed 'auto', (lo, hi) or a Field")
        rng = None
    else:
        rng = _range(range)
    spec, stops = (None, None) if gradient is None else _stops(gradient)
    try:
        b = int(bits)
    except (TypeError, ValueError, OverflowError):
        b = 0
    if b not in (8, 16) or isinstance(bits, bool):
        raise ValueError(f"argument `bits` is {_show(bits)}; allowed 8 or 16")
    _native.save(p, v, format, b, rng, bool(flip_y), spec, stops)
