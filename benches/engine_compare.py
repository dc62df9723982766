#!/usr/bin/env python3
"""Issue 13's rule for an engine change that alters bits: two `brake-corner simulate --csv`
outputs must agree in every column within REL of its scale (max |x| of the old column).

    cargo run --release -- simulate --csv /tmp/old.csv        # before the change
    cargo run --release -- simulate --csv /tmp/new.csv        # after it
    python benches/engine_compare.py /tmp/old.csv /tmp/new.csv [--rel 1e-8]

Prints each column's largest difference over its scale; exits 1 if one exceeds --rel or the
files differ in shape or columns. (The regime table, the 225 switches and the standstill time
are compared on `brake-corner simulate`'s own text.)
"""
import argparse
import sys

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rel", type=float, default=1e-8)
    a = ap.parse_args()
    old = np.genfromtxt(a.old, delimiter=",", names=True)
    new = np.genfromtxt(a.new, delimiter=",", names=True)
    if old.dtype.names != new.dtype.names or old.shape != new.shape:
        print(f"layout differs: {old.shape} {old.dtype.names} vs {new.shape} {new.dtype.names}")
        return 1
    worst = 0.0
    for name in old.dtype.names:
        scale = np.max(np.abs(old[name]))
        diff = np.max(np.abs(new[name] - old[name]))
        rel = diff / scale if scale > 0 else diff
        worst = max(worst, rel)
        print(f"{name:>8}: max |diff| {diff:.3e}, scale {scale:.3e}, relative {rel:.3e}")
    verdict = "ok" if worst <= a.rel else "EXCEEDED"
    print(f"worst relative difference {worst:.3e} (limit {a.rel:g}): {verdict}")
    return 0 if worst <= a.rel else 1


if __name__ == "__main__":
    sys.exit(main())
