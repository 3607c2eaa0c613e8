"""Warp kernels of floewarp (installed as ``floewarp.kernels``).

One file per physical process, pointwise physics in ``@wp.func`` and thin kernels:

- ``waves``: the incident wave (Eqs. 6–7: transient envelope, surface slope and particle
  velocity) and the float64 sine/cosine with one argument reduction per step;
- ``sliding``: the slope-sliding equation of motion of one floe (Eqs. 5, 14–15: slope force,
  drag, mooring, drift and scattering forces);
- ``contact``: pitch-corrected edges (Eqs. 9–10) and the restitution impulse (Eqs. 11–12, and
  its unequal-mass form for chains);
- ``rafting``: floes without edge barriers: a floe's pose (heave, tilt), the corners of its
  cross-section, the kind of a contact (collision or rafting, the authors' edge test), Coulomb
  friction of a rafted pair (Karnopp's stick band) and the water over an edge (overwash);
- ``integrators``: Dormand–Prince 5(4) with its dense output and RK4, generated for any
  right-hand side, with the error norm and step control of ode45;
- ``two_disk``: the ensemble kernel that integrates one whole two-disk experiment per thread
  (``integrate_two_disk``; its build ``integrate_two_disk_barriers`` for cases with edge barriers
  and no overwash damping under any forcing; and its lean build ``integrate_two_disk_lean`` for
  those under the slope forcing), with its case and output structs and their packing; the working
  precision ``real`` comes from ``precision`` (``floewarp.kernels.float32`` builds the same files in
  float32);
- ``chain``: the chains' kernels: per-floe RK4 (regular and spectral seas), the contact passes
  (``detect_contacts``, ``resolve_pairs``), the exact cluster solve (``find_clusters``,
  ``solve_clusters``), the overwash clock and the clock (``tick``); their functions by process in
  ``chain_state`` (parameters and state), ``chain_sea``, ``chain_pair`` (a floe among its
  neighbours under the pair forcing), ``chain_flight``, ``chain_contacts``,
  ``chain_rafting``, ``chain_clusters`` and ``chain_statistics``.

Every module that defines kernels sets ``build_options.MODULE_OPTIONS`` (no adjoint code; Warp's CPU
flags with contracted multiply-adds). These modules import only Warp and each other
(docs/architecture.md). The host code that packs
their arrays and launches them is ``floewarp.engine`` and ``floewarp.chains``.
"""
