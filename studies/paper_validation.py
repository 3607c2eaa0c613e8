"""Paper validation study: the same job as `floewarp validate`, as a script.

Runs the 22 conditions of Table I, Fig. 10, the extended model of Sec. V and the envelope
sensitivity, and writes tables (CSV, Parquet) and figures.

    python studies/paper_validation.py [--device cuda] [--quick] [--out DIR]
"""

import argparse
import sys

from floewarp.cli import main as floewarp_main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--quick", action="store_true", help="thin the sensitivity sweep")
    parser.add_argument("--out", default="floewarp-output/validate")
    args = parser.parse_args()
    print(f"reproduce: python studies/paper_validation.py {' '.join(sys.argv[1:])}".strip())
    sys.exit(floewarp_main(["validate", "--device", args.device, "--out", args.out] + (["--quick"] if args.quick else [])))
