#!/usr/bin/env python3
"""Synthetic NIR allergen library for the NIRONE S2.0 band (1550-1950 nm, 2 nm, 201 points).

SYNTHETIC DATA, not measurements. Each material's absorbance log10(1/R) is a baseline plus
Gaussian bands placed where the literature puts the main NIR features of its constituents
(approximate assignments, for a plausible emulator and end-to-end tests only):
  ~1580 nm  O-H stretch first overtone of starch/sugar hydroxyls
  ~1690 nm  C-H first overtone (aromatic/protein side chains), weak
  ~1725 nm, ~1760 nm  CH2 first overtones of lipids (strong in peanut, milk fat, cocoa butter)
  ~1930 nm  O-H stretch + bend combination of water (edge of the band at 1940 nm)
Narrow bands for crystalline sucrose. Never use this to judge real detection performance.

  make_synthetic_library.py materials FILE            reference spectra, one row per material
  make_synthetic_library.py samples FILE --seed S --count N [--unknown]
      N noisy spectra per trained material (multiplicative scatter, baseline offset and tilt,
      white noise); with --unknown also N of cocoa_powder, which no model is trained on.

Standard library only, so any python3 runs it.
"""
import argparse
import math
import random

GRID = [1550.0 + 2.0 * i for i in range(201)]

# name: (baseline, tilt per 200 nm, [(centre nm, height, FWHM nm), ...])
MATERIALS = {
    "wheat_flour": (0.26, 0.02, [(1580, 0.10, 70), (1690, 0.035, 45), (1730, 0.05, 45),
                                  (1765, 0.025, 35), (1935, 0.32, 80)]),
    "peanut_flour": (0.30, 0.03, [(1575, 0.05, 60), (1690, 0.04, 40), (1726, 0.22, 38),
                                   (1762, 0.17, 32), (1935, 0.12, 80)]),
    "sugar": (0.12, 0.01, [(1583, 0.09, 28), (1688, 0.05, 22), (1737, 0.05, 24),
                           (1905, 0.035, 30), (1940, 0.05, 60)]),
    "starch": (0.20, 0.02, [(1582, 0.13, 65), (1706, 0.04, 50), (1765, 0.012, 35),
                            (1932, 0.30, 75)]),
    "milk_powder": (0.24, 0.02, [(1580, 0.07, 55), (1690, 0.04, 40), (1728, 0.11, 38),
                                  (1764, 0.085, 32), (1935, 0.17, 80)]),
}
UNKNOWN = {
    "cocoa_powder": (0.62, 0.10, [(1580, 0.04, 60), (1695, 0.05, 45), (1727, 0.12, 40),
                                   (1763, 0.10, 34), (1933, 0.10, 80)]),
}


def spectrum(params):
    base, tilt, bands = params
    out = []
    for nm in GRID:
        a = base + tilt * (nm - 1750.0) / 200.0
        for centre, height, fwhm in bands:
            sigma = fwhm / (2.0 * math.sqrt(2.0 * math.log(2.0)))
            a += height * math.exp(-0.5 * ((nm - centre) / sigma) ** 2)
        out.append(a)
    return out


def noisy(clean, rng):
    scatter = 1.0 + rng.gauss(0.0, 0.05)
    offset = rng.gauss(0.0, 0.03)
    tilt = rng.gauss(0.0, 0.02)
    return [scatter * a + offset + tilt * (nm - 1750.0) / 200.0 + rng.gauss(0.0, 0.002)
            for nm, a in zip(GRID, clean)]


def write(path, rows):
    with open(path, "w") as f:
        f.write("label," + ",".join("%g" % nm for nm in GRID) + "\n")
        for label, values in rows:
            f.write(label + "," + ",".join("%.6f" % v for v in values) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("what", choices=["materials", "samples"])
    p.add_argument("file")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--count", type=int, default=40)
    p.add_argument("--unknown", action="store_true")
    a = p.parse_args()
    if a.what == "materials":
        everything = dict(MATERIALS, **UNKNOWN)
        write(a.file, [(name, spectrum(params)) for name, params in everything.items()])
        return
    rng = random.Random(a.seed)
    chosen = dict(MATERIALS, **UNKNOWN) if a.unknown else MATERIALS
    rows = []
    for name, params in chosen.items():
        clean = spectrum(params)
        rows += [(name, noisy(clean, rng)) for _ in range(a.count)]
    write(a.file, rows)


if __name__ == "__main__":
    main()
