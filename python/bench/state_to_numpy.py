"""How long a 100k-particle state takes to reach numpy (a benchmark, not a test):

    python python/bench/state_to_numpy.py [PARTICLES]

Runs a scene of PARTICLES (default 100,000) spheres for a step to get a real state, then
times, each the best of five: `result.state()` (the run's last state, held in Rust, handed
to numpy one array per quantity, no Python object per particle); and from the checkpoint
file, reading it (JSON, in Rust), handing its arrays over, and both as `repose.load_state`.
"""

import sys
import tempfile
import time

import repose
from repose import _repose

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
scene = repose.Scene.from_toml(
    f"""name = "state-bench"
[simulation]
dt_rayleigh = 0.2
[materials.particle]
diameter_m = 0.002
[base]
radius_m = 0.2
[cylinder]
radius_m = 0.2
height_m = 0.5
[fill]
count = {n}
packing = "loose"
[[stages]]
kind = "run"
name = "start"
duration_s = 1e-6
[measure]
enabled = false
[render]
stills = []
video = []
"""
)


def best(f, k=5):
    times = []
    for _ in range(k):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


with tempfile.TemporaryDirectory() as d:
    result = repose.run(scene, out=d, progress=False)
    path = f"{d}/checkpoint_start.json"
    cp = _repose.read_checkpoint(path)
    assert cp.particles == n, cp.particles
    read_s = best(lambda: _repose.read_checkpoint(path))
    arrays_s = best(cp.arrays)
    both_s = best(lambda: repose.load_state(path))
    held_s = best(result.state)
    s = repose.load_state(path)
    assert s.positions.shape == (n, 3)
print(f"{n} particles: result.state() {1e3 * held_s:.2f} ms (the run's own last state); "
      f"from the file: checkpoint read {1e3 * read_s:.1f} ms, to numpy {1e3 * arrays_s:.2f} ms, "
      f"load_state {1e3 * both_s:.1f} ms (best of 5)")
