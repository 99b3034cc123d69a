"""Markdown tables of docs/pressure_noise.md from the JSON that `python -m warp_mps.pressure_noise ... --json` wrote.

python tools/pressure_noise_tables.py docs/pressure_noise
"""

import json
import re
import sys
from pathlib import Path


def short(message: str) -> str:
    """'simulation diverged at step N, t = T s: cause' -> 'diverged at t = T s (cause, briefly)'."""
    m = re.search(r"t = ([0-9.e+-]+) s: (.*)", message)
    if not m:
        return message
    cause = m.group(2)
    if "left the domain" in cause:
        cause = "a fluid particle left the domain"
    elif "exceeds max_speed" in cause:
        cause = "fluid speed > max_speed"
    return f"diverged at t = {float(m.group(1)):.3f} s ({cause})"


def changes_text(changes: dict) -> str:
    return ", ".join(f"`{k}={v}`" for k, v in changes.items()) or "(defaults)"


def still_water(rows: list[dict]) -> str:
    out = [
        "| variant | parameters | particle scatter | scatter of the time mean | bottom p / (rho g h) | bottom error | "
        "slope / (rho g) | largest speed [m/s] |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["diverged"]:
            out.append(f"| {r['variant']} | {changes_text(r['changes'])} | {short(r['diverged'])} | | | | | |")
            continue
        out.append(
            f"| {r['variant']} | {changes_text(r['changes'])} | {r['scatter']:.1%} | {r['time_mean_scatter']:.1%} | "
            f"{r['bottom_ratio']:.3f} | {r['bottom_ratio'] - 1:+.1%} | {r['slope_ratio']:.3f} | {r['max_speed']:.2f} |"
        )
    return "\n".join(out)


def probe(rows: list[dict]) -> str:
    out = [
        "| variant | peak / (rho g a) | spikes > 0.5 rho g a over quasi-static | noise RMS / (rho g a) | "
        "fluid kept | max interior abs(n/n0 - 1) | stopped |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        stop = short(r["diverged"]) if r["diverged"] else ""
        if stop and not r["window_complete"]:
            stop += ", before the window's end"
        peak = f"{r['peak']:.1f}" if r["window_complete"] else "-"
        spikes = str(r["spikes"]) if r["window_complete"] else "-"
        noise = f"{r['noise_rms']:.2f}" if r["window_complete"] else "-"
        kept = f"{r['fluid_count'][1]}/{r['fluid_count'][0]}"
        out.append(f"| {r['variant']} | {peak} | {spikes} | {noise} | {kept} | {r['max_n_deviation']:.4f} | {stop} |")
    return "\n".join(out)


def ensemble(rows: list[dict]) -> str:
    out = [
        "| variant | members complete | spikes (mean +- std) | noise RMS / (rho g a) | peak / (rho g a) |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        done = sum(m["window_complete"] for m in r["members"])
        s, n, p = r["spikes"], r["noise_rms"], r["peak"]
        out.append(
            f"| {r['variant']} | {done} of {len(r['members'])} | {s[0]:.0f} +- {s[1]:.0f} | {n[0]:.2f} +- {n[1]:.2f} | "
            f"{p[0]:.1f} +- {p[1]:.1f} |"
        )
    return "\n".join(out)


def front(rows: list[dict]) -> str:
    out = [
        "| variant | front RMS (bound 0.30) | mean lead | column height RMS | fluid kept | outside | "
        "max interior abs(n/n0 - 1) | CG iterations / step | CPU time [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["diverged"]:
            out.append(f"| {r['variant']} | {short(r['diverged'])} | | | | | | | |")
            continue
        kept = f"{r['fluid_count_start_end'][1]}/{r['fluid_count_start_end'][0]}"
        out.append(
            f"| {r['variant']} | {r['front_rms']:.3f} | {r['front_mean_relative']:+.1%} | {r['height_rms']:.3f} | "
            f"{kept} | {r['outside']} | {r['max_interior_n_deviation']:.4f} | {r['mean_cg_iterations']:.0f} | "
            f"{r['wall_seconds']:.1f} |"
        )
    return "\n".join(out)


def main(folder: str) -> None:
    base = Path(folder)
    for name, fmt in (
        ("still_water.json", still_water),
        ("wall_probe.json", probe),
        ("wall_probe_options.json", probe),
        ("wall_probe_combinations.json", probe),
        ("ensemble_a.json", ensemble),
        ("ensemble_b.json", ensemble),
        ("front.json", front),
    ):
        path = base / name
        if path.is_file():
            print(f"### {name}\n\n{fmt(json.loads(path.read_text()))}\n")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/pressure_noise")
