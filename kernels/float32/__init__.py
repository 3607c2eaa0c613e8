"""The two-disk kernel in float32: ``SimulateOptions(precision="float32")``.

Not a copy: this package's search path ends with the parent package's folder, so
``floewarp.kernels.float32.two_disk`` (and the ``waves``, ``integrators``, ``contact``,
``rafting`` and ``sliding`` it imports) are the very source files of ``floewarp.kernels``, imported
a second time. Their ``from .precision import real`` (and its vectors) then finds this folder's
``precision.py`` (real = float32) first, so Warp builds them as separate modules in float32, with
time, frequency, wavenumber and phase still in float64 (``floewarp.kernels.precision``). The
floe chains are not built here: they stay float64.
"""

import os

__path__.append(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
