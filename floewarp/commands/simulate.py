"""``floewarp simulate``: every row of a cases table, written as tables."""

from __future__ import annotations

from ..engine import check_simulation, simulate
from ..input_files import read_table_file
from ..options import SimulateOptions
from ..status import failed
from ..tables import remove_if_empty
from ..validity import outside_domain
from . import say
from .reporting import prepare_out, running_on


def run(args) -> int:
    cases = read_table_file(args.cases, "cases", args.index_col)
    if args.forcing is not None:
        if "forcing" in cases.columns:
            say(f"floewarp simulate: --forcing {args.forcing} replaces the table's forcing column")
        cases = cases.assign(forcing=args.forcing)
    options = SimulateOptions(method=args.method, rtol=args.rtol, atol=args.atol, dt=args.dt,
                              event_capacity=args.event_capacity, precision=args.precision)
    check_simulation(cases, args.device, options)
    out = prepare_out(args.out)
    running_on(args.device)
    say(f"floewarp simulate: {len(cases)} cases from {args.cases} (labels: {cases.attrs['labels']})")
    try:
        result = simulate(cases, args.device, options, progress=None if not args.quiet else False)
    except BaseException:
        remove_if_empty(out)
        raise
    paths = result.to_files(out)
    failures = int(failed(result.summary["status"]).sum())
    outside = int(outside_domain(result.summary["domain"]).sum())
    print(f"{len(result.summary)} cases, {len(result.events)} collisions" + (f", {failures} failed (see status)" if failures else "")
          + (f", {outside} outside their physics (see domain)" if outside else "") + "; wrote:")
    for path in paths:
        print(f"  {path}")
    return 0
