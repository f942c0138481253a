"""aerolink studio: server time from an edit to the new state.

An edit of point C's x (alternately +0.5 and back, so that each is a new history entry)
through `Studio.edit`, which solves the travel summary (its 401 samples), the deflection and
gearing curves (121 samples), the fitted views and the pose; then a slider move (`Studio.move`,
the pose only, the summary cached).  Median and slowest of 20 after a warm-up.

    python benchmarks/studio.py [MODEL]
"""
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from aerolink.studio import Studio

ROOT = Path(__file__).resolve().parents[1]


def main(model=ROOT / "examples" / "aileron.yaml", runs: int = 20):
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(Path(model).parent, Path(tmp) / "model")          # with its geometry files
        path = Path(tmp) / "model" / Path(model).name
        studio = Studio(path)
        x = studio.data["points"]["C"]["at"][0]
        studio.edit("point", "C", 0, x + 0.25)                  # warm-up
        studio.move(studio.driver, 1.0)
        edits, moves = [], []
        for k in range(runs):
            t = time.perf_counter()
            studio.edit("point", "C", 0, x + (0.5 if k % 2 == 0 else 0.0))
            edits.append(time.perf_counter() - t)
            t = time.perf_counter()
            studio.move(studio.driver, 2.0 + 0.1 * k)
            moves.append(time.perf_counter() - t)
    for name, ts in (("edit -> state", edits), ("slider move -> state", moves)):
        print(f"{name}: median {1e3 * statistics.median(ts):.1f} ms, slowest {1e3 * max(ts):.1f} ms of {runs}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
