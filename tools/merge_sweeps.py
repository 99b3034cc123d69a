"""Merge breaking-mode sweep CSVs (runs of `python -m warp_mps sweep wave_breaking` over parts of one grid) into one
CSV and diagram, with the agreement count over all runs:

    python tools/merge_sweeps.py a/breaking_modes.csv b/breaking_modes.csv --out docs/breaking --name breaking_modes_x
"""

import argparse
import csv
import math
from pathlib import Path

from warp_mps.sweep import _agreement, _plot, _write_csv

parser = argparse.ArgumentParser()
parser.add_argument("csv", nargs="+")
parser.add_argument("--out", required=True)
parser.add_argument("--name", default="breaking_modes")
parser.add_argument("--water-depth", type=float, default=0.15, help="h [m] of the sweeps (not in their CSV)")
args = parser.parse_args()


def typed(text: str):
    try:
        value = float(text)
    except ValueError:
        return text
    return int(value) if value.is_integer() and "." not in text and "e" not in text.lower() else value


rows = [{k: typed(v) for k, v in r.items()} for path in args.csv for r in csv.DictReader(open(path))]
keys = [(r["slope"], r["period"]) for r in rows]
if len(set(keys)) != len(keys):
    raise SystemExit("the CSVs hold the same (slope, period) twice")
# a diverged case's row has no wave height (an empty CSV cell): only the numbers say which sweep a row is from
heights = {h for r in rows if isinstance(h := r.get("wave_height"), float) and not math.isnan(h)}
resolutions = {r["resolution"] for r in rows}
if len(heights) != 1 or len(resolutions) != 1:
    raise SystemExit(f"runs of different sweeps: wave heights {heights}, resolutions {resolutions}")
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
_write_csv(rows, out / f"{args.name}.csv")
_plot(rows, out / f"{args.name}.png", heights.pop(), args.water_depth)
print(
    f"{_agreement(rows)} of {len(rows)} runs on the side of the Battjes lines their type predicts by the overturning "
    f"jet, {_agreement(rows, 'detected_rotation')} by the front's rotation; wrote {out / args.name}.csv/.png"
)
