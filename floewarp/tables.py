"""The one writer of tables: Parquet (with units and descriptions in its schema) and CSV.

Every table floewarp writes (simulation summaries, events and trajectories, chain tables,
sweep parts and cells, validation and measurement tables) goes through ``write_table``. Files
are written to a temporary name and renamed, so a reader never sees half a file, and a killed
run leaves either the old file or the new one.

The Parquet schema carries, per field, ``unit`` and ``description`` (bytes, UTF-8), and for the
table ``floewarp_table`` (its kind) and ``floewarp_version``::

    import pyarrow.parquet as pq
    field = pq.read_schema("summary.parquet").field("f_col")
    field.metadata[b"unit"], field.metadata[b"description"]
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .schema import describe
from .version import __version__

FORMATS = ("parquet", "csv")


class TableWriteError(OSError):
    """A table that could not be written; the message names the file."""


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(temporary, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as error:
        temporary.unlink(missing_ok=True)
        raise TableWriteError(f"cannot write {path}: {error.strerror or error}") from error
    return path


def parquet_bytes(table: pd.DataFrame, kind: str, schemas=(), index: bool = True, settings: dict | None = None) -> bytes:
    """``table`` as Parquet bytes, each field's unit and description (from ``schemas``, see
    ``floewarp.schema.describe``) in its metadata, the table's ``kind`` in the schema's, and the
    run's ``settings`` (JSON under ``floewarp_settings``) where given."""
    arrow = pa.Table.from_pandas(table, preserve_index=index)
    fields = []
    for field in arrow.schema:
        unit, description = describe(field.name, *schemas)
        metadata = dict(field.metadata or {})
        metadata.update({b"unit": unit.encode(), b"description": description.encode()})
        fields.append(field.with_metadata(metadata))
    metadata = dict(arrow.schema.metadata or {})
    metadata.update({b"floewarp_table": kind.encode(), b"floewarp_version": __version__.encode()})
    if settings is not None:
        metadata[b"floewarp_settings"] = json.dumps(settings, sort_keys=True, default=str).encode()
    arrow = arrow.cast(pa.schema(fields, metadata=metadata))
    buffer = io.BytesIO()
    pq.write_table(arrow, buffer)
    return buffer.getvalue()


def write_table(table: pd.DataFrame, directory, name: str, kind: str, schemas=(), formats=FORMATS,
                index: bool = True, settings: dict | None = None) -> list[Path]:
    """Write ``table`` as ``directory/name.parquet`` and/or ``.csv``; returns the paths written.

    kind: what the table is ("summary", "events", "chains", "cells", ...), stored in the Parquet
    metadata; schemas: column descriptions, first match wins (``floewarp.schema``); settings: the
    options of the run that made it, stored in the Parquet metadata as JSON (``floewarp_settings``).
    """
    directory = Path(directory)
    unknown = [fmt for fmt in formats if fmt not in FORMATS]
    if unknown:
        raise ValueError(f"unknown format(s) {unknown}; use {list(FORMATS)}")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise TableWriteError(f"cannot create the output folder {directory}: {error.strerror or error}") from error
    written = []
    for fmt in formats:
        path = directory / f"{name}.{fmt}"
        if fmt == "parquet":
            data = parquet_bytes(table, kind, schemas, index, settings)
        else:
            data = table.to_csv(index=index).encode()
        written.append(atomic_write_bytes(path, data))
    return written


def check_writable(directory) -> Path:
    """Create ``directory`` if needed and prove a file can be written there, before any work;
    TableWriteError names the folder otherwise. Returns the folder as a Path."""
    directory = Path(directory)
    created = not directory.exists()
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = directory / f".floewarp-write-probe-{os.getpid()}"
        probe.write_bytes(b"floewarp")
        probe.unlink()
    except OSError as error:
        raise TableWriteError(f"output folder {directory} is not writable: {error.strerror or error}") from error
    if created:
        # Remember that the folder is ours to remove if the run fails before writing anything.
        check_writable.created.add(directory.resolve())
    return directory


check_writable.created = set()


def remove_if_empty(directory) -> None:
    """Remove ``directory`` if this process created it (``check_writable``) and it is still empty:
    a failed run leaves no empty output folder behind."""
    directory = Path(directory).resolve()
    if directory in check_writable.created:
        try:
            directory.rmdir()
        except OSError:
            pass
        check_writable.created.discard(directory)
