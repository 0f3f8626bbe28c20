#!/usr/bin/env python3
"""Sanity checks of a drum run's dumps (standard library only):  python3 check.py <out_dir> [N]

For dump/settled.txt, every dump/drum.<step>.txt and dump/final.txt: the particle count (against
N if given, else the settled count), the largest distance of a centre from the axis (x = 0,
z = 0.04) and largest |y|, both with and without the radius (inside: r_axis + radius <= R = 0.04,
|y| + radius <= L/2 = 0.012, up to the contact overlap), and the bed's centre of mass.
Exits 1 if a particle is lost or a centre is outside the drum.
"""
import glob
import math
import os
import re
import sys

R, HALF_L, ZC = 0.04, 0.012, 0.04


def read(path):
    with open(path) as f:
        lines = f.read().split("\n")
    step = int(lines[lines.index("ITEM: TIMESTEP") + 1])
    head = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[head].split()[2:]
    ix, iy, iz, ir = (cols.index(c) for c in ("x", "y", "z", "radius"))
    atoms = []
    for l in lines[head + 1:]:
        v = l.split()
        if v:
            atoms.append((float(v[ix]), float(v[iy]), float(v[iz]), float(v[ir])))
    return step, atoms


def main():
    out = sys.argv[1]
    dump = os.path.join(out, "dump")
    frames = sorted(glob.glob(os.path.join(dump, "drum.*.txt")),
                    key=lambda p: int(re.search(r"drum\.(\d+)\.txt$", p).group(1)))
    paths = [os.path.join(dump, "settled.txt")] + frames + [os.path.join(dump, "final.txt")]
    paths = [p for p in paths if os.path.exists(p)]
    n_want = int(sys.argv[2]) if len(sys.argv) > 2 else None
    bad = False
    worst_r = worst_y = 0.0
    print("%-18s %7s %5s %9s %9s %9s %9s %9s %9s" % ("frame", "step", "n", "max r_ax", "r_ax+rad",
          "max|y|", "|y|+rad", "xcm mm", "zcm mm"))
    for p in paths:
        step, atoms = read(p)
        if n_want is None:
            n_want = len(atoms)
        ra = [math.hypot(x, z - ZC) for x, _, z, _ in atoms]
        rmax = max(ra)
        rrmax = max(r + a[3] for r, a in zip(ra, atoms))
        ymax = max(abs(a[1]) for a in atoms)
        yrmax = max(abs(a[1]) + a[3] for a in atoms)
        worst_r, worst_y = max(worst_r, rrmax), max(worst_y, yrmax)
        xcm = sum(a[0] for a in atoms) / len(atoms)
        zcm = sum(a[2] for a in atoms) / len(atoms)
        if len(atoms) != n_want or rmax >= R or ymax >= HALF_L:
            bad = True
        print("%-18s %7d %5d %9.4f %9.4f %9.4f %9.4f %9.3f %9.3f" % (os.path.basename(p), step,
              len(atoms), 1e3 * rmax, 1e3 * rrmax, 1e3 * ymax, 1e3 * yrmax, 1e3 * xcm, 1e3 * zcm))
    print("(lengths in mm) worst overlap past the shell %.4f mm, past an end %.4f mm"
          % (1e3 * (worst_r - R), 1e3 * (worst_y - HALF_L)))
    print("FAIL" if bad else "OK: none lost, all centres inside")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
