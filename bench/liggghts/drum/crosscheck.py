"""An independent check of the drum's raster surface fit on real frames: for every LIGGGHTS
frame that `repose measure-drum` measured (frames.csv beside its dump/), the bed's angle is
estimated again from the particles' centres alone, with none of the raster's machinery: the
spheres in contact with the bed (fliers, with fewer than two neighbours within 1.1 diameters,
left out), the highest centre in each diameter-wide column of the axial projection, the
line through those tops over the middle half of the bed's width (least squares). The two
estimates differ by method (silhouette tops bridged over gaps against sphere centres); what
matters is how often they disagree by more than a frame's own scatter.

    python3 bench/liggghts/drum/crosscheck.py [run folders...]

Default: every renders/bench/liggghts-drum/s*/ with a frames.csv. Prints per run the mean
difference (raster - centres) over the measured frames and its sd, and over all frames the
count differing by more than 2 and 4 deg.
"""
import csv
import glob
import math
import os
import sys

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
D = 0.004  # the particle diameter, m (scenes/drum.toml)
FIT = 0.5  # the middle half of the bed's width, as CHORD_FIT_FRACTION
TOUCH = 1.1 * D  # neighbours within this centre distance are in contact with the bed


def read_dump(path):
    """The (x, z) centres of one `dump custom ... id x y z radius` frame and its step."""
    with open(path) as f:
        lines = f.read().split("\n")
    step = int(lines[1])
    i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    pts = []
    for l in lines[i + 1:]:
        v = l.split()
        if len(v) >= 5:
            pts.append((float(v[1]), float(v[2]), float(v[3])))
    return step, pts


def in_bed(pts):
    """The spheres with at least two neighbours within TOUCH (3-D distance), on a grid."""
    cell = {}
    for k, (x, y, z) in enumerate(pts):
        cell.setdefault((int(math.floor(x / TOUCH)), int(math.floor(y / TOUCH)), int(math.floor(z / TOUCH))), []).append(k)
    keep = []
    for k, (x, y, z) in enumerate(pts):
        cx, cy, cz = int(math.floor(x / TOUCH)), int(math.floor(y / TOUCH)), int(math.floor(z / TOUCH))
        n = 0
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for j in cell.get((cx + dx, cy + dy, cz + dz), ()):
                        if j != k:
                            a = pts[j]
                            if (a[0] - x) ** 2 + (a[1] - y) ** 2 + (a[2] - z) ** 2 < TOUCH * TOUCH:
                                n += 1
        if n >= 2:
            keep.append((x, z))
    return keep


def angle_of_centres(pts):
    """The bed's angle (deg, the sign of the slope dz/dx) from its columns' top centres."""
    bed = in_bed(pts)
    tops = {}
    for x, z in bed:
        c = int(math.floor(x / D))
        if c not in tops or z > tops[c]:
            tops[c] = z
    cols = sorted(tops)
    if len(cols) < 4:
        return None
    lo, hi = cols[0], cols[-1]
    mid, half = (lo + hi) / 2.0, FIT * (hi - lo + 1) / 2.0
    xy = [((c + 0.5) * D, tops[c]) for c in cols if abs(c + 0.5 - (mid + 0.5)) <= half]
    if len(xy) < 3:
        return None
    n = len(xy)
    mx = sum(p[0] for p in xy) / n
    my = sum(p[1] for p in xy) / n
    sxx = sum((p[0] - mx) ** 2 for p in xy)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in xy)
    return math.degrees(math.atan(sxy / sxx))


def main(dirs):
    all_d = []
    print("| run | frames | raster - centres, mean | sd | largest |")
    print("|---|---|---|---|---|")
    for d in dirs:
        frames = os.path.join(d, "frames.csv")
        with open(frames) as f:
            rows = [r for r in csv.DictReader(f) if r["angle_deg"]]
        dumps = sorted(glob.glob(os.path.join(d, "dump", "drum.*.txt")), key=lambda p: int(p.split(".")[-2]))
        by_time = {}
        for p in dumps:
            step, pts = read_dump(p)
            by_time[step] = pts
        # frames.csv is in time order, one row per dump from the first measured one on.
        steps = sorted(by_time)
        times = [float(r["time_s"]) for r in rows]
        dt = 7.303e-6
        diffs = []
        for r, t in zip(rows, times):
            step = min(steps, key=lambda s: abs(s * dt - t))
            a = angle_of_centres(by_time[step])
            if a is None:
                continue
            raster = float(r["angle_deg"])
            # Both as the bed's inclination: the raster's sign is the turning direction's.
            diffs.append(abs(raster) - abs(a))
        if not diffs:
            continue
        m = sum(diffs) / len(diffs)
        sd = math.sqrt(sum((x - m) ** 2 for x in diffs) / max(1, len(diffs) - 1))
        big = max(diffs, key=abs)
        print(f"| {os.path.basename(d)} | {len(diffs)} | {m:+.2f} | {sd:.2f} | {big:+.2f} |")
        all_d += diffs
    if all_d:
        n = len(all_d)
        m = sum(all_d) / n
        sd = math.sqrt(sum((x - m) ** 2 for x in all_d) / max(1, n - 1))
        over2 = sum(1 for x in all_d if abs(x - m) > 2)
        over4 = sum(1 for x in all_d if abs(x - m) > 4)
        print(f"all: {n} frames, raster - centres {m:+.2f} deg (sd {sd:.2f}); "
              f"{over2} frames more than 2 deg from that mean, {over4} more than 4 deg")


if __name__ == "__main__":
    dirs = sys.argv[1:] or sorted(
        d for d in glob.glob(os.path.join(root, "renders/bench/liggghts-drum/s*"))
        if os.path.exists(os.path.join(d, "frames.csv")))
    main(dirs)
