"""The drum side by side at one speed and friction: each code's dynamic angle per seed (repose's
result.json, LIGGGHTS's frames measured by `repose measure-drum`), their means, sample sd over
seeds, standard errors, and the difference in units of its standard error.

    python3 bench/liggghts/drum/table.py <rpm> <mus> <seeds>
"""
import json
import math
import os
import sys

rpm, mus, seeds = sys.argv[1], sys.argv[2], int(sys.argv[3])
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")


def angle(path, key):
    try:
        with open(path) as f:
            d = json.load(f)
        return d[key]["angle_deg"] if key == "dynamic" else d["drum"]["dynamic"]["angle_deg"]
    except (OSError, KeyError, TypeError, ValueError):
        return None


rows = []
for s in range(1, seeds + 1):
    tag = f"s{s}-rpm{rpm}-mu{mus}"
    r = angle(os.path.join(root, "renders/bench/repose-drum", tag, "result.json"), "drum")
    l = angle(os.path.join(root, "renders/bench/liggghts-drum", tag, "frames.json"), "dynamic")
    if l is None:  # a run kept in results/ (README)
        l = angle(os.path.join(root, "bench/liggghts/drum/results", tag + ".json"), "dynamic")
    rows.append((s, r, l))


def stats(v):
    v = [x for x in v if x is not None]
    if len(v) < 2:
        return None
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))
    return m, sd, sd / math.sqrt(len(v)), len(v)


print(f"drum, {rpm} rpm, mu_s {mus}: dynamic angle per seed, deg")
print("| seed | repose | LIGGGHTS |")
print("|---|---|---|")
for s, r, l in rows:
    f = lambda x: "-" if x is None else f"{x:.2f}"
    print(f"| {s} | {f(r)} | {f(l)} |")
a, b = stats([r for _, r, _ in rows]), stats([l for _, _, l in rows])
for name, st in (("repose", a), ("LIGGGHTS", b)):
    if st:
        print(f"{name}: mean {st[0]:.2f}, sd over {st[3]} seeds {st[1]:.2f}, standard error {st[2]:.2f}")
if a and b:
    se = math.sqrt(a[2] ** 2 + b[2] ** 2)
    print(f"repose - LIGGGHTS: {a[0] - b[0]:+.2f} deg = {(a[0] - b[0]) / se:+.2f} standard errors of the difference")
