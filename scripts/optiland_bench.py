#!/usr/bin/env python3
"""Time optiland 0.6.3 on a lensbench optimisation problem (the baseline quoted in the README).

The problem is the one of shared/optimize/README.md (merit defined by shared/optimize/eval_zmx.py):
  merit = (1 * (EFL - target))^2 + sum over fields (0, 0.7, 1 x max YFLN) and wavelengths (WAVM)
          of (10 * rms_spot_radius)^2, hexapolar 8 rings (217 rays), centroid-referenced, on the image.
optiland's own merit (OptimizationProblem.sum_squared, and the residuals LeastSquares hands to
scipy) is the sum of (weight * (value - target))^2, so the two definitions agree.

Set-up (outside the repo, single-threaded):
  python3 -m venv /work/optiland-venv && /work/optiland-venv/bin/pip install optiland==0.6.3
  export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
Usage:
  /work/optiland-venv/bin/python scripts/optiland_bench.py LENS.zmx --efl 50 \
      [--vary-radii all|1,2,3] [--vary-thickness 2,4,6] [--max-evals 500 | --evals-only 20]
Prints one JSON object.

The optic is built by hand from the .zmx (sequential, spherical STANDARD surfaces, ENPD, YFLN angles,
WAVM, PWAV, GCAT/GLAS), like optiland's CookeTriplet sample. optiland.fileio.load_zemax_file reads
these files too, but it ignores GCAT when the GLAS line has no nd/vd, so F2 becomes HIKARI F2 (not
SCHOTT) and the start merit is off; hence the hand-built optic with (name, GCAT catalogue) materials.

Counting: LeastSquares uses scipy least_squares(method="lm", max_nfev=maxiter). Since scipy 1.16,
max_nfev (and res.nfev, printed as scipy_nfev) EXCLUDES the finite-difference Jacobian calls (one
per variable per Jacobian), so "500 evaluations" runs several thousand merit evaluations. The
"evaluations" printed here count every residual-vector call (each = full merit), Jacobian included.
scipy 1.16 also made x_scale="jac" the lm default. Quote the scipy version with any timing.
"""
import argparse, contextlib, importlib.metadata, json, math, os, sys, time, warnings

for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(v, "1")  # must precede the numpy import

import numpy as np
from optiland.materials import Material
from optiland.optic import Optic
from optiland.optimization import LeastSquares, OptimizationProblem


def parse_zmx(path):
    """The few .zmx keywords the problems use (same reading as eval_zmx.py)."""
    raw = open(path, "rb").read()
    text = raw.decode("utf-16") if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else raw.decode("utf-8", "replace")
    lens = {"enpd": None, "fields": [], "waves": [], "pwav": 1, "gcat": [], "surfs": []}
    cur = None
    for line in text.splitlines():
        t = line.split()
        if not t:
            continue
        k = t[0]
        if k == "SURF":
            cur = {"c": 0.0, "t": 0.0, "glass": None, "stop": False, "conic": 0.0, "type": "STANDARD"}
            lens["surfs"].append(cur)
        elif k == "ENPD": lens["enpd"] = float(t[1])
        elif k == "YFLN": lens["fields"] = [float(v) for v in t[1:]]
        elif k == "WAVM":
            for j in range(1, len(t) - 1, 3):
                lens["waves"].append((int(t[j]), float(t[j + 1])))
        elif k == "WAVL": lens["waves"] = [(i + 1, float(v)) for i, v in enumerate(t[1:])]
        elif k == "PWAV": lens["pwav"] = int(t[1])
        elif k == "GCAT": lens["gcat"] = [c.lower() for c in t[1:]]
        elif cur is not None:
            if k == "CURV": cur["c"] = float(t[1])
            elif k == "DISZ": cur["t"] = math.inf if t[1].upper().startswith("INF") else float(t[1])
            elif k == "GLAS": cur["glass"] = t[1]
            elif k == "STOP": cur["stop"] = True
            elif k == "CONI": cur["conic"] = float(t[1])
            elif k == "TYPE": cur["type"] = t[1]
    for s in lens["surfs"]:
        if s["type"] != "STANDARD" or s["conic"] != 0.0:
            sys.exit(f"only standard spherical surfaces are handled (found {s['type']} conic {s['conic']})")
    # like eval_zmx.py: the first three WAVM slots are the ones used
    lens["waves"] = [w for _, w in sorted(lens["waves"])][:3] or [0.55]
    return lens


def material(name, gcat):
    """Glass by name from the file's GCAT catalogue(s), else optiland's default lookup."""
    for cat in gcat:
        try:
            return Material(name, catalog=cat, match_policy="strict")
        except ValueError:
            pass
    return Material(name)


def build_optic(lens):
    o = Optic()
    last = len(lens["surfs"]) - 1
    for i, s in enumerate(lens["surfs"]):
        kw = dict(index=i, radius=(1.0 / s["c"]) if s["c"] != 0 else np.inf)
        if i < last:  # image surface: no thickness
            kw["thickness"] = s["t"]
        if s["glass"]:
            kw["material"] = material(s["glass"], lens["gcat"])
        if s["stop"]:
            kw["is_stop"] = True
        o.surfaces.add(**kw)
    o.set_aperture(aperture_type="EPD", value=lens["enpd"])
    o.fields.set_type(field_type="angle")
    for f in lens["fields"]:
        o.fields.add(y=f)
    prim = min(lens["pwav"], len(lens["waves"])) - 1
    for i, w in enumerate(lens["waves"]):
        o.wavelengths.add(value=w, is_primary=(i == prim))
    return o


def surface_list(arg, n_lens_surfaces):
    if not arg:
        return []
    if arg == "all":
        return list(range(1, n_lens_surfaces + 1))
    return [int(v) for v in arg.split(",")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("lens")
    ap.add_argument("--efl", type=float, required=True, help="EFL target, mm")
    ap.add_argument("--vary-radii", default="all", help="'all' or surface numbers 1,2,3 (1 = front)")
    ap.add_argument("--vary-thickness", default="", help="surface numbers: thickness after that surface")
    ap.add_argument("--max-evals", type=int, default=500, help="maxiter of LeastSquares.optimize (= scipy max_nfev)")
    ap.add_argument("--evals-only", type=int, default=0, help="time K merit evaluations, no optimisation")
    ap.add_argument("--target", type=float, default=None,
                    help="report when the best merit seen first reaches this (lensbench's final merit)")
    ap.add_argument("--max-seconds", type=float, default=None, help="stop the optimisation after this long")
    a = ap.parse_args()

    warnings.simplefilter("ignore")
    lens = parse_zmx(a.lens)
    optic = build_optic(lens)
    n_lens = len(lens["surfs"]) - 2  # minus object and image surfaces

    problem = OptimizationProblem()
    # EFL at the primary wavelength (optiland's paraxial f2 uses the primary), weight 1
    problem.add_operand(operand_type="f2", target=a.efl, weight=1, input_data={"optic": optic})
    fmax = max(lens["fields"]) if lens["fields"] else 0.0
    for hy in (0.0, 0.7, 1.0):  # normalised field: 0, 0.7, 1 x the largest YFLN
        if fmax == 0.0 and hy > 0:
            continue
        for wl in lens["waves"]:
            problem.add_operand(operand_type="rms_spot_size", target=0.0, weight=10, input_data={
                "optic": optic, "surface_number": -1, "Hx": 0.0, "Hy": hy,
                "num_rays": 8, "wavelength": wl, "distribution": "hexapolar"})
    for s in surface_list(a.vary_radii, n_lens):
        problem.add_variable(optic, "radius", surface_number=s)
    for s in surface_list(a.vary_thickness, n_lens):
        problem.add_variable(optic, "thickness", surface_number=s)

    opt = LeastSquares(problem)
    # count and time what scipy calls: one call = set variables, update optic, evaluate all operands
    calls = {"n": 0, "best": math.inf, "to_target": None, "trace": []}
    inner = opt._compute_residuals_vector
    clock = {"t0": time.perf_counter()}

    class OutOfTime(Exception):
        pass

    def counted(x):
        calls["n"] += 1
        r = inner(x)
        merit = float(np.sum(np.asarray(r) ** 2))
        elapsed = time.perf_counter() - clock["t0"]
        if merit < calls["best"]:
            calls["best"] = merit
            if a.target is not None and merit <= a.target and calls["to_target"] is None:
                calls["to_target"] = {"evaluations": calls["n"], "seconds": elapsed}
        if calls["n"] % 100 == 0:
            calls["trace"].append([calls["n"], round(elapsed, 3), calls["best"]])
        if a.max_seconds is not None and elapsed > a.max_seconds:
            raise OutOfTime()
        return r
    opt._compute_residuals_vector = counted

    x0 = np.array([float(v.value) for v in problem.variables])
    r0 = inner(x0)
    merit_start = float(np.sum(r0 ** 2))
    out = {"lens": a.lens, "optiland": importlib.metadata.version("optiland"),
           "scipy": importlib.metadata.version("scipy"), "numpy": np.__version__, "n_variables": len(x0),
           "n_operands": len(r0), "merit_start": merit_start,
           "merit_start_optiland_sum_squared": float(problem.sum_squared()),
           "operands_start": [float(op.value) for op in problem.operands]}

    t0 = time.perf_counter()
    clock["t0"] = t0
    if a.evals_only:
        for _ in range(a.evals_only):
            counted(x0)
        dt = time.perf_counter() - t0
        out.update(mode="evals-only", evaluations=calls["n"], seconds=dt,
                   seconds_per_evaluation=dt / calls["n"], evaluations_per_second=calls["n"] / dt)
    else:
        try:
            # optiland prints its notes (a method switch) to stdout: keep
            # stdout for the one JSON object.
            with contextlib.redirect_stdout(sys.stderr):
                res = opt.optimize(maxiter=a.max_evals, tol=1e-12)
            x_end, nfev, status, message = res.x, int(res.nfev), int(res.status), str(res.message)
        except OutOfTime:
            x_end, nfev, status, message = None, None, None, f"stopped after --max-seconds {a.max_seconds}"
        dt = time.perf_counter() - t0
        if x_end is None:
            merit_end = calls["best"]
        else:
            merit_end = float(np.sum(inner(x_end) ** 2))  # the optic left at res.x
        out.update(mode="optimize", evaluations=calls["n"], scipy_nfev=nfev, status=status,
                   message=message, merit_final=merit_end, best_merit_seen=calls["best"],
                   to_target=calls["to_target"], target=a.target, trace=calls["trace"], seconds=dt,
                   seconds_per_evaluation=dt / max(calls["n"], 1),
                   operands_final=[float(op.value) for op in problem.operands],
                   radii_final=[float(optic.surfaces[s].geometry.radius) for s in range(1, n_lens + 1)],
                   thickness_final=[float(optic.surfaces[s].thickness) for s in range(1, n_lens + 1)])
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
