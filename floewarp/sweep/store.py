"""The sweep's output folder: manifest, per-chunk Parquet parts, the cell table and its NetCDF.

    manifest.json                 configuration, its hash, and the finished chunks
    cases/part-NNNNNN.parquet     one row per case: every input, cell, replicate, summary
    cells.parquet, cells.csv      per-cell statistics (regime probabilities, f_col, V_col, ...)
    cells.nc                      the same on the sweep's grid: an xarray/NetCDF dataset with
                                  CF-style units and long_name on every variable and axis

Every file is written atomically (``floewarp.tables``), so a killed sweep loses nothing that
the manifest says is done.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from ..cases import INPUT_COLUMNS
from ..schema import CASE_COLUMNS, CELL_COLUMNS, DERIVED_COLUMNS, SUMMARY_OUTPUT_COLUMNS, describe
from ..tables import TableWriteError, atomic_write_bytes, check_writable, parquet_bytes, write_table
from ..version import __version__
from .config import DIMENSIONLESS_AXES, SweepConfig, SweepError

MANIFEST_VERSION = 3
"""Layout of a sweep's parts: 3 added the rafting and overwash columns; a folder of another
version is not resumed (its parts would lack columns)."""
CASE_SCHEMAS = (CASE_COLUMNS, SUMMARY_OUTPUT_COLUMNS, DERIVED_COLUMNS, INPUT_COLUMNS)
CELL_SCHEMAS = (CELL_COLUMNS, SUMMARY_OUTPUT_COLUMNS, DERIVED_COLUMNS, INPUT_COLUMNS)


def _write(path: Path, data: bytes):
    try:
        atomic_write_bytes(path, data)
    except TableWriteError as error:
        raise SweepError(str(error)) from None


def prepare_output(config: SweepConfig, resume: bool) -> tuple[Path, dict]:
    """Create or reopen the output folder; fail at once if it is unwritable, too full, or
    belongs to another configuration. Returns (folder, manifest)."""
    out = Path(config.out)
    try:
        check_writable(out / "cases")
    except TableWriteError as error:
        raise SweepError(str(error)) from None
    needed = 600 * config.case_count + 10_000_000  # ~600 B per case in Parquet, plus figures
    free = shutil.disk_usage(out).free
    if free < needed:
        raise SweepError(f"not enough free disk space in {out}: {free / 1e6:.0f} MB free, "
                         f"about {needed / 1e6:.0f} MB needed for {config.case_count} cases")
    path = out / "manifest.json"
    manifest = {"version": MANIFEST_VERSION, "digest": config.digest(), "config": config.science(),
                "chunk_count": config.chunk_count, "case_count": config.case_count, "chunks": {}}
    if path.exists():
        old = json.loads(path.read_text())
        if old.get("version") != MANIFEST_VERSION:
            raise SweepError(f"cannot {'resume' if resume else 'write'} into {out}: its parts were written by a floewarp "
                             f"with sweep layout {old.get('version')} (this one writes {MANIFEST_VERSION}: rafting and "
                             "overwash columns); use another --out")
        # The same configuration continues (nothing is recomputed that is already written);
        # another configuration never writes into this folder.
        if old.get("digest") != manifest["digest"]:
            changed = sorted(k for k in set(old.get("config", {})) | set(manifest["config"])
                             if old.get("config", {}).get(k) != manifest["config"].get(k))
            raise SweepError(f"cannot {'resume' if resume else 'write'} into {out}: its sweep was made with a different "
                             f"configuration (changed: {', '.join(changed)}); use another --out or the old settings")
        manifest["chunks"] = {k: v for k, v in old["chunks"].items() if (out / "cases" / v["file"]).exists()}
    _write(path, json.dumps(manifest, indent=1).encode())
    return out, manifest


def record_chunk(out: Path, manifest: dict, chunk: int, table: pd.DataFrame):
    """Write one chunk's part, then record it in the manifest (so a recorded chunk is on disk)."""
    name = f"part-{chunk:06d}.parquet"
    _write(out / "cases" / name, parquet_bytes(table, "sweep_cases", CASE_SCHEMAS))
    manifest["chunks"][str(chunk)] = {"file": name, "rows": len(table)}
    _write(out / "manifest.json", json.dumps(manifest, indent=1).encode())


def read_manifest(out) -> dict:
    path = Path(out) / "manifest.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise SweepError(f"{out} holds no sweep: {path} does not exist") from None
    except (OSError, json.JSONDecodeError) as error:
        raise SweepError(f"cannot read {path}: {error}") from None


def read_cases(out) -> pd.DataFrame:
    """All per-case rows of a finished (or partial) sweep, in case order: every input of each
    case, its cell and replicate, and its summary statistics."""
    out = Path(out)
    manifest = read_manifest(out)
    parts = [pd.read_parquet(out / "cases" / manifest["chunks"][key]["file"])
             for key in sorted(manifest["chunks"], key=int)]
    return pd.concat(parts).sort_index() if parts else pd.DataFrame()


def write_cells(out: Path, cells: pd.DataFrame, config: SweepConfig) -> list[Path]:
    """cells.parquet and cells.csv (units in the Parquet schema), and cells.nc on the sweep's grid."""
    try:
        paths = write_table(cells, out, "cells", "sweep_cells", CELL_SCHEMAS)
        dataset = cells_dataset(cells, config)
        netcdf = out / "cells.nc"
        temporary = out / ".cells.nc.tmp"
        dataset.to_netcdf(temporary, engine="h5netcdf")
        temporary.replace(netcdf)
    except (TableWriteError, OSError) as error:
        raise SweepError(f"cannot write the cell tables in {out}: {error}") from None
    return paths + [netcdf]


def _cf_unit(unit: str) -> str:
    """CF's spelling of a unit: '1' for dimensionless, ^ dropped (m^2 -> m2)."""
    return "1" if unit in ("-", "") else unit.replace("^", "")


def cells_dataset(cells: pd.DataFrame, config: SweepConfig):
    """The cell table as an ``xarray.Dataset`` on the sweep's grid: one dimension per axis (its
    values as the coordinate), one variable per numeric column of the table, each with CF-style
    ``units`` and ``long_name`` attributes; the configuration in the global attributes."""
    axes = config.axis_values()
    shape = tuple(len(v) for v in axes.values()) or (1,)
    dims = tuple(axes) or ("cell",)
    coordinates = {}
    for name, values in (axes.items() if axes else [("cell", np.arange(1))]):
        unit, meaning = DIMENSIONLESS_AXES[name][:2] if name in DIMENSIONLESS_AXES else describe(name, INPUT_COLUMNS)
        coordinates[name] = (name, values, {"units": _cf_unit(unit), "long_name": meaning or name})
    ordered = cells.reindex(np.arange(int(np.prod(shape))))
    variables = {}
    for column in ordered.columns:
        if column in axes or not pd.api.types.is_numeric_dtype(ordered[column]):
            continue
        unit, meaning = describe(column, *CELL_SCHEMAS)
        variables[column] = (dims, ordered[column].to_numpy(dtype=np.float64).reshape(shape),
                             {"units": _cf_unit(unit), "long_name": meaning or column})
    dataset = xr.Dataset(variables, coords=coordinates)
    dataset.attrs.update({
        "title": "floewarp sweep: per-cell collision statistics of the two-disk model (Yiew et al. 2017)",
        "Conventions": "CF-1.8", "source": f"floewarp {__version__}", "sweep_digest": config.digest(),
        "replicates": config.replicates, "seed": config.seed,
        "sweep_configuration": json.dumps(config.science(), sort_keys=True),
    })
    return dataset


def read_cells(out):
    """The per-cell statistics of a finished sweep in ``out`` as an ``xarray.Dataset`` on its grid
    (from cells.nc, or built from cells.parquet and the manifest), with units and long names."""
    out = Path(out)
    netcdf = out / "cells.nc"
    if netcdf.exists():
        with xr.open_dataset(netcdf, engine="h5netcdf") as dataset:
            return dataset.load()
    manifest = read_manifest(out)
    if not (out / "cells.parquet").exists():
        raise SweepError(f"{out}: the sweep has no cell table yet ({len(manifest['chunks'])} of "
                         f"{manifest['chunk_count']} chunks done); finish it with --resume")
    return cells_dataset(pd.read_parquet(out / "cells.parquet"), SweepConfig(**manifest["config"]))
