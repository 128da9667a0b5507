#!/usr/bin/env python3
"""bench_tables.py — the benchmark tables of docs/BENCHMARKS.md, from bench runs' results.json.

    python3 tools/bench_tables.py docs/BENCHMARKS.md          # rewrites every table in place
    python3 tools/bench_tables.py docs/bench/lavapipe         # prints one run's table

In the document, a table is the text between `<!-- bench-table RUN_FOLDER -->` and
`<!-- /bench-table -->`; it is rewritten from RUN_FOLDER/results.json with the command that
wrote the run and the adapter it ran on, one row per configuration in the order the bench
measured them. Between `<!-- bench-classes RUN_FOLDER -->` and `<!-- /bench-classes -->` goes
a run of a tile-class sweep (`--classes off,...`) instead: one row per light count, resolution
and sample count, a column per setting, each the classification plus lighting and the whole
frame, both as GPU ms medians.
"""

import json
import os
import re
import sys

BLOCK = re.compile(r"(<!-- bench-(table|classes) (\S+) -->\n)(.*?)(<!-- /bench-(?:table|classes) -->)", re.S)

# The renderer's default few-light threshold (`TileClasses::DEFAULT_FEW_LIGHTS`), whose run
# gives the class counts.
DEFAULT_FEW_LIGHTS = "64"

PASSES = ("binning", "clusters", "shadows", "gbuffer", "classify", "lighting", "transparent", "markers", "present")


def fmt(value, digits=2, suffix=""):
    return "—" if value is None else f"{value:.{digits}f}{suffix}"


def table(folder):
    with open(os.path.join(folder, "results.json")) as f:
        report = json.load(f)
    lines = [
        f"`{report['command']}`, on `{report['adapter']}`:",
        "",
        "| lights | resolution | variant | tile | lighting ms (median / p95) | binning ms "
        "| classify ms | G-buffer ms | present ms | lights/tile (mean / max) | shaded / reaching per pixel "
        "| tightness (cell limit) | masks | speedup |",
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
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
            f"| {fmt(m['classify_ms']['median']) if c['classes'] != 'off' else '—'} "
            f"| {m['gbuffer_ms']['median']:.1f} | {m['present_ms']['median']:.1f} "
            f"| {m['lights_per_tile_mean']:.1f} / {m['lights_per_tile_max']} | {shaded} "
            f"| {tightness} | {masks} | {fmt(m['speedup_vs_brute'], 1, 'x')} |"
        )
    return "\n".join(lines) + "\n"


def frame_ms(m):
    return sum(m[f"{p}_ms"]["median"] for p in PASSES if f"{p}_ms" in m)


def classes_table(folder):
    with open(os.path.join(folder, "results.json")) as f:
        report = json.load(f)
    settings = []
    rows = {}
    for m in report["results"]:
        c = m["config"]
        setting = c["classes"] if c["mode"] == "tiled" else "brute"
        if setting not in settings:
            settings.append(setting)
        key = (c["lights"], f"{c['width']}x{c['height']}", c["msaa"])
        rows.setdefault(key, {})[setting] = m
    names = [s if s in ("off", "brute") else f"classes {s}" for s in settings]
    lines = [
        f"`{report['command']}`, on `{report['adapter']}`; per setting, classify + lighting ms "
        "/ whole frame ms (GPU medians), and the tiles of each class (ambient, few, few with "
        "edges, many, many with edges) at the default threshold:",
        "",
        "| lights | resolution | samples | " + " | ".join(names) + " | tiles by class |",
        "|---:|---|---:|" + "---:|" * len(names) + "---|",
    ]
    for (lights, res, msaa), by in rows.items():
        cells = []
        for setting in settings:
            m = by.get(setting)
            if m is None:
                cells.append("—")
                continue
            shade = m["classify_ms"]["median"] + m["lighting_ms"]["median"]
            cells.append(f"{shade:.1f} / {frame_ms(m):.1f}")
        shown = by.get(DEFAULT_FEW_LIGHTS) or by.get(settings[-1])
        tiles = " / ".join(str(n) for n in shown["class_tiles"]) if shown else "—"
        lines.append(f"| {lights} | {res} | {msaa} | " + " | ".join(cells) + f" | {tiles} |")
    return "\n".join(lines) + "\n"


def update(document):
    with open(document) as f:
        text = f.read()
    root = os.path.dirname(os.path.dirname(os.path.abspath(document)))

    def refresh(match):
        make = table if match.group(2) == "table" else classes_table
        return match.group(1) + make(os.path.join(root, match.group(3))) + match.group(5)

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
