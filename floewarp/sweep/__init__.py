"""Sweeps: amplitude–wavelength (or any) grids with seeded Monte-Carlo replicates, chunked,
resumable, on every core, on a GPU, or on Dask workers.

Configuration and checks (``config``), the output folder (``store``), the statistics
(``statistics``) and the runner (``runner``) are separate modules; their public names are here.
"""

from .config import (DEFAULT_AXES, DEFAULT_UNCERTAIN, SweepConfig, SweepError, SweepInterrupted, cell_cases,
                     expand_devices, load_toml, validate_sweep)
from .runner import PART_COLUMNS, finish_sweep, run_chunk, run_sweep, solitary_surge_predictor
from .statistics import QUANTILES, cell_statistics
from .store import cells_dataset, read_cases, read_cells

__all__ = ["DEFAULT_AXES", "DEFAULT_UNCERTAIN", "PART_COLUMNS", "QUANTILES", "SweepConfig", "SweepError",
           "SweepInterrupted", "cell_cases", "cell_statistics", "cells_dataset", "expand_devices", "finish_sweep",
           "load_toml", "read_cases", "read_cells", "run_chunk", "run_sweep", "solitary_surge_predictor", "validate_sweep"]
