"""Test setup: reference outputs of scipy.signal.savgol_filter (mode='interp') and SNV on the
real spectra exported by export_pls_data.R. Run with Debian's python3 (python3-scipy).

  scipy_reference.py DATADIR
writes DATADIR/scipy/<case>.csv in the `label,<nm>,...` format and DATADIR/scipy/cases.txt,
one line per case: `<case> <input csv> <window> <polyorder> <deriv> <delta>`, window 0 = SNV.
"""
import os
import sys

import numpy as np
from scipy.signal import savgol_filter

# (input, window, polyorder, deriv, delta): the S2.0 defaults, edge-heavy windows, high orders.
CASES = [
    ("mayonnaise.csv", 11, 2, 1, 4.0),
    ("mayonnaise.csv", 5, 2, 0, 4.0),
    ("mayonnaise.csv", 21, 3, 2, 4.0),
    ("mayonnaise.csv", 7, 4, 3, 4.0),
    ("mayonnaise.csv", 15, 0, 0, 4.0),
    ("mayonnaise-test.csv", 99, 5, 1, 4.0),
    ("gasoline.csv", 11, 2, 1, 2.0),
    ("gasoline.csv", 31, 6, 2, 2.0),
    ("gasoline.csv", 3, 1, 1, 2.0),
]


def read(path):
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
        labels, rows = [], []
        for line in f:
            fields = line.rstrip("\n").split(",")
            labels.append(fields[0])
            rows.append([float(v) for v in fields[1:]])
    return header, labels, np.array(rows)


def write(path, header, labels, values):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for label, row in zip(labels, values):
            f.write(label + "," + ",".join("%.17g" % v for v in row.tolist()) + "\n")


def main():
    data = sys.argv[1]
    out = os.path.join(data, "scipy")
    os.makedirs(out, exist_ok=True)
    lines = []
    for i, (name, window, order, deriv, delta) in enumerate(CASES):
        header, labels, x = read(os.path.join(data, name))
        y = savgol_filter(x, window, order, deriv=deriv, delta=delta, axis=1, mode="interp")
        case = "savgol%d_w%d_p%d_d%d" % (i, window, order, deriv)
        write(os.path.join(out, case + ".csv"), header, labels, y)
        lines.append("%s %s %d %d %d %r" % (case, name, window, order, deriv, delta))
    for name in ("mayonnaise.csv", "gasoline.csv"):
        header, labels, x = read(os.path.join(data, name))
        y = (x - x.mean(axis=1, keepdims=True)) / x.std(axis=1, ddof=1, keepdims=True)
        case = "snv_" + name[:-4]
        write(os.path.join(out, case + ".csv"), header, labels, y)
        lines.append("%s %s 0 0 0 0" % (case, name))
    with open(os.path.join(out, "cases.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
