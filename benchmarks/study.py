"""Tolerance Monte Carlo of the seed linkage, one process.  A benchmark, not a test: it
prints numbers.

- kinematics: 10^5 samples, each over a travel of 61 driver values (kinematic responses);
- loads: 2000 samples x 61 travel values with responses from the statics (efforts, rod
  forces, a reaction, a hinge moment, the grip force): the batched statics of every
  sample x travel value, and the per-model route (each sample built as a model of its own
  and solved by aerolink loads) on a few of the same samples, in microseconds per
  configuration (sample x travel value), everything included.

    python benchmarks/study.py [--samples 100000] [--loads-samples 2000] [--per-model-samples 40]
                               [--only kinematics|loads]
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import aerolink
from aerolink.study import StudyFile, run_study

ROOT = Path(__file__).resolve().parents[1]
STEPS = 61
PARAMETERS = {"points.C.at": {"tolerance": 0.3}, "points.C1.at": {"tolerance": 0.3},
              "constraints.CD.length": {"tolerance": 0.5, "distribution": "uniform"},
              "bodies.aileron_r.joint.axis": {"tolerance": 0.2}}
LOADS = ["max(force:CD)", "min(force:AB)", "effort:roll_input@14", "max(effort:roll_input)",
         "min(hinge_moment:right)", "max(reaction:aileron_r.fx)", "max(grip_force:roll_input)"]


def _study(samples: int, responses: list) -> StudyFile:
    return StudyFile.model_validate({
        "samples": samples, "seed": 7, "travel": {"driver": "roll_input", "from": -14, "to": 14, "steps": STEPS},
        "parameters": PARAMETERS, "responses": responses})


def _timed(model, study: StudyFile):
    """The study's result and its wall time, s, after a warm-up of 10 samples."""
    run_study(model, _study(10, study.responses))
    t0 = time.perf_counter()
    res = run_study(model, study)
    return res, time.perf_counter() - t0


def kinematics(model, samples: int) -> None:
    res, wall = _timed(model, _study(samples, ["q:aileron_r@14", "q:aileron_r@-14", "qd:aileron_r@0",
                                               "max(toggle:CD)", "min(q:aileron_l)", "max(q:aileron_l)"]))
    n = samples * STEPS
    print(f"kinematics: {samples} samples x {STEPS} travel values = {n:,} configurations in {wall:.2f} s "
          f"({wall / n * 1e6:.2f} us per configuration); failed {res.summary['failed']}")
    for k, v in res.summary["responses"].items():
        print(f"  {k:<20} mean {v['mean']:.6g}  std {v['std']:.4g}")


def loads(model, samples: int, per_model: int) -> None:
    import aerolink.study as study_module

    study = _study(samples, LOADS)
    res, wall = _timed(model, study)
    n = samples * STEPS
    print(f"loads, batched statics: {samples} samples x {STEPS} travel values = {n:,} configurations in "
          f"{wall:.2f} s ({wall / n * 1e6:.2f} us per configuration); failed {res.summary['failed']}")
    t0 = time.perf_counter()
    run_study(model, _study(samples, ["q:aileron_r@14"]))
    kin = time.perf_counter() - t0
    print(f"  the same study with one kinematic response: {kin / n * 1e6:.2f} us per configuration")

    # the per-model route on the first `per_model` samples of the same draws
    kinm = aerolink.Kinematics(model)
    grid = study.travel.grid()
    params = study_module._parameters(model, kinm, study)
    D, _ = study_module._offsets(params, study)
    _, draws = study_module._draws(params, D[:per_model])
    responses = study_module._responses(model, kinm, study, grid)
    t0 = time.perf_counter()
    ref, _ = study_module._chunk(model, "roll_input", grid, draws, responses, per_model=True)
    wall_m = time.perf_counter() - t0
    m = per_model * STEPS
    print(f"loads, per-model route: {per_model} samples x {STEPS} = {m:,} configurations in {wall_m:.2f} s "
          f"({wall_m / m * 1e6:.1f} us per configuration, {wall_m / per_model * 1e3:.1f} ms a sample)")
    worst = max(float(np.max(np.abs(res.table[k][:per_model] - ref[k])) / max(np.max(np.abs(ref[k])), 1e-300))
                for k in ref)
    print(f"  largest difference of the batched responses from the per-model ones, relative: {worst:.2g}")
    for k, v in res.summary["responses"].items():
        print(f"  {k:<28} mean {v['mean']:.6g}  std {v['std']:.4g}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000, help="samples of the kinematics study")
    ap.add_argument("--loads-samples", type=int, default=2000, help="samples of the loads study")
    ap.add_argument("--per-model-samples", type=int, default=40, help="samples solved by the per-model route")
    ap.add_argument("--only", choices=("kinematics", "loads"))
    args = ap.parse_args(argv)
    model = aerolink.load(ROOT / "examples" / "aileron.yaml")
    if args.only != "loads":
        kinematics(model, args.samples)
    if args.only != "kinematics":
        loads(model, args.loads_samples, args.per_model_samples)


if __name__ == "__main__":
    main()
