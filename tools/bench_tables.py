#!/usr/bin/env python3
"""bench_tables.py — the README's benchmark table from a bench run's results.json.

    python3 tools/bench_tables.py docs/bench/lavapipe/results.json

Prints one markdown row per configuration, in the order the bench measured them.
"""

import json
import sys


def fmt(value, digits=2, suffix=""):
    return "—" if value is None else f"{value:.{digits}f}{suffix}"


def main(path):
    with open(path) as f:
        report = json.load(f)
    print(f"Adapter: `{report['adapter']}`.\n")
    print(
        "| lights | resolution | variant | tile | lighting ms (median / p95) | binning ms "
        "| G-buffer ms | present ms | lights/tile (mean / max) | shaded / reaching per pixel "
        "| tightness (cell limit) | masks | speedup |"
    )
    print("|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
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
        print(
            f"| {c['lights']} | {c['width']}x{c['height']} | {variant} | {c['tile']} "
            f"| {m['lighting_ms']['median']:.1f} / {m['lighting_ms']['p95']:.1f} "
            f"| {fmt(m['binning_ms']['median']) if binned else '—'} "
            f"| {m['gbuffer_ms']['median']:.1f} | {m['present_ms']['median']:.1f} "
            f"| {m['lights_per_tile_mean']:.1f} / {m['lights_per_tile_max']} | {shaded} "
            f"| {tightness} | {masks} | {fmt(m['speedup_vs_brute'], 1, 'x')} |"
        )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: bench_tables.py RESULTS_JSON")
    main(sys.argv[1])
