"""The working precision of the two-disk kernel's modules: ``real``, the type of every position,
velocity, force and coefficient, and ``vec4r``, the state (X1, X2, V1, V2) in it.

float64 here, in ``floewarp.kernels``; float32 in ``floewarp.kernels.float32``, which imports the
same source files (``waves``, ``integrators``, ``contact``, ``rafting``, ``sliding``,
``two_disk``) a second time with its own ``precision`` (``SimulateOptions(precision="float32")``).
Time, the wave's frequency, wavenumber and phase, and every time-like field (t_s, t_m, the step,
the windows) are float64 in both builds (``wp.float64`` in the source), so the wave's phase
kx − ωt + φ₀ is formed and reduced in float64 whatever ``real`` is (``waves.sin_cos``). In this
build the casts between the two are no-ops, and the float64 kernel's bits are those of the code
before the precision was a choice.
"""

import warp as wp

real = wp.float64
vec2r = wp.vec2d
vec4r = wp.vec4d
