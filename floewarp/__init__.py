"""floewarp: wave-driven collisions of floating ice floes, as Warp ensembles on CPUs and GPUs.

The two-disk model of Yiew, Bennetts, Meylan, Thomas & French (2017), *Wave-induced collisions
of thin floating disks*, Phys. Fluids 29, 127102, integrated for many experiments at once.

    import floewarp
    result = floewarp.simulate(floewarp.paper_cases())
    result.summary[["frequency", "a_over_s0", "regime", "f_col", "v_col_mean"]]

Every public name is exported here, once, from the module that defines it (``PUBLIC``). The
modules are imported when one of their names is first used (PEP 562, as Scientific Python's
SPEC 1 lays out), so ``import floewarp`` costs nothing that a script does not use: the engine
does not load matplotlib, and a sweep does not load the calibration's scipy. Inside the package
every import is at module level; docs/architecture.md draws the layers.
"""

import importlib
import importlib.util

from .version import __version__

#: The public names, by the module that defines each.
PUBLIC = {
    "attenuation": ("AttenuationResult", "alpha_resolved", "attenuate", "floe_layout", "floe_size_distribution",
                    "write_attenuation"),
    "calibration": ("CalibrationResult", "calibrate", "calibrated", "calibrated_paper_cases", "preferred_forcing"),
    "cases": ("INPUT_COLUMNS", "grid", "validate_cases"),
    "chains": ("CHAIN_COLUMNS", "ChainResult", "simulate_chains", "validate_chains"),
    "device": ("available_devices", "default_device"),
    "dispersion": ("frequency_from_wavenumber", "wavenumber_from_frequency"),
    "engine": ("LongRunWarning", "SimulationResult", "check_simulation", "simulate"),
    "hydrodynamics": ("HydrodynamicTable", "TableRangeError", "disk_hydrodynamics", "shipped_table"),
    "input_files": ("InputFileError", "read_table_file"),
    "measures": ("regime_of",),
    "options": ("SimulateOptions",),
    "pair_hydrodynamics": ("PairTable", "pair_hydrodynamics", "shipped_pair_table"),
    "paper": ("drag_catalogue", "extended_cases", "paper_cases"),
    "schema": ("EVENT_COLUMNS", "SUMMARY_OUTPUT_COLUMNS"),
    "sea": ("jonswap_components",),
    "sweep": ("SweepConfig", "SweepError", "read_cases", "read_cells", "run_sweep"),
    "validation": ("compare_with_paper", "run_validation"),
}
#: Submodules that are public as a whole.
PUBLIC_MODULES = ("experiments",)
_HOME = {name: module for module, names in PUBLIC.items() for name in names}

__all__ = sorted([*_HOME, *PUBLIC_MODULES, "__version__"])


def __getattr__(name: str):
    if name in _HOME:
        value = getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    elif not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}"):
        # A submodule by its name (floewarp.calibration, floewarp.sweep ...), as after importing it.
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'floewarp' has no attribute {name!r}")
    globals()[name] = value  # the next access is a plain lookup
    return value


def __dir__():
    return __all__
