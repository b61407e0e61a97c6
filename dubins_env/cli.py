"""The ``dubins-env`` command line.

``dubins-env paper`` reproduces the numerical examples of the elongation paper: Table 4
(``lm``, ``l1``, ``l2`` of the six UAVs in cases A, B, C) next to the printed values, and
the minimum common lengths. Errors are one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import List, Optional

from planners import feasible_lengths
from planners.intervals import earliest_common
from planners.paper import CASES, MIN_COMMON, RADIUS, TABLE4, goals


def _fmt(value: float) -> str:
    return "+inf" if value == math.inf else f"{value:.4f}"


def paper(_: argparse.Namespace) -> int:
    """Print Table 4 as computed, with the paper's values, and the minimum common lengths."""
    worst = 0.0
    print("Table 4: lm, l1, l2 of UAV i (computed | paper)")
    print(f"{'item':<6}" + "".join(f"{'case ' + c:>24}" for c in CASES))
    sets = {c: [feasible_lengths(s, g, RADIUS) for s, g in zip(CASES[c], goals())] for c in CASES}
    for i in range(6):
        for k, name in enumerate(("lm", "l1", "l2")):
            cells = []
            for c in CASES:
                got = (sets[c][i].lm, sets[c][i].l1, sets[c][i].l2)[k]
                want = TABLE4[c][i][k]
                if want != math.inf:
                    worst = max(worst, abs(got - want))
                cells.append(f"{_fmt(got)} | {_fmt(want)}")
            print(f"{name}^{i + 1:<3}" + "".join(f"{cell:>24}" for cell in cells))
    print()
    print("Minimum common length (computed | paper), and who flies a gap-bounded set:")
    for c in CASES:
        t = earliest_common(fs.intervals for fs in sets[c])
        worst = max(worst, abs(t - MIN_COMMON[c]))
        gaps = [f"UAV {i + 1} ({fs.region}, gap ({fs.l1:.4f}, {fs.l2:.4f}))"
                for i, fs in enumerate(sets[c]) if fs.has_gap]
        print(f"  case {c}: {t:.4f} | {MIN_COMMON[c]:.4f}   " + ("; ".join(gaps) or "no gaps"))
    print(f"\nlargest difference from the printed values: {worst:.1e} (the paper prints 4 decimals)")
    return 0 if worst <= 5e-5 else 1


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="dubins-env", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("paper", help="reproduce the elongation paper's Table 4 and minimum times").set_defaults(run=paper)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except ValueError as exc:  # bad input reaches the user as one line
        print(f"dubins-env: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
