"""Warp kernels of floewarp (installed as ``floewarp.kernels``).

One file per physical process: ``waves`` (incident wave, Eqs. 6–7), ``sliding`` (slope-sliding
equation of motion, Eqs. 5, 14–15), ``contact`` (edges and collisions, Eqs. 9–12),
``integrators`` (Dormand–Prince 5(4) and RK4 with dense output) and ``two_disk`` (the
ensemble kernel that integrates one experiment per thread).
"""
