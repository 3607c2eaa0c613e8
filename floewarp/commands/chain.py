"""``floewarp chain``: 1D chains of floes, one row per chain (a demo without a table)."""

from __future__ import annotations

import pandas as pd

from ..chains import CHAIN_EVENT_SCHEMAS, CHAIN_FLOE_SCHEMAS, CHAIN_SUMMARY_SCHEMAS, simulate_chains
from ..input_files import read_table_file
from ..tables import write_table
from . import say
from .reporting import prepare_out, running_on

DEMO_CHAINS = dict(floe_count=[32, 32, 32], frequency=[0.75, 1.0, 1.3], amplitude=0.02, concentration=0.9,
                   restitution=0.8)


def run(args) -> int:
    if args.chains is None:
        chains = pd.DataFrame(DEMO_CHAINS, index=["f0.75", "f1.0", "f1.3"])
        say("floewarp chain: no chains table given: a demo of three lab-scale periodic chains of 32 disks")
    else:
        chains = read_table_file(args.chains, "chains", args.index_col)
    floes = None
    if args.floes is not None:
        floes = read_table_file(args.floes, "floes", label_columns=()).reset_index(drop=True)
    out = prepare_out(args.out)
    running_on(args.device)
    result = simulate_chains(chains, floes, args.device, dt=args.dt, contact_rounds=args.contact_rounds,
                             event_capacity=args.event_capacity, keep_floes=True, progress=not args.quiet)
    written = write_table(result.summary, out, "chains", "chains", CHAIN_SUMMARY_SCHEMAS)
    written += write_table(result.floes, out, "floes", "chain_floes", CHAIN_FLOE_SCHEMAS, index=False)
    if len(result.events):
        written += write_table(result.events, out, "events", "chain_events", CHAIN_EVENT_SCHEMAS, index=False)
    # Impacts (contacts faster than impact_speed, a pair's impacts within merge_radius counted once)
    # are what a sensor on a floe counts; collisions include the chatter of floes in contact.
    print(result.summary[["floe_count", "collisions", "impacts", "impacts_per_floe_per_period", "contact_time_fraction",
                          "v_col_mean", "dissipation_rate", "attenuation_rate", "status"]].to_string(float_format="%.4g"))
    print(f"{result.timings['floe_steps'] / result.timings['kernel']:.3g} floe-steps/s; wrote:")
    for path in written:
        print(f"  {path}")
    return 0
