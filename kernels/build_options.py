"""The Warp module options of every kernel module of floewarp (``wp.set_module_options``).

- ``enable_backward``: off. The kernels integrate forward only; without adjoint code a module
  builds in half the time (the suite's cold-cache time is part of its budget).
- ``cpu_compiler_flags``: Warp's own CPU flags (host features, its raised inlining thresholds;
  ``warp.config.cpu_compiler_flags``) and floating-point contraction, ``-ffp-contract=fast``. Warp
  writes every product and sum as its own statement, so without it clang fuses none of them into a
  fused multiply-add. The two-disk step is latency-bound (each Dormand–Prince stage waits on the
  last, through the wave's polynomial ``sin_cos`` and the dense output's Horner sums); fused, a
  multiply-add is one instruction and one rounding instead of two, and the paper's cases run about
  1.4 times faster per step on a CPU (docs/speed.md). NVRTC contracts by default, so the GPU builds
  always have. Results move by rounding only, but contracted code is not bit-identical with the
  unfused code before it, nor between two builds that inline the same function into different
  code (tests/test_kernel_boundary.py says how far they may part).

Read when a kernel module is imported: a change to ``warp.config.cpu_compiler_flags`` after that
does not reach these modules.
"""

import warp as wp

CPU_COMPILER_FLAGS = (wp.config.cpu_compiler_flags or "-march=native") + " -ffp-contract=fast"
MODULE_OPTIONS = {"enable_backward": False, "cpu_compiler_flags": CPU_COMPILER_FLAGS}
