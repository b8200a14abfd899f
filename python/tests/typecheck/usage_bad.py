"""Must FAIL `mypy --strict` (python/test.sh checks that each marked line is reported)."""

from __future__ import annotations

import noisefield

noisefield.Field(octave=3)  # E: unknown recipe key
noisefield.Field(interp="smooth")  # E: not one of the interpolations
noisefield.Field().grid((4, 4), threads="2")  # E: threads is an int
x: str = noisefield.Field().grid((4, 4))  # E: returns an array
