"""A friction sweep into a pandas DataFrame and a matplotlib chart.

    python examples/python/friction_sweep.py [SWEEP] [OUT]

SWEEP defaults to scenes/sweeps/sliding-friction.toml (18 runs of the fast heap, a few
minutes on two cores); OUT (default renders/<sweep name>/) gets angle_vs_friction.png.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import pandas as pd

import repose

sweep_path = sys.argv[1] if len(sys.argv) > 1 else "scenes/sweeps/sliding-friction.toml"
out = sys.argv[2] if len(sys.argv) > 2 else None

df = pd.DataFrame(repose.sweep(sweep_path, out=out))
mu = "materials.particle.sliding_friction"
done = df[df["status"] == "done"]
table = done.groupby(mu)["angle_deg"].agg(["mean", "std", "count"])
print(table.to_string(float_format=lambda x: f"{x:.2f}"))

fig, ax = plt.subplots(figsize=(5, 3.5))
ax.errorbar(table.index, table["mean"], yerr=table["std"], marker="o", capsize=3)
ax.set_xlabel("sliding friction mu_s")
ax.set_ylabel("angle of repose (deg)")
ax.set_title("Angle against sliding friction (mean +- sd over seeds)")
fig.tight_layout()
folder = Path(out) if out else Path("renders") / df["scene_name"].iloc[0]
folder.mkdir(parents=True, exist_ok=True)
chart = folder / "angle_vs_friction.png"
fig.savefig(chart, dpi=120)
print(f"chart            {chart}")
