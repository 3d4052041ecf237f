#!/usr/bin/env python3
"""Thins the line-plot CSV files of reports written before verify capped them.

verify writes the data behind a line plot as `<name>.csv` with columns
`series,x,y` and, since the cap, at most MAX rows a series
(verify/src/tables.rs, `csv_stride`): a series of n > MAX points keeps the
points of index 0, k, 2k, ... and its last point n - 1, with
k = ceil((n - 1) / (MAX - 1)). This script applies the same rule to the CSV
files of reports already committed, keeping each kept row's text as it was,
and adds to the figure's data line in the folder's report.md the note verify
now writes there, so that a thinned file is never silent. The PNG files are
left alone: they were drawn from every point.

Only files whose header is exactly `series,x,y` are touched (tables and
field plots are not), and only when a series has more than MAX rows, so a
second run changes nothing.

Usage: scripts/thin-report-csvs.py [--dry-run] FOLDER...
"""

import csv
import io
import os
import sys

MAX = 5000  # verify::tables::MAX_CSV_ROWS_PER_SERIES


def stride(n):
    return 1 if n <= MAX else -(-(n - 1) // (MAX - 1))


def kept(rows):
    k = stride(len(rows))
    out = rows[::k]
    if k > 1 and (len(rows) - 1) % k != 0:
        out.append(rows[-1])
    return out


def ordinal(k):
    if 11 <= k % 100 <= 13:
        return f"{k}th"
    return f"{k}" + {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")


def thin(path):
    """Thins `path` in place; returns the data line's note, or None."""
    with open(path, newline="") as fh:
        lines = fh.read().splitlines(keepends=True)
    if not lines or lines[0].rstrip("\r\n") != "series,x,y":
        return None
    series = []  # (label, [row text]) in file order
    for line in lines[1:]:
        label = next(csv.reader(io.StringIO(line)))[0]
        if not series or series[-1][0] != label:
            series.append((label, []))
        series[-1][1].append(line)
    labels = [s[0] for s in series]
    if len(set(labels)) != len(labels):
        raise SystemExit(f"{path}: a series is split; not a file verify wrote")
    if all(stride(len(rows)) == 1 for _, rows in series):
        return None
    parts = [
        f"{label} every {ordinal(stride(len(rows)))} of {len(rows)} points"
        for label, rows in series
        if stride(len(rows)) > 1
    ]
    text = lines[0] + "".join("".join(kept(rows)) for _, rows in series)
    return text, (
        f"CSV thinned to at most {MAX} rows a series, first and last point kept: "
        f"{', '.join(parts)}; the figure draws every point"
    )


def main(args):
    dry = "--dry-run" in args
    folders = [a for a in args if a != "--dry-run"]
    if not folders:
        raise SystemExit(__doc__)
    for top in folders:
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if d not in ("checkpoints", "vtu"))
            for name in sorted(filenames):
                if not name.endswith(".csv"):
                    continue
                path = os.path.join(dirpath, name)
                result = thin(path)
                if result is None:
                    continue
                text, note = result
                report = os.path.join(dirpath, "report.md")
                link = f"(data: [{name}]({name}))"
                md = open(report).read() if os.path.isfile(report) else ""
                if md.count(link) != 1:
                    raise SystemExit(f"{report}: expected one data line `{link}`")
                before = os.path.getsize(path)
                if not dry:
                    with open(path, "w", newline="") as fh:
                        fh.write(text)
                    with open(report, "w") as fh:
                        fh.write(md.replace(link, f"(data: [{name}]({name}); {note})"))
                print(f"{path}: {before} -> {len(text.encode())} bytes; {note}")


if __name__ == "__main__":
    main(sys.argv[1:])
