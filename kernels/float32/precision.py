"""float32 working precision for ``floewarp.kernels.float32`` (see ``floewarp.kernels.precision``)."""

import warp as wp

real = wp.float32
vec2r = wp.vec2f
vec4r = wp.vec4f
