"""``floewarp analyze``: collision tables from tracked runs and wave probes, beside simulations."""

from __future__ import annotations

import dataclasses

from .. import experiments as ex
from ..input_files import read_table_file
from ..schema import RUN_COLUMNS, SUMMARY_OUTPUT_COLUMNS
from ..tables import remove_if_empty, write_table
from . import CommandError, say
from .reporting import prepare_out, running_on


def run(args) -> int:
    options = ex.DetectionOptions(**{field.name: getattr(args, field.name) for field in dataclasses.fields(ex.DetectionOptions)})
    ex.check_analysis_options(args.direction, args.noise)
    sheet = read_table_file(args.runsheet, "run sheet", label_columns=()).reset_index(drop=True)
    ex.check_runsheet(sheet, args.runsheet.parent)
    if args.figure is not None and args.figure not in set(sheet["run"].astype(str)):
        raise CommandError(f"--figure {args.figure!r} is not a run of {args.runsheet}; its runs are {list(sheet['run'].astype(str))}")
    out = prepare_out(args.out)
    if args.simulate:
        running_on(args.device)
    try:
        table = ex.analyze_runs(sheet, args.runsheet.parent, args.direction, simulate_runs=args.simulate,
                                device=args.device, noise=args.noise, figure_run=args.figure, out=out,
                                allow_partial=args.allow_partial, log=say, options=options)
    except BaseException:
        remove_if_empty(out)
        raise
    written = write_table(table, out, "runs", "runs", (RUN_COLUMNS, SUMMARY_OUTPUT_COLUMNS), index=False)
    print(table.to_string(index=False, float_format="%.4g"))
    print("wrote:")
    for path in written + ([out / f"gap_{args.figure}.png"] if args.figure else []):
        print(f"  {path}")
    return 0
