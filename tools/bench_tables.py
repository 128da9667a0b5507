#!/usr/bin/env python3
"""bench_tables.py — the benchmark tables of docs/BENCHMARKS.md, from bench runs' results.json.

    python3 tools/bench_tables.py docs/BENCHMARKS.md          # rewrites every table in place
    python3 tools/bench_tables.py docs/bench/lavapipe         # prints one run's table

In the document, a table is the text between `<!-- bench-table RUN_FOLDER -->` and
`<!-- /bench-table -->`; it is rewritten from RUN_FOLDER/results.json with the command that
wrote the run and the adapter it ran on, one row per configuration in the order the bench
measured them.
"""

import json
import os
import re
import sys

BLOCK = re.compile(r"(<!-- bench-table (\S+) -->\n)(.*?)(<!-- /bench-table -->)", re.S)


def fmt(value, digits=2, suffix=""):
    return "—" if value is None else f"{value:.{digits}f}{suffix}"


def table(folder):
    with open(os.path.join(folder, "results.json")) as f:
        report = json.load(f)
    lines = [
        f"`{report['command']}`, on `{report['adapter']}`:",
        "",
        "| lights | resolution | variant | tile | lighting ms (median / p95) | binning ms "
        "| G-buffer ms | present ms | lights/tile (mean / max) | shaded / reaching per pixel "
        "| tightness (cell limit) | masks | speedup |",
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for m in report["results"]:
        c = m["config"]
        variant = c["culling"] or c["mode"]
        binned = c["culling"] in ("binned", "binned-depth")
        reach = m["reaching_per_pixel"]
        tightness = (
            "—"
            if m["culling_tightness"] is None
            else f"{m['culling_tightness']:.2f} ({m['cell_limit_tightness']:.2f})"
        )
        masks = f"{m['binning_mask_bytes'] / 1024:.0f} KiB" if binned else "—"
        shaded = "—" if reach is None else f"{m['shaded_per_pixel']:.2f} / {reach:.2f}"
        lines.append(
            f"| {c['lights']} | {c['width']}x{c['height']} | {variant} | {c['tile']} "
            f"| {m['lighting_ms']['median']:.1f} / {m['lighting_ms']['p95']:.1f} "
            f"| {fmt(m['binning_ms']['median']) if binned else '—'} "
            f"| {m['gbuffer_ms']['median']:.1f} | {m['present_ms']['median']:.1f} "
            f"| {m['lights_per_tile_mean']:.1f} / {m['lights_per_tile_max']} | {shaded} "
            f"| {tightness} | {masks} | {fmt(m['speedup_vs_brute'], 1, 'x')} |"
        )
    return "\n".join(lines) + "\n"


def update(document):
    with open(document) as f:
        text = f.read()
    root = os.path.dirname(os.path.dirname(os.path.abspath(document)))

    def refresh(match):
        return match.group(1) + table(os.path.join(root, match.group(2))) + match.group(4)

    text, count = BLOCK.subn(refresh, text)
    with open(document, "w") as f:
        f.write(text)
    print(f"{document}: {count} tables")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: bench_tables.py DOCUMENT.md | RUN_FOLDER")
    if sys.argv[1].endswith(".md"):
        update(sys.argv[1])
    else:
        print(table(sys.argv[1]), end="")
