"""Regime map at high resolution: the default sweep (lab set-up, a/s0 0.1-3 x λ/D 1.5-15) on a
finer grid with more replicates, plus its figures.

    python studies/regime_map.py --device cuda            # 256 x 256 cells x 16 replicates
    python studies/regime_map.py --quick                  # 32 x 32 x 4 on the CPU (about 20 s)
    python studies/regime_map.py --resume                 # continue an interrupted run
"""

import argparse
import sys

from floewarp.sweep import DEFAULT_AXES, SweepConfig, run_sweep


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--cells", type=int, default=256, help="cells per axis (default: %(default)s)")
    parser.add_argument("--replicates", type=int, default=16)
    parser.add_argument("--quick", action="store_true", help="32 x 32 cells, 4 replicates")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--out", default="floewarp-output/regime_map")
    args = parser.parse_args()
    print(f"reproduce: python studies/regime_map.py {' '.join(sys.argv[1:])}".strip())
    cells, replicates = (32, 4) if args.quick else (args.cells, args.replicates)
    axes = {name: {**spec, "num": cells} for name, spec in DEFAULT_AXES.items()}
    chunk_cells = 128 if args.device == "cpu" else 16384
    config = SweepConfig(axes=axes, replicates=replicates, out=args.out, device=args.device, chunk_cells=chunk_cells)
    result = run_sweep(config, resume=args.resume)
    cells_table = result["cells"]
    print(cells_table[["p_I", "p_II", "p_III"]].mean().to_string(float_format="%.3f"))


if __name__ == "__main__":
    main()
