"""Two commits' two-disk kernels timed side by side (issue 29 §5: "paper cases no slower than
before rafting, commit a931234, timed side by side, alternating, best of several").

Each commit is built into its own folder (``pip install --no-deps --target``, from a git worktree
for a past commit, from this checkout for ``HEAD``), and each round runs one subprocess per
commit, in alternating order, that warms Warp's kernel cache on a small run and then times the
same tiled paper cases (``benchmark_cases.tiled_paper_cases``: the 22 conditions, random phases,
60 s each, the default tolerances) ``--repeats`` times. A commit's figure is its best kernel time
over every round. The subprocesses run one after the other, so the two never share the cores,
and the alternation spreads the machine's drift over both. The commits' tables are compared too:
collision counts and accepted steps per case must agree where the physics of the paper's cases
did not change.

    python studies/commit_timing.py                         # a931234 against HEAD, 2000 cases, 5 rounds
    python studies/commit_timing.py --quick                 # 440 cases, 2 rounds
    python studies/commit_timing.py --base a931234 --other a160e1c b3eed9f HEAD --cases 4000 --rounds 7 --threads 1
    python studies/commit_timing.py --base ca5ec58 --forcing pair --cases 1000   # the pair forcing's cases
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: Run inside each commit's build: prints one JSON line per timed run.
WORKER = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    import floewarp
    from floewarp.options import SimulateOptions
    count, repeats, threads, forcing = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    base = floewarp.paper_cases().reset_index(drop=True)
    cases = base.iloc[np.arange(count) % len(base)].reset_index(drop=True)
    cases["phase"] = np.random.default_rng(0).uniform(0, 2 * np.pi, count)
    if forcing != "slope":  # a column the commits before the potential forcing do not know
        cases["forcing"] = forcing
    options = SimulateOptions()
    run = lambda table: floewarp.simulate(table, rtol=options.rtol, atol=options.atol,
                                          max_step_periods=options.max_step_periods, event_capacity=32,
                                          threads=threads, progress=False)
    run(cases.iloc[:44])  # compiles or loads the kernels: not timed
    for _ in range(repeats):
        started = time.perf_counter()
        result = run(cases)
        elapsed = time.perf_counter() - started
        summary = result.summary
        print(json.dumps(dict(seconds=elapsed, kernel=result.timings["kernel"],
                              collisions=summary["n_collisions"].astype(int).tolist(),
                              steps=summary["steps_accepted"].astype(int).tolist(),
                              version=floewarp.__version__)), flush=True)
""")


def build(commit: str, folder: Path) -> Path:
    """floewarp at ``commit`` installed into ``folder``/site (once; HEAD, the checkout, every time); its path."""
    site = folder / "site"
    if commit == "HEAD":  # the checkout as it is now, rebuilt every time
        shutil.rmtree(site, ignore_errors=True)
    elif (site / "floewarp").is_dir():
        return site
    if commit == "HEAD":
        source = ROOT
    else:
        source = folder / "tree"
        if not source.is_dir():
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(source), commit], check=True,
                           capture_output=True)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(site), str(source)], check=True)
    return site


def time_commit(site: Path, count: int, repeats: int, threads: int, forcing: str = "slope") -> list[dict]:
    """One subprocess on ``site``'s floewarp: ``repeats`` timed runs (dicts of WORKER's fields)."""
    environment = {**os.environ, "PYTHONPATH": str(site), "PYTHONSAFEPATH": "1"}
    with tempfile.TemporaryDirectory() as cwd:  # never the checkout's floewarp/ by accident
        done = subprocess.run([sys.executable, "-c", WORKER, str(count), str(repeats), str(threads), forcing],
                              env=environment, cwd=cwd, check=True, capture_output=True, text=True)
    return [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", default="a931234", help="the earlier commit [default: a931234, before rafting]")
    parser.add_argument("--other", nargs="+", default=["HEAD"],
                        help="the commits timed against it, in the order given [default: HEAD, this checkout]")
    parser.add_argument("--cases", type=int, help="tiled paper cases per run [default: 2000; quick 440]")
    parser.add_argument("--rounds", type=int, help="alternating rounds [default: 5; quick 2]")
    parser.add_argument("--repeats", type=int, default=2, help="timed runs per subprocess [default: 2]")
    parser.add_argument("--threads", type=int, default=os.cpu_count(), help="Warp CPU threads [default: every core]")
    parser.add_argument("--forcing", default="slope", choices=("slope", "potential", "pair"),
                        help="the cases' forcing [default: slope, the paper's; the others need commits that have them]")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=ROOT / "floewarp-output" / "commit_timing")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/commit_timing.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    count = args.cases or (440 if args.quick else 2000)
    rounds = args.rounds or (2 if args.quick else 5)
    commits = [args.base, *args.other]
    resolved = {c: subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", c], check=True, capture_output=True,
                                  text=True).stdout.strip() for c in commits}
    sites = {c: build(c, args.out / resolved[c]) for c in commits}
    runs = {c: [] for c in commits}
    for round_index in range(rounds):
        for commit in (commits if round_index % 2 == 0 else commits[::-1]):  # alternating order
            timed = time_commit(sites[commit], count, args.repeats, args.threads, args.forcing)
            runs[commit] += timed
            kernel_times = ", ".join(f"{r['kernel']:.3f}" for r in timed)
            print(f"round {round_index + 1}/{rounds} {commit} ({resolved[commit]}): kernel {kernel_times} s", flush=True)
    best = {c: min(r["kernel"] for r in runs[c]) for c in commits}
    base = commits[0]
    record = dict(cases=count, forcing=args.forcing, rounds=rounds, repeats=args.repeats, threads=args.threads,
                  commits={c: resolved[c] for c in commits}, best_kernel_seconds=best,
                  all_kernel_seconds={c: [r["kernel"] for r in runs[c]] for c in commits}, against_base={})
    print(f"\n{count} paper cases ({args.forcing} forcing), {args.threads} threads, best of {rounds * args.repeats} runs each, kernel time:")
    print(f"  {base:>10s} ({resolved[base]}): {best[base]:.3f} s")
    for other in commits[1:]:
        same_collisions = np.array(runs[base][0]["collisions"]) == np.array(runs[other][0]["collisions"])
        same_steps = np.array(runs[base][0]["steps"]) == np.array(runs[other][0]["steps"])
        record["against_base"][other] = dict(ratio=best[other] / best[base],
                                             same_collision_counts=float(same_collisions.mean()),
                                             same_accepted_steps=float(same_steps.mean()))
        print(f"  {other:>10s} ({resolved[other]}): {best[other]:.3f} s, {best[other] / best[base]:.3f} x {base}; "
              f"same collision count on {same_collisions.mean():.1%} of the cases, same accepted steps on "
              f"{same_steps.mean():.1%}")
    # The work each did: a change that moves the steps moves the kernel time with them.
    for commit in commits:
        steps = np.sum(runs[commit][0]["steps"]) / count
        record.setdefault("accepted_steps_per_case", {})[commit] = float(steps)
        print(f"  {commit:>10s}: {steps:.0f} accepted steps per case, {1e9 * best[commit] / (steps * count):.0f} ns "
              f"of kernel time per accepted step")
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = "" if args.forcing == "slope" else f"_{args.forcing}"
    path = args.out / f"{'_'.join(resolved[c] for c in commits)}{suffix}.json"
    path.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
