#!/usr/bin/env python3
"""The optimisation acceptance check: `lensbench optimize` on the shared design problem, its
exported .zmx evaluated by the independent evaluator, against the established tool's merit.

Usage: check_optimize.py --lensbench target/release/lensbench [--shared ../shared/optimize]
Fails (exit 1) when the independent merit is above the established tool's or disagrees with
lensbench's own final merit; the time on one core is printed (the target is one second).
"""
import argparse, json, os, subprocess, sys, tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--lensbench", required=True)
ap.add_argument("--shared", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "optimize"))
a = ap.parse_args()
shared = os.path.abspath(a.shared)
reference = json.load(open(os.path.join(shared, "triplet.optiland.json")))
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "triplet.zmx")
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    run = subprocess.run(
        [a.lensbench, "optimize", os.path.join(shared, "triplet-start.zmx"),
         "--merit", os.path.join(shared, "triplet.merit.ron"), "--out", out, "--json"],
        capture_output=True, text=True, env=env, check=True)
    ours = json.loads(run.stdout)
    ev = subprocess.run([sys.executable, os.path.join(shared, "eval_zmx.py"), out,
                         "--efl", str(reference["efl_target_mm"]), "--json"],
                        capture_output=True, text=True, check=True)
    independent = json.loads(ev.stdout)
failures = []
if independent["merit"] > reference["merit_final"]:
    failures.append(f"independent merit {independent['merit']:.6g} above the established tool's {reference['merit_final']:.6g}")
if abs(independent["merit"] - ours["merit_final"]) > 1e-6 * max(1.0, ours["merit_final"]):
    failures.append(f"lensbench says {ours['merit_final']:.9g}, the evaluator {independent['merit']:.9g}")
if independent["rays_failed"]:
    failures.append(f"{independent['rays_failed']} rays fail in the evaluator")
# Time is reported, not asserted (a loaded machine is no failure of the
# code); the benchmark (benches/optimize.rs) is where speed is measured.
if ours["seconds"] > 1.0:
    print(f"note: the run took {ours['seconds']:.3f} s on one core (target: 1 s)")
print(f"optimize triplet: merit {ours['merit_start']:.6g} -> {ours['merit_final']:.6g} "
      f"(independent {independent['merit']:.6g}; established tool {reference['merit_final']:.6g}) "
      f"in {ours['iterations']} iterations, {ours['evaluations']} evaluations, {ours['seconds']:.3f} s on one core")
for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
