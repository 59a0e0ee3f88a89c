#!/usr/bin/env python3
"""Regenerate assets/glass/schott_legacy.csv: Schott's legacy (lead/arsenic-containing,
discontinued or inquiry-only) optical glasses, taken from the refractiveindex.info database.
Standard library only (plus the `git` command).

How to run
----------
1. Get the database as a git repository (bare or normal clone), e.g.
       git clone --bare https://github.com/polyanskiy/refractiveindex.info-database rii.git
   (the lensbench session used a mirror at
   /work/.mirror/polyanskiy+refractiveindex.info-database/repo, the default below).
2. From the repository root:
       python3 scripts/schott_legacy.py                      # writes assets/glass/schott_legacy.csv
       python3 scripts/schott_legacy.py --repo rii.git --rev <commit>
       python3 scripts/schott_legacy.py --verify             # also print the checks (see below)
       python3 scripts/schott_legacy.py --out -             # CSV to stdout
   Options: --repo DIR (bare repo, .git dir or work tree), --rev REV (default HEAD),
   --out PATH, --main-csv PATH (default assets/glass/schott.csv), --include-eco.

What it does
------------
* Reads every database/data/specs/schott/{optical,obsolete}/*.yml at --rev.
* Keeps a glass when its name is NOT in assets/glass/schott.csv (compared without case and
  spaces) and it is a classic Schott type, i.e. its name does not start with "N-" or "P-"
  (Schott's prefixes for lead- and arsenic-free glasses). --include-eco also keeps the
  missing N-/P- glasses (lead-free, but likewise dropped from the main catalogue).
* refractiveindex.info "formula 2" is  n^2 - 1 = K0 + sum_i B_i l^2/(l^2 - C_i)  with the
  coefficients listed as  K0 B1 C1 B2 C2 B3 C3  (l in um, C_i in um^2). With K0 == 0 and at
  most three terms this is exactly the CSV's `sellmeier3` (c1..c3 = B1..B3, c4..c6 = C1..C3);
  anything else is skipped and reported. Each number is written as the shortest decimal that
  round-trips to the double parsed from the database text (Python repr).
* nd, vd: the file's PROPERTIES nd / Vd when given, else computed from the formula
  (nd = n(0.5875618), vd = (nd-1)/(n(0.4861327)-n(0.6562725)), rounded to 5 / 2 decimals).
  ne, ve: the database gives none, so always computed from the formula
  (ne = n(0.546074), ve = (ne-1)/(n(0.4799914)-n(0.6438469)), rounded to 5 / 2 decimals).
* lambda_min_um / lambda_max_um: the file's formula wavelength_range.
* status: "legacy:refractiveindex.info:<note>", <note> from the file's COMMENTS
  (inquiry-glass, replaced-by-<glass>, obsolete); "...:nd-computed" is appended when nd/vd
  were computed rather than read.
* check: the same test as check_glass.py (|n_d(formula) - nd| <= 1e-5 and
  |Vd(formula) - vd| <= 0.05).
* Absorption data ("tabulated k") and thermal/physical properties are not carried over.

* Five more obsolete glasses the database lacks, which real Zemax files name (SSK4A, SK1,
  F15, LAFN21, SF53), come from Schott's own Zemax catalog of 26 February 2008 "plus B270 and
  obsolete glasses" (status 2, obsolete), as redistributed in KrakenOS (github.com/Garchupiter/
  Kraken-Optical-Simulator, KrakenOS/Cat/SCHOTT.AGF, blob 2927bad8, commit d8635337): their
  NM/CD/LD lines are embedded below (SCHOTT_AGF_2008) and written with status
  "legacy:schott-agf-2008:obsolete". Dispersion coefficients are measured facts, published by
  Schott for use in any program. Cross-checked against Robb and Mercado's independent 1983 fits
  of the 1980 Schott catalogue (mjhoptics/opticalglass, BSD-3-Clause): within 5.4e-5 in index
  over 0.40-0.70 um for SSK4, SK1, F15 and LAF21 (LAFN21's 1980 name).

--verify also prints: the requested reference glasses (BK7, SF5, SK1, F15) evaluated from
the database where it has them, and a comparison of every Schott glass the database shares
with schott.csv (coefficients identical? formula nd/vd difference).
"""
import argparse
import math
import os
import re
import subprocess
import sys

DEFAULT_REPO = "/work/.mirror/polyanskiy+refractiveindex.info-database/repo"
SCHOTT_DIR = "database/data/specs/schott"
SUBFOLDERS = ("optical", "obsolete")
HEADER = ("maker,name,formula,c1,c2,c3,c4,c5,c6,c7,c8,c9,c10,nd,vd,ne,ve,"
          "lambda_min_um,lambda_max_um,status,check")
WL_D, WL_F, WL_C = 0.5875618, 0.4861327, 0.6562725
WL_E, WL_F1, WL_C1 = 0.546074, 0.4799914, 0.6438469
TOL_ND, TOL_VD = 1e-5, 0.05
# Reference catalogue values asked to be checked (nd, vd).
REFERENCE = {"BK7": (1.51680, 64.17), "SF5": (1.67270, 32.21),
             "SK1": (1.61025, 56.60), "F15": (1.60565, 37.83)}

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


# ----------------------------------------------------------------------------- git access
def git_dir(repo):
    dot = os.path.join(repo, ".git")
    return dot if os.path.isdir(dot) else repo


def git(gd, *args):
    return subprocess.run(["git", "--git-dir", gd, *args], check=True,
                          capture_output=True, text=True).stdout


# ----------------------------------------------------------------- minimal YAML (subset)
def parse_rii(text):
    """Extract COMMENTS, DATA items (type, wavelength_range, coefficients) and the scalar
    PROPERTIES of a refractiveindex.info data file. The files use a small, regular YAML
    subset; main() cross-checks this against PyYAML when that is installed."""
    out = {"COMMENTS": "", "DATA": [], "PROPERTIES": {}}
    section, block, prop_indent = None, None, None
    for raw in text.splitlines():
        line = raw.rstrip()
        if not line or line.lstrip().startswith("#"):
            if block is not None and not line:
                block.append("")
            continue
        indent = len(line) - len(line.lstrip())
        if indent == 0:
            key, _, val = line.partition(":")
            section, block = key.strip(), None
            val = val.strip()
            if section == "COMMENTS":
                if val in ("|", "|-", ">", ">-"):
                    block = []
                    out["_comment_block"] = block
                else:
                    out["COMMENTS"] = val.strip("'\"")
            continue
        if block is not None and section == "COMMENTS":
            block.append(line.strip())
            continue
        if section == "DATA":
            m = re.match(r"\s*-\s+type:\s*(.+)$", line)
            if m:
                out["DATA"].append({"type": m.group(1).strip()})
                continue
            m = re.match(r"\s*(wavelength_range|coefficients):\s*(.+)$", line)
            if m and out["DATA"]:
                out["DATA"][-1][m.group(1)] = m.group(2).strip()
        elif section == "PROPERTIES":
            if prop_indent is None:
                prop_indent = indent
            if indent == prop_indent:
                m = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*):\s*(.*)$", line)
                if m and m.group(2).strip():
                    out["PROPERTIES"][m.group(1)] = m.group(2).strip()
    if "_comment_block" in out:
        out["COMMENTS"] = " ".join(s for s in out.pop("_comment_block") if s).strip()
    return out


def cross_check_with_pyyaml(text, parsed, where):
    try:
        import yaml  # optional
    except ImportError:
        return False
    d = yaml.safe_load(text)
    com = " ".join(str(d.get("COMMENTS") or "").split())
    assert com == " ".join(parsed["COMMENTS"].split()), (where, com, parsed["COMMENTS"])
    want = [{k: " ".join(str(v).split()) for k, v in x.items()
             if k in ("type", "wavelength_range", "coefficients")} for x in d["DATA"]]
    got = [{k: " ".join(v.split()) for k, v in x.items()} for x in parsed["DATA"]]
    assert want == got, (where, want, got)
    props = d.get("PROPERTIES") or {}
    for k in ("nd", "Vd"):
        if k in props:
            assert float(props[k]) == float(parsed["PROPERTIES"][k]), (where, k)
        else:
            assert k not in parsed["PROPERTIES"], (where, k)
    return True


# ------------------------------------------------------------------------------ optics
def sellmeier(c, wl):
    w2 = wl * wl
    return math.sqrt(1.0 + c[0] * w2 / (w2 - c[3]) + c[1] * w2 / (w2 - c[4])
                     + c[2] * w2 / (w2 - c[5]))


def abbe(c, w0, w1, w2):
    n0 = sellmeier(c, w0)
    return n0, (n0 - 1.0) / (sellmeier(c, w1) - sellmeier(c, w2))


def num(x):
    """Shortest decimal that round-trips to the double x."""
    return repr(float(x))


def slug(comment):
    c = " ".join(comment.lower().replace(".", " ").split())
    if not c:
        return "no-comment"
    m = re.match(r"was replaced by (\S+)", comment.strip(), re.I)
    if m:
        return "replaced-by-" + m.group(1)
    if c.startswith("inquiry glass"):
        return "inquiry-glass"
    return re.sub(r"[^a-z0-9]+", "-", c).strip("-")


def to_sellmeier3(data_items):
    """(coeffs[6], (lmin, lmax)) or (None, reason)."""
    fs = [x for x in data_items if x["type"].startswith("formula")]
    if len(fs) != 1:
        return None, f"{len(fs)} formula entries"
    f = fs[0]
    if f["type"] != "formula 2":
        return None, f"{f['type']} (not expressible as sellmeier3)"
    k = [float(v) for v in f["coefficients"].split()]
    if k[0] != 0.0:
        return None, f"formula 2 with constant term {k[0]}"
    terms = k[1:]
    if len(terms) % 2 or len(terms) > 6:
        return None, f"formula 2 with {len(terms)} term coefficients"
    terms += [0.0] * (6 - len(terms))
    b, c = terms[0::2], terms[1::2]
    lo, hi = (float(v) for v in f["wavelength_range"].split())
    return b + c, (lo, hi)


# -------------------------------------------------------------------------------- main
def norm(name):
    return name.replace(" ", "").upper()


def load_main_csv(path):
    rows = {}
    with open(path, encoding="utf-8") as fh:
        head = fh.readline().strip().split(",")
        for line in fh:
            if line.strip():
                r = dict(zip(head, line.rstrip("\n").split(",")))
                rows[norm(r["name"])] = r
    return rows


# Schott's Zemax catalog, 26 February 2008, obsolete glasses (see the docstring): formula 2,
# Sellmeier 1, CD = B1 C1 B2 C2 B3 C3 (C in um^2), exactly as written there.
SCHOTT_AGF_2008 = """
NM SSK4A 2 618551 1.617650 55.141867 0 2 0
CD 1.383361690E+000 7.871549850E-003 1.871251070E-001 2.893522210E-002 9.441709020E-001 1.057424240E+002 0 0 0 0
LD 3.34000000E-001 2.32500000E+000
NM SK1 2 610567 1.610250 56.712386 0 2 0
CD 1.239979390E+000 6.764607880E-003 3.088295190E-001 2.338307160E-002 1.033662660E+000 1.145858820E+002 0 0 0 0
LD 3.34000000E-001 2.32500000E+000
NM F15 2 606378 1.605651 37.830856 0 2 0
CD 1.310315270E+000 9.540348900E-003 2.026368840E-001 4.558070510E-002 9.200492220E-001 1.098647110E+002 0 0 0 0
LD 3.34000000E-001 2.32500000E+000
NM LAFN21 2 788475 1.788309 47.470398 0 2 0
CD 1.882983470E+000 9.360297440E-003 2.402146680E-001 3.540263710E-002 1.235376230E+000 8.439199340E+001 0 0 0 0
LD 3.34000000E-001 2.50000000E+000
NM SF53 2 728287 1.728301 28.686670 0 2 0
CD 1.569735340E+000 1.208519050E-002 3.063660170E-001 5.416940510E-002 1.030214290E+000 1.173537330E+002 0 0 0 0
LD 3.34000000E-001 2.32500000E+000
"""


def agf_2008_rows():
    """CSV rows of SCHOTT_AGF_2008, in the database rows' form."""
    rows, cur = [], None
    for line in SCHOTT_AGF_2008.strip().splitlines():
        t = line.split()
        if t[0] == "NM":
            cur = {"name": t[1], "nd": float(t[4]), "vd": float(t[5])}
        elif t[0] == "CD":
            k = [float(v) for v in t[1:7]]
            cur["coeffs"] = [k[0], k[2], k[4], k[1], k[3], k[5]]
        elif t[0] == "LD":
            lo, hi = float(t[1]), float(t[2])
            c = cur["coeffs"]
            nd_s, vd_s = num(round(cur["nd"], 6)), num(round(cur["vd"], 4))
            ne_c, ve_c = abbe(c, WL_E, WL_F1, WL_C1)
            nd_f, vd_f = abbe(c, WL_D, WL_F, WL_C)
            ok = abs(nd_f - float(nd_s)) <= TOL_ND and abs(vd_f - float(vd_s)) <= TOL_VD
            rows.append(",".join(
                ["SCHOTT", cur["name"], "sellmeier3"] + [num(x) for x in c] + [""] * 4
                + [nd_s, vd_s, num(round(ne_c, 5)), num(round(ve_c, 2)), num(lo), num(hi),
                   "legacy:schott-agf-2008:obsolete", "ok" if ok else "fail"]))
    return rows


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repo", default=os.environ.get("RII_DB_REPO", DEFAULT_REPO))
    ap.add_argument("--rev", default="HEAD")
    ap.add_argument("--out", default=os.path.join(ROOT, "assets", "glass", "schott_legacy.csv"))
    ap.add_argument("--main-csv", default=os.path.join(ROOT, "assets", "glass", "schott.csv"))
    ap.add_argument("--include-eco", action="store_true",
                    help="also keep missing N-/P- (lead- and arsenic-free) glasses")
    ap.add_argument("--verify", action="store_true")
    a = ap.parse_args(argv)

    gd = git_dir(a.repo)
    commit = git(gd, "rev-parse", a.rev).strip()
    main_rows = load_main_csv(a.main_csv)
    paths = [p for p in git(gd, "ls-tree", "-r", "--name-only", commit, "--", SCHOTT_DIR).split("\n")
             if p.endswith(".yml") and p.split("/")[-2] in SUBFOLDERS]

    rows, skipped, eco, shared, yaml_checked = [], [], [], [], 0
    for p in sorted(paths, key=lambda s: s.rsplit("/", 1)[1]):
        name = p.rsplit("/", 1)[1][:-4]
        text = git(gd, "show", f"{commit}:{p}")
        d = parse_rii(text)
        yaml_checked += cross_check_with_pyyaml(text, d, p)
        coeffs, extra = to_sellmeier3(d["DATA"])
        if norm(name) in main_rows:
            shared.append((name, coeffs, d))
            continue
        if name.upper().startswith(("N-", "P-")) and not a.include_eco:
            eco.append((name, slug(d["COMMENTS"])))
            continue
        if coeffs is None:
            skipped.append((name, extra))
            continue
        lo, hi = extra
        note = slug(d["COMMENTS"])
        pr = d["PROPERTIES"]
        if "nd" in pr and "Vd" in pr:
            nd_s, vd_s = num(pr["nd"]), num(pr["Vd"])
        else:
            nd_c, vd_c = abbe(coeffs, WL_D, WL_F, WL_C)
            nd_s, vd_s = num(round(nd_c, 5)), num(round(vd_c, 2))
            note += ":nd-computed"
        ne_c, ve_c = abbe(coeffs, WL_E, WL_F1, WL_C1)
        nd_f, vd_f = abbe(coeffs, WL_D, WL_F, WL_C)
        ok = abs(nd_f - float(nd_s)) <= TOL_ND and abs(vd_f - float(vd_s)) <= TOL_VD
        rows.append(",".join(
            ["SCHOTT", name, "sellmeier3"] + [num(x) for x in coeffs] + [""] * 4
            + [nd_s, vd_s, num(round(ne_c, 5)), num(round(ve_c, 2)), num(lo), num(hi),
               "legacy:refractiveindex.info:" + note, "ok" if ok else "fail"]))
        if a.verify:
            print(f"  {name:8s} nd {nd_s:8s} formula {nd_f:.6f} (d={nd_f - float(nd_s):+.1e})"
                  f"  vd {vd_s:6s} formula {vd_f:.3f} (d={vd_f - float(vd_s):+.3f})"
                  f"  {'ok' if ok else 'FAIL'}  {note}", file=sys.stderr)

    have = {norm(r.split(",")[1]) for r in rows}
    rows += [r for r in agf_2008_rows() if norm(r.split(",")[1]) not in have]
    text = HEADER + "\n" + "".join(r + "\n" for r in rows)
    if a.out == "-":
        sys.stdout.write(text)
    else:
        with open(a.out, "w", encoding="ascii", newline="\n") as fh:
            fh.write(text)

    log = sys.stderr
    print(f"database commit {commit}; {len(paths)} Schott optical/obsolete files; "
          f"{len(shared)} already in {os.path.basename(a.main_csv)}", file=log)
    if yaml_checked:
        print(f"subset YAML parser agrees with PyYAML on all {yaml_checked} files", file=log)
    print(f"wrote {len(rows)} glasses ({sum(r.endswith(',ok') for r in rows)} check ok) to {a.out}",
          file=log)
    print("  " + " ".join(r.split(",")[1] for r in rows), file=log)
    if eco:
        print(f"not legacy (N-/P-, lead/arsenic-free), left out: {len(eco)}: "
              + " ".join(f"{n}[{s}]" for n, s in eco), file=log)
    for n, why in skipped:
        print(f"SKIPPED {n}: {why}", file=log)

    if a.verify:
        print("\nreference glasses (catalogue nd/vd as given in the brief):", file=log)
        by_name = {n: c for n, c, _ in shared}
        by_name.update({r.split(",")[1]: [float(x) for x in r.split(",")[3:9]] for r in rows})
        for n, (nd0, vd0) in REFERENCE.items():
            c = by_name.get(n)
            if c is None:
                print(f"  {n}: not in the database (no Schott {n}.yml)", file=log)
                continue
            nd, vd = abbe(c, WL_D, WL_F, WL_C)
            print(f"  {n}: formula nd {nd:.5f} vd {vd:.2f}; reference {nd0:.5f} {vd0:.2f}; "
                  f"diff {nd - nd0:+.1e} {vd - vd0:+.3f}", file=log)
        same = diff = 0
        worst = (0.0, "")
        for n, c, _ in shared:
            r = main_rows[norm(n)]
            mc = [float(r[f"c{i}"]) for i in range(1, 7)]
            if c == mc:
                same += 1
            else:
                diff += 1
                dn = max(abs(sellmeier(c, w) - sellmeier(mc, w)) for w in (0.4, 0.5876, 0.7, 1.0))
                print(f"  shared {n}: coefficients differ from schott.csv, max |dn| {dn:.1e}",
                      file=log)
                if dn > worst[0]:
                    worst = (dn, n)
        print(f"shared with schott.csv: {same} identical coefficients, {diff} different"
              + (f" (largest |dn| {worst[0]:.1e}, {worst[1]})" if diff else ""), file=log)
        # The computed ne/ve method, tried on schott.csv's own rows (which print catalog ne/ve).
        exact, off = 0, []
        for r in main_rows.values():
            mc = [float(r[f"c{i}"]) for i in range(1, 7)]
            ne, ve = abbe(mc, WL_E, WL_F1, WL_C1)
            if round(ne, 5) == float(r["ne"]) and round(ve, 2) == float(r["ve"]):
                exact += 1
            else:
                off.append(f"{r['name']} (ne {r['ne']} vs {ne:.5f}, ve {r['ve']} vs {ve:.2f})")
        print(f"computed ne/ve vs schott.csv catalog ne/ve: {exact} of {len(main_rows)} equal "
              f"after rounding" + ("; differ: " + "; ".join(off) if off else ""), file=log)
    return 1 if skipped else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
