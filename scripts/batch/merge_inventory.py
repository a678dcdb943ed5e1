#!/usr/bin/env python3
"""Merges per-plot forestinv tables into one season's inventory.

    merge_inventory.py --inventory inventory.csv --plots plots.csv \\
        --plot PLOT_ID TREES_CSV SUMMARY_CSV [--plot ...]

inventory.csv: every plot's report/trees.csv rows, with plot_id as the first
column (plot_id + tree_id identify a tree). plots.csv: one row per plot, its
report/plot_summary.csv with plot_id first. The tables must share one header
and one separator (`,`, or `;` when written with report.csv_decimal_comma);
anything else is an error naming the file, as is a repeated plot id. Values are
copied as text, never re-parsed as numbers, so nothing is rounded.
"""
import argparse
import csv
import io
import os
import sys


class MergeError(Exception):
    pass


def read_table(path):
    """(separator, header, rows) of a forestinv CSV."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise MergeError(f"{path}: cannot read ({e.strerror})")
    first_line = text.split("\n", 1)[0]
    if not first_line.strip():
        raise MergeError(f"{path}: empty, expected a header line")
    # forestinv writes ';' only together with decimal commas, and its headers hold no ';'.
    separator = ";" if ";" in first_line else ","
    rows = list(csv.reader(io.StringIO(text), delimiter=separator))
    header, body = rows[0], [r for r in rows[1:] if r]
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise MergeError(f"{path}: line {number} has {len(row)} fields, the header {len(header)}")
    return separator, header, body


def merge(plots, separator_hint=None):
    """plots: [(plot_id, path)]. Returns (separator, header, rows) with plot_id first."""
    seen = {}
    merged_header = None
    separator = separator_hint
    rows = []
    for plot_id, path in plots:
        if not plot_id:
            raise MergeError(f"{path}: empty plot id")
        if plot_id in seen:
            raise MergeError(f"plot id {plot_id} given twice ({seen[plot_id]} and {path})")
        seen[plot_id] = path
        sep, header, body = read_table(path)
        if "plot_id" in header:
            raise MergeError(f"{path}: already has a plot_id column")
        if merged_header is None:
            merged_header, separator = header, sep
        elif header != merged_header:
            raise MergeError(f"{path}: header differs from {plots[0][1]} "
                             f"(forestinv versions or options differ between plots)")
        elif sep != separator:
            raise MergeError(f"{path}: separator '{sep}' differs from {plots[0][1]} ('{separator}')")
        rows.extend([plot_id] + r for r in body)
    if merged_header is None:
        raise MergeError("no plots to merge")
    return separator, ["plot_id"] + merged_header, rows


def write_table(path, separator, header, rows):
    """Atomically: a killed merge never leaves a partial table behind."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f, delimiter=separator, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    os.replace(tmp, path)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--inventory", required=True, help="merged trees table to write")
    parser.add_argument("--plots", required=True, help="merged plot summary table to write")
    parser.add_argument("--plot", nargs=3, action="append", default=[],
                        metavar=("PLOT_ID", "TREES_CSV", "SUMMARY_CSV"), help="one plot's tables")
    args = parser.parse_args(argv)
    try:
        trees = merge([(p, t) for p, t, _ in args.plot])
        summaries = merge([(p, s) for p, _, s in args.plot])
        write_table(args.inventory, *trees)
        write_table(args.plots, *summaries)
    except (MergeError, OSError) as e:
        print(f"merge_inventory: error: {e}", file=sys.stderr)
        return 1
    print(f"merge_inventory: {len(trees[2])} trees from {len(args.plot)} plots -> {args.inventory}; "
          f"plot summaries -> {args.plots}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
