"""Tables users bring from spreadsheets and other tools: cases, chains, floes and run sheets.

CSV (the delimiter, comma, semicolon or tab, is sniffed from the header) or Parquet. Rows are
labelled by a column named ``label`` or ``case`` (``chain`` for chains tables), or by the column
named in ``index_col``; otherwise they are numbered from 0. No other column is ever taken as
the labels, so a first column of inputs (``frequency,amplitude,...``) stays data.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pandas as pd

LABEL_COLUMNS = ("label", "case", "chain")
DELIMITERS = (",", ";", "\t")
#: Separators people use that are not read: a one-column header holding one of them is refused.
OTHER_SEPARATORS = ("|", " ", ":")


class InputFileError(ValueError):
    """A table file that cannot be read as given; the message names the file."""


def _sniff(path: Path, text: str) -> str:
    header = text.splitlines()[0] if text.splitlines() else ""
    try:
        return csv.Sniffer().sniff(text[:65536], delimiters="".join(DELIMITERS)).delimiter
    except csv.Error:
        counts = {d: header.count(d) for d in DELIMITERS}
        best = max(counts, key=counts.get)
        return best if counts[best] else ","


def read_table_file(path, what: str = "cases", index_col: str | None = None,
                    label_columns=LABEL_COLUMNS) -> pd.DataFrame:
    """Read a CSV or Parquet table for ``what`` ('cases', 'chains', ...); InputFileError naming the
    file if it is missing, empty, has a header but no rows, or cannot be parsed.

    Labels: the column ``index_col`` if given (it must exist), else the first of
    ``label_columns`` present, else row numbers 0..n−1; ``attrs["labels"]`` says which.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError(f"{what} file {path} does not exist")
    if path.is_dir():
        raise InputFileError(f"{what} file {path} is a folder, not a table")
    if path.suffix.lower() == ".parquet":
        try:
            frame = pd.read_parquet(path)
        except Exception as error:  # pyarrow raises several kinds
            raise InputFileError(f"cannot read {what} file {path} as Parquet: {error}") from None
        source = "the Parquet index"
        if index_col is not None:
            if index_col not in frame.columns:
                raise InputFileError(f"{what} file {path}: no column {index_col!r} for the labels; columns: {list(frame.columns)}")
            frame = frame.set_index(index_col)
            source = f"column {index_col!r}"
    elif path.suffix.lower() in (".csv", ".tsv", ".txt"):
        try:
            text = path.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as error:
            raise InputFileError(f"cannot read {what} file {path}: {error}") from None
        if not text.strip():
            raise InputFileError(f"{what} file {path} is empty")
        delimiter = _sniff(path, text)
        try:
            frame = pd.read_csv(path, sep=delimiter, encoding="utf-8-sig")
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as error:
            raise InputFileError(f"cannot read {what} file {path}: {error}") from None
        if frame.shape[1] == 1 and any(d in str(frame.columns[0]).strip() for d in DELIMITERS + OTHER_SEPARATORS
                                       if d != delimiter):
            raise InputFileError(f"{what} file {path}: its header {frame.columns[0]!r} reads as one column; "
                                 "separate the columns by commas, semicolons or tabs, the same on every line")
        frame.columns = [str(c).strip() for c in frame.columns]
        unnamed = [c for c in frame.columns if c.startswith("Unnamed:")]
        if index_col is not None:
            if index_col not in frame.columns:
                raise InputFileError(f"{what} file {path}: no column {index_col!r} for the labels; columns: {list(frame.columns)}")
            frame = frame.set_index(index_col)
            source = f"column {index_col!r}"
        else:
            chosen = next((c for c in label_columns if c in frame.columns), None)
            if chosen is None and unnamed == [frame.columns[0]]:
                chosen = frame.columns[0]  # pandas' own index column, written by DataFrame.to_csv()
            if chosen is not None:
                frame = frame.set_index(chosen)
                source = f"column {chosen!r}" if not chosen.startswith("Unnamed:") else "the unnamed first column (an index written by pandas)"
                frame.index.name = None if chosen.startswith("Unnamed:") else frame.index.name
            else:
                source = "row numbers"
        frame.attrs["delimiter"] = delimiter
    else:
        raise InputFileError(f"cannot read {what} file {path}: use a .csv (or .tsv) or .parquet file")
    if len(frame) == 0:
        raise InputFileError(f"{what} file {path} has a header but no rows")
    frame.attrs["labels"] = source
    return frame
