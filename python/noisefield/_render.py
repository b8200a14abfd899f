"""Colour gradients, hillshade and image files: bindings of the core's ``noisefield::color``
and the CLI's encoders (``noisefield_cli::output``), once those exist."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _native

Stops = str | Sequence[tuple[float, tuple[int, int, int]]]


def _missing(what: str) -> NotImplementedError:
    return NotImplementedError(
        f"noisefield.{what} needs the core's colour module and the CLI's encoders, which this "
        "build of noisefield does not include yet"
    )


def colorize(values: npt.ArrayLike, gradient: Stops = "terrain") -> npt.NDArray[np.uint8]:
    """Map a 2D field (rows, cols) of values to an sRGB image (rows, cols, 3) of uint8 through a
    named gradient (``"terrain"``, ...) or a list of ``(position, (r, g, b))`` stops."""
    fn = getattr(_native, "colorize", None)
    if fn is None:
        raise _missing("colorize")
    out: npt.NDArray[np.uint8] = fn(values, gradient)
    return out


def shade(values: npt.ArrayLike, **options: Any) -> npt.NDArray[np.float32]:
    """Hillshade of a height field (rows, cols)."""
    fn = getattr(_native, "shade", None)
    if fn is None:
        raise _missing("shade")
    out: npt.NDArray[np.float32] = fn(values, **options)
    return out


def save(path: str | os.PathLike[str], array: npt.ArrayLike, **options: Any) -> None:
    """Write an array in the CLI's formats, chosen by the extension of ``path``."""
    fn = getattr(_native, "save", None)
    if fn is None:
        raise _missing("save")
    fn(os.fspath(path), array, **options)
