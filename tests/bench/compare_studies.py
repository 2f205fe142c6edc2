#!/usr/bin/env python3
"""Compare two study folders' summary.csv metric by metric: mean and standard deviation over seeds
before and after, the shift of the mean in units of the before standard deviation, and its percent.

Usage: tests/bench/compare_studies.py BEFORE_DIR AFTER_DIR
Prints a Markdown table per series point (x). A metric missing in either study is left out."""
import csv
import sys


def read(path):
    with open(path + "/summary.csv") as f:
        return {row["x"]: row for row in csv.DictReader(f)}


def main():
    before, after = read(sys.argv[1]), read(sys.argv[2])
    for x in before:
        if x not in after:
            continue
        b, a = before[x], after[x]
        metrics = [k[:-5] for k in b if k.endswith("_mean") and k in a]
        print(f"\nx = {x} ({b['runs']} and {a['runs']} runs)\n")
        print("| metric | before mean +/- sd | after mean +/- sd | shift / sd | shift % |")
        print("|---|---|---|---|---|")
        for m in metrics:
            bm, bs = float(b[m + "_mean"]), float(b[m + "_std"])
            am, as_ = float(a[m + "_mean"]), float(a[m + "_std"])
            z = (am - bm) / bs if bs > 0 else float("nan")
            pct = 100.0 * (am - bm) / bm if bm != 0 else float("nan")
            print(f"| {m} | {bm:.4g} +/- {bs:.3g} | {am:.4g} +/- {as_:.3g} | {z:+.2f} | {pct:+.1f} |")


if __name__ == "__main__":
    main()
