"""floewarp: wave-driven collisions of floating ice floes, as Warp ensembles on CPUs and GPUs.

The two-disk model of Yiew, Bennetts, Meylan, Thomas & French (2017), *Wave-induced collisions
of thin floating disks*, Phys. Fluids 29, 127102, integrated for many experiments at once.

    import floewarp
    result = floewarp.simulate(floewarp.paper_cases())
    result.summary[["frequency", "a_over_s0", "regime", "f_col", "v_col_mean"]]
"""

from . import experiments
from .attenuation import AttenuationResult, alpha_resolved, attenuate, floe_layout, floe_size_distribution, write_attenuation
from .calibration import CalibrationResult, calibrate, calibrated, calibrated_paper_cases
from .cases import INPUT_COLUMNS, grid, validate_cases
from .chains import CHAIN_COLUMNS, ChainResult, simulate_chains
from .device import available_devices, default_device
from .dispersion import frequency_from_wavenumber, wavenumber_from_frequency
from .engine import LongRunWarning, SimulationResult, check_simulation, simulate
from .input_files import InputFileError, read_table_file
from .measures import regime_of
from .options import SimulateOptions
from .paper import drag_catalogue, extended_cases, paper_cases
from .schema import EVENT_COLUMNS, SUMMARY_OUTPUT_COLUMNS
from .sea import jonswap_components
from .sweep import SweepConfig, SweepError, read_cases, read_cells, run_sweep
from .validation import compare_with_paper, run_validation
from .version import __version__

__all__ = [
    "AttenuationResult",
    "CalibrationResult",
    "CHAIN_COLUMNS",
    "ChainResult",
    "EVENT_COLUMNS",
    "INPUT_COLUMNS",
    "InputFileError",
    "LongRunWarning",
    "SUMMARY_OUTPUT_COLUMNS",
    "SimulateOptions",
    "SimulationResult",
    "SweepConfig",
    "SweepError",
    "alpha_resolved",
    "attenuate",
    "available_devices",
    "calibrate",
    "calibrated",
    "calibrated_paper_cases",
    "check_simulation",
    "compare_with_paper",
    "default_device",
    "drag_catalogue",
    "experiments",
    "extended_cases",
    "floe_layout",
    "floe_size_distribution",
    "frequency_from_wavenumber",
    "grid",
    "jonswap_components",
    "paper_cases",
    "read_cases",
    "read_cells",
    "read_table_file",
    "regime_of",
    "run_sweep",
    "run_validation",
    "simulate_chains",
    "simulate",
    "validate_cases",
    "wavenumber_from_frequency",
    "write_attenuation",
]
