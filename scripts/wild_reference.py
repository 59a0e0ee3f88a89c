#!/usr/bin/env python3
"""Independent first-order reference values for the third-party Zemax files in tests/data/wild/.

Each tests/data/wild/*.zmx is loaded with optiland's Zemax reader
(optiland.fileio.load_zemax_file) and its paraxial engine gives, at the primary wavelength:

  efl_mm                 optic.paraxial.f2()   (-y1/u'_k of a ray entering parallel at height 1)
  f_number               optic.paraxial.FNO()  (the file's own value when the aperture is FNUM,
                                                else f2 / EPD: the infinite-conjugate image-space F/#)
  epd_mm                 optic.paraxial.EPD()
  primary_wavelength_um  optic.primary_wavelength

and writes tests/data/wild/reference.json.

  (VENV: a virtual environment with optiland 0.6.3:
   python3 -m venv VENV && VENV/bin/pip install optiland==0.6.3)
Usage (from the repository root):
  VENV/bin/python scripts/wild_reference.py          # writes the JSON
  VENV/bin/python scripts/wild_reference.py --print  # also prints a table

What the script corrects, checks or refuses (each case says so in the file's "note"):
  * UNIT: optiland ignores the UNIT line; lengths of a UNIT IN / CM / METER file are converted to mm.
  * FLOA: optiland 0.6.3 hands the stop's DIAM (a semi-diameter in Zemax) to its float-by-stop-size
    aperture, which takes a full diameter, so its EPD is half the Zemax one.  The aperture is reset
    with twice the value before EPD and F/# are computed.
  * FLOA without a DIAM on the stop: optiland refuses the file; the EFL (which does not depend on the
    aperture) is then taken from a copy whose FLOA line is replaced by ENPD 1, and EPD/F/# are null.
  * Glasses: where optiland finds no catalog glass it falls back to the nd/Vd columns of the GLAS
    line.  When those columns are Zemax's "1.5 40" placeholder (a catalog glass, flag 0) or zero,
    the numbers are not the designer's lens: efl/f_number/epd are set to null and optiland's raw
    values are kept under "optiland_raw".
  * Mirrors: optiland's f2 has no image-space index in it, so after an odd number of reflections its
    sign is the opposite of the index-weighted convention (-n0 y1 / (n'_k u'_k): negative only for a
    diverging system or an odd number of intermediate images; OpticStudio is understood to report
    this one, which was not checked here, having no OpticStudio).  Both are given for mirror
    systems ("efl_mm" is optiland's, "efl_mm_index_weighted" the other); F/# follows f2's sign.
  * WAVL: optiland 0.6.3 reads one value of the old WAVL vector, so a WAVL file with PWAV 2 has no
    primary wavelength; in the FLOA fallback copy the WAVL line is spelled as WAVM slots.
  * Tilted or decentred powered surfaces (a COORDBRK that moves something ahead of them): optiland's
    paraxial trace runs about each leg's local axis; "reliable" is then "approximate".
  * Glass substitutions: optiland 0.6.3's Zemax reader resolves a GLAS name fuzzily (parser.py,
    _read_glass -> _resolve_glass_by_catalog_and_index: Material(name, mfg, match_policy=BEST) takes
    the database entry nearest in edit distance, silently, then the catalog whose candidate is
    nearest the GLAS line's nd/Vd, which in most files is the 1.5/40 placeholder).  So the script
    wraps the parser's GLAS handler and records, for every GLAS line naming a catalog glass (not
    MIRROR, not ___BLANK), the database file optiland used ("optiland_glasses": file surface number
    -> e.g. "glass/schott/SF15.yml", or null where optiland fell back to the line's nd/Vd).
    Rule: names are compared after normalising (upper case, all whitespace removed, a trailing
    "_MOLD" dropped); a surface is a SUBSTITUTION when its normalised GLAS name equals neither the
    normalised file stem nor the normalised "name" of the database entry optiland used (schott/SF15
    for F15, sumita/K-SK16RH for SK16, schott/N-SF11 for SF11).  Each substitution is listed in
    "glass_substitutions" and named in the note, with Delta nd = nd(used) - nd(requested) at
    0.5875618 um when the requested glass is known: from the GLAS line's nd if that is not the 1.5/40
    (or 0) placeholder, else from a database entry bearing exactly the requested (normalised) name
    (the used entry's catalog first, then the file's GCAT order), else unknown.  |Delta nd| < 1e-4 is
    called near-identical.  The file is made unreliable (values nulled, optiland's raw numbers under
    "optiland_raw") when some substitution is a fuzzy match, i.e. its requested name is the exact
    (normalised) stem or name of no entry in optiland's whole database, or when a known |Delta nd|
    is >= 1e-4.  A substitution of an existing name by a near-identical entry (optiland's
    equivalence groups, e.g. schott N-SF11 for SF11) is only noted.
  * Model glasses (___BLANK, or nd/Vd fallbacks) away from the d line: optiland's Buchdahl model is
    one of several; the note says so.
  * Cross-check: for centred systems (no COORDBRK) an independent y-nu trace of the file's CURV/DISZ
    (plus the r^2 term of EVENASPH), with optiland's indices, must reproduce f2 to 1e-9
    ("ynu_check").
"""
from __future__ import annotations

import argparse
import contextlib
import importlib.metadata
import io
import json
import math
import os
import sys
import tempfile
import warnings
from collections import Counter
from pathlib import Path

warnings.simplefilter("ignore")

import numpy as np  # noqa: E402
from optiland.fileio import load_zemax_file  # noqa: E402
from optiland.fileio.zemax.reader.parser import ZemaxDataParser  # noqa: E402
from optiland.materials import BaseMaterial  # noqa: E402
from optiland.materials._material_matching import _row_to_path  # noqa: E402
from optiland.materials.material_file import MaterialFile  # noqa: E402
from optiland.materials.registry import MaterialRegistry  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
WILD = ROOT / "tests" / "data" / "wild"
OUT = WILD / "reference.json"
UNIT_MM = {"MM": 1.0, "CM": 10.0, "IN": 25.4, "METER": 1000.0, "M": 1000.0}
WL_D = 0.5875618
NEAR_IDENTICAL_DND = 1e-4

# What a number alone does not say about a file (kept short; the automatic notes cover the rest).
NOTES = {
    "canon_ef35_f2_deeplens.zmx": "Written by DeepLens: WAVL line (not WAVM), FLOA with no DIAM on the "
    "stop, so the file defines no aperture size.",
    "zoom_yan2017_multiconfig.zmx": "3-configuration zoom (MNUM 3 1, MCE operands APER and THIC); the "
    "surface data, and these values, are configuration 1.",
    "laikin_wide_angle_inch.zmx": "100 deg Laikin wide-angle lens in UNIT IN.",
    "lithography_us5831776_obna.zmx": "Finite object (DISZ 110.86 mm), aperture OBNA 0.15, "
    "object-space telecentric (FTYP 3 1): f2/EPD is not the working F/#.",
    "cassegrain_hoo_ex03.zmx": "Classical Cassegrain: parabolic primary (CONI -1), hyperbolic secondary.",
    "ritchey_chretien_wiyn.zmx": "Ritchey-Chretien (both mirrors hyperbolic).",
    "tma_jwst.zmx": "On-axis three-mirror anastigmat with an intermediate image.",
    "mirror_lens_us5331467.zmx": "Catadioptric (reflex) telephoto: refracting corrector, two mirrors "
    "(one a Mangin), relay group.",
    "catadioptric_hoo_ex27.zmx": "Catadioptric F/1.25 with an even-asphere corrector doublet, a concave "
    "conic mirror and a flat secondary.",
    "two_mirror_shafer1980.zmx": "Two-mirror system whose curvatures carry solves (CURV ... 1).",
    "toroidal_coordbrk_hoo_ex46.zmx": "Tilted two-mirror (Schiefspiegler-type) telescope: conic primary "
    "tilted 3.5 deg, toroidal secondary tilted 3.32 deg; the paraxial values use the toroid's y radius.",
    "offaxis_4mirror_hoo_ex66.zmx": "Four tilted spherical mirrors (16.44, 12, 15.94, 6 deg).",
    "offaxis_4mirror_us8011793.zmx": "Four coaxial even-asphere mirrors used with an off-axis field "
    "(YFLN 13-19 deg); the one COORDBRK only decentres the image, so the on-axis paraxial values hold.",
    "phone_us10281683_evenasph.zmx": "The stop (surface 3) sits 0.4759 mm inside the first element's "
    "sag: DISZ 0.4759 then -0.4759.",
    "fold_mirrors_coordbrk_optiland.zmx": "Five flat fold mirrors between ten coordinate breaks and a BK7 lens.",
}


def decode(raw: bytes) -> tuple[str, str]:
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return raw.decode("utf-16"), "utf-16"
    if raw.isascii():
        return raw.decode("ascii"), "ascii"
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        return raw.decode("latin-1"), "latin-1"


def num(tok: str) -> float:
    return math.inf if tok.upper().startswith("INF") else float(tok)


def scan(text: str) -> dict:
    """The few header and surface facts the notes need, read independently of optiland."""
    info = {"unit": "MM", "aperture": None, "surfaces": [], "waves": {}, "wavl": [], "pwav": 1}
    cur = None
    for line in text.splitlines():
        w = line.split()
        if not w:
            continue
        k = w[0]
        if k == "SURF":
            cur = {"type": "STANDARD", "c": 0.0, "t": 0.0, "mirror": False, "p1": 0.0,
                   "glass": None, "placeholder": False}
            info["surfaces"].append(cur)
        elif k == "UNIT" and len(w) > 1:
            info["unit"] = w[1].upper()
        elif k in ("ENPD", "FNUM", "OBNA", "FLOA") and info["aperture"] is None:
            info["aperture"] = " ".join(w[:3])
        elif k == "WAVM" and len(w) > 2:
            info["waves"][int(w[1])] = float(w[2])
        elif k == "WAVL":
            info["wavl"] = [float(v) for v in w[1:]]
        elif k == "PWAV":
            info["pwav"] = int(w[1])
        elif cur is None:
            continue
        elif k == "TYPE":
            cur["type"] = w[1].upper()
        elif k == "CURV":
            cur["c"] = float(w[1])
        elif k == "DISZ":
            cur["t"] = num(w[1])
        elif k == "PARM" and len(w) > 2:
            if w[1] == "1":
                cur["p1"] = float(w[2])
            if w[1] in ("1", "2", "3", "4", "5") and float(w[2]) != 0.0:
                cur["cb_moves"] = True
        elif k == "GLAS":
            cur["glass"] = w[1]
            cur["mirror"] = w[1].upper() == "MIRROR"
            if not cur["mirror"] and len(w) > 5:
                flag, nd, vd = int(float(w[2])), float(w[4]), float(w[5])
                cur["placeholder"] = flag == 0 and ((nd, vd) == (1.5, 40.0) or nd == 0.0)
                cur["nd"] = nd
    s = info["surfaces"]
    info["object_distance"] = s[0]["t"] if s else None
    info["types"] = Counter(x["type"] for x in s)
    info["mirrors"] = sum(x["mirror"] for x in s)
    # a tilt or decentre (COORDBRK) ahead of a powered surface: the paraxial trace about the
    # local axes is then only an approximation of what the beam sees
    moved = False
    info["off_axis_power"] = False
    for x in s:
        if x["type"] == "COORDBRK" and x.get("cb_moves"):
            moved = True
        elif moved and (x["c"] != 0.0 or x["type"] == "TOROIDAL"):
            info["off_axis_power"] = True
    if info["wavl"]:
        i = info["pwav"] - 1
        info["file_primary_um"] = info["wavl"][i] if 0 <= i < len(info["wavl"]) else None
    else:
        info["file_primary_um"] = info["waves"].get(info["pwav"])
    return info


def scalar(x) -> float:
    return float(np.ravel(np.asarray(x, dtype=float))[0])


# GLAS lines as optiland's parser resolved them: file surface number -> (GLAS name, material object).
# Keyed by surface so that a parse pass repeated under another encoding overwrites, not duplicates.
GLAS_LOG: dict[int, tuple[str, object]] = {}
_read_glass = ZemaxDataParser._read_glass


def _logged_read_glass(self, data):
    _read_glass(self, data)
    if data[1].upper() != "MIRROR":
        GLAS_LOG[self._current_surf] = (data[1], self._current_surf_data.get("material"))


ZemaxDataParser._read_glass = _logged_read_glass


def quiet_load(path: str):
    GLAS_LOG.clear()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        return load_zemax_file(path)


def norm_glass(name: str) -> str:
    """The substitution rule's normal form: upper case, no whitespace, no trailing _MOLD."""
    n = "".join(str(name).split()).upper()
    return n[: -len("_MOLD")] if n.endswith("_MOLD") else n


_EXACT: dict[str, list[dict]] | None = None


def exact_entries(name: str) -> list[dict]:
    """Database rows whose file stem or name is exactly `name` (normalised)."""
    global _EXACT
    if _EXACT is None:
        _EXACT = {}
        df = MaterialRegistry.instance().built_in_df
        for row in df.to_dict("records"):
            for key in {norm_glass(row["filename_no_ext"]), norm_glass(row["name"])}:
                _EXACT.setdefault(key, []).append(row)
    return _EXACT.get(norm_glass(name), [])


def row_catalog(row: dict) -> str:
    parts = row["filename"].split("/")
    return parts[-2] if len(parts) >= 3 else ""


def nd_of(material) -> float:
    return scalar(material.n(WL_D))


def glass_substitutions(text: str, info: dict, optic) -> tuple[dict, list[dict]]:
    """Which database file optiland used for each catalog GLAS line, and the substitutions."""
    used = {id(s.material_post) for s in optic.surfaces}
    gcat = []
    for ln in text.splitlines():
        w = ln.split()
        if w and w[0] == "GCAT":
            gcat = [c.lower() for c in w[1:]]
    glasses, subs = {}, []
    for surf, (req, mat) in sorted(GLAS_LOG.items()):
        if norm_glass(req) == "___BLANK" or id(mat) not in used:
            continue
        md = getattr(mat, "material_data", None)
        if not isinstance(mat, BaseMaterial) or not md:
            glasses[str(surf)] = None  # optiland fell back to the GLAS line's nd/Vd
            continue
        glasses[str(surf)] = md["filename"]
        if norm_glass(req) in (norm_glass(md["filename_no_ext"]), norm_glass(md["name"])):
            continue
        cat = row_catalog(md)
        sub = {"surface": surf, "glass": req, "optiland_material": md["filename"],
               "optiland_nd": nd_of(mat), "exact_name_in_database": False,
               "delta_nd": None, "delta_nd_against": None}
        line = info["surfaces"][surf] if surf < len(info["surfaces"]) else None
        exact = exact_entries(req)
        sub["exact_name_in_database"] = bool(exact)
        if line is not None and line.get("nd") and not line["placeholder"]:
            sub["delta_nd"] = sub["optiland_nd"] - line["nd"]
            sub["delta_nd_against"] = "the GLAS line's nd"
        elif exact:
            rank = {c: i for i, c in enumerate(gcat)}
            ref = min(exact, key=lambda r: (row_catalog(r) != cat,
                                            rank.get(row_catalog(r).lower(), len(rank))))
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                ref_nd = nd_of(MaterialFile(_row_to_path(ref)))
            sub["delta_nd"] = sub["optiland_nd"] - ref_nd
            sub["delta_nd_against"] = ref["filename"]
        sub["label"] = f"{cat} {md['filename_no_ext']}" if cat else md["filename_no_ext"]
        subs.append(sub)
    return glasses, subs


def describe_substitutions(subs: list[dict]) -> tuple[str, bool]:
    """The note for a file's substitutions, and whether they make it unreliable."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for s in subs:
        groups.setdefault((s["label"], s["glass"]), []).append(s)
    parts, near, far, unknown, fuzzy = [], [], [], [], []
    for (label, req), ss in groups.items():
        surfs = ", ".join(str(s["surface"]) for s in ss)
        parts.append(f"{label} for {req} (surface{'s' if len(ss) > 1 else ''} {surfs})")
        s = ss[0]
        pair = f"{label} for {req}"
        if s["delta_nd"] is None:
            unknown.append(pair)
        elif abs(s["delta_nd"]) < NEAR_IDENTICAL_DND:
            near.append(f"{pair} (dnd {s['delta_nd']:+.1e} against {s['delta_nd_against']})")
        else:
            far.append(f"{pair} (dnd {s['delta_nd']:+.4f} against {s['delta_nd_against']})")
        if not s["exact_name_in_database"]:
            fuzzy.append(req)
    note = "optiland substituted " + ", ".join(parts) + " (names compared ignoring case, spaces and _MOLD)."
    if near:
        note += " Near-identical (|dnd| < 1e-4): " + "; ".join(near) + "."
    if far:
        note += " Not near-identical (|dnd| >= 1e-4): " + "; ".join(far) + "."
    if unknown:
        note += (" dnd unknown (the GLAS line holds the 1.5/40 placeholder and optiland's database "
                 "has no glass of that exact name): " + ", ".join(unknown) + ".")
    bad = bool(fuzzy or far)
    if fuzzy:
        note += (" " + ", ".join(fuzzy) + (" is" if len(fuzzy) == 1 else " are")
                 + " in no catalog of optiland's database under that exact name: a fuzzy match.")
    if bad:
        note += " Not the design: values nulled, optiland's raw numbers under optiland_raw."
    return note, bad


def ynu_efl(info: dict, optic) -> float | None:
    """-y1/u'_k from an independent y-nu trace of the file's prescription, optiland's indices."""
    if info["types"].get("COORDBRK"):
        return None
    wl = optic.primary_wavelength
    idx = [scalar(s.material_post.n(wl)) for s in optic.surfaces]
    surfs = info["surfaces"]
    if len(idx) != len(surfs):
        return None
    y, nu, n = 1.0, 0.0, 1.0
    for i in range(1, len(surfs) - 1):
        s = surfs[i]
        c = s["c"] + (2.0 * s["p1"] if s["type"] == "EVENASPH" else 0.0)
        n2 = -n if s["mirror"] else math.copysign(idx[i], n)
        nu -= y * (n2 - n) * c
        n = n2
        y += s["t"] * nu / n
    return -n / nu


def reference(path: Path) -> dict:
    raw = path.read_bytes()
    text, enc = decode(raw)
    info = scan(text)
    notes = []
    if path.name in NOTES:
        notes.append(NOTES[path.name])
    scale = UNIT_MM.get(info["unit"], 1.0)
    entry = {"efl_mm": None, "f_number": None, "epd_mm": None, "primary_wavelength_um": None,
             "reliable": False}
    meta = {
        "encoding": enc,
        "unit": info["unit"],
        "aperture_in_file": info["aperture"],
        "object_at_infinity": info["object_distance"] == math.inf,
        "mirrors": info["mirrors"],
        "surface_types": dict(sorted(info["types"].items())),
    }

    efl_only = False
    try:
        optic = quiet_load(str(path))
    except Exception as e:  # noqa: BLE001
        msg = f"{type(e).__name__}: {e}"
        if "no stop diameter" in str(e) and "FLOA" in text:
            lines, wavl = [], False
            for ln in text.splitlines():
                w = ln.split()
                if ln.strip() == "FLOA":
                    ln = "ENPD 1"
                elif w and w[0] == "WAVL":
                    # optiland reads only one value of the old WAVL vector (as slot 1, weight = the
                    # next wavelength), so PWAV 2 finds nothing: spell it as WAVM slots.
                    wavl = True
                    ln = "\n".join(f"WAVM {i} {v} 1" for i, v in enumerate(w[1:], 1))
                lines.append(ln)
            with tempfile.NamedTemporaryFile("w", suffix=".zmx", delete=False, encoding="utf-8") as fh:
                fh.write("\n".join(lines))
                tmp = fh.name
            try:
                optic = quiet_load(tmp)
            except Exception as e2:  # noqa: BLE001
                entry["note"] = " ".join(notes + [f"optiland cannot read it: {msg}; with FLOA -> ENPD 1 "
                                                  f"either: {type(e2).__name__}: {e2}"])
                return {**entry, **meta}
            finally:
                os.unlink(tmp)
            efl_only = True
            notes.append(f"optiland refuses the file ({msg}); EFL from a copy with FLOA replaced by "
                         "ENPD 1 (the EFL does not depend on the aperture)"
                         + (" and the WAVL line rewritten as WAVM slots (optiland 0.6.3 reads one value "
                            "of WAVL, so PWAV 2 names no wavelength)" if wavl else "")
                         + "; EPD and F/# are undefined.")
        else:
            entry["note"] = " ".join(notes + [f"optiland cannot read it: {msg}"])
            return {**entry, **meta}

    wl = scalar(optic.primary_wavelength)
    entry["primary_wavelength_um"] = wl
    fp = info["file_primary_um"]
    if fp is not None and abs(fp - wl) > 1e-9:
        notes.append(f"the file's primary wavelength (PWAV {info['pwav']}) is {fp} um; optiland uses {wl} um.")
    elif fp is None:
        notes.append(f"the file's PWAV {info['pwav']} names no wavelength optiland reads.")

    ap = type(optic.aperture).__name__ if optic.aperture is not None else None
    meta["optiland_aperture"] = ap
    if ap == "FloatByStopAperture" and not efl_only:
        semi = optic.aperture.value
        optic.set_aperture(aperture_type="float_by_stop_size", value=2.0 * semi)
        notes.append(f"FLOA: stop DIAM {semi} is a semi-diameter; optiland 0.6.3 takes it as the stop "
                     "diameter (EPD halved), so the aperture was reset to twice it.")

    p = optic.paraxial
    vals = {}
    for key, fn in (("efl_mm", p.f2), ("epd_mm", p.EPD), ("f_number", p.FNO)):
        if efl_only and key != "efl_mm":
            continue
        try:
            vals[key] = scalar(fn())
        except Exception as e:  # noqa: BLE001
            msg = f"{type(e).__name__}: {str(e)[:200]}"
            prev = [n for n in notes if n.endswith(msg)]
            if prev:
                notes[notes.index(prev[0])] = prev[0].replace(f": {msg}", f" (nor {key}): {msg}")
            else:
                notes.append(f"optiland cannot compute {key}: {msg}")

    bad = []
    for i, s in enumerate(info["surfaces"]):
        if s["placeholder"] and i < len(optic.surfaces):
            m = optic.surfaces[i].material_post
            if type(m).__name__ == "AbbeMaterial":
                bad.append(f"{i} {s['glass']}")
    for i, s in enumerate(optic.surfaces):
        try:
            if not math.isfinite(scalar(s.material_post.n(optic.primary_wavelength))):
                bad.append(f"{i} (index NaN)")
        except Exception:  # noqa: BLE001
            bad.append(f"{i} (index error)")

    glasses, subs = glass_substitutions(text, info, optic)
    if glasses:
        meta["optiland_glasses"] = glasses
    subs_bad = False
    if subs:
        grouped: dict[tuple[str, str], dict] = {}
        for s in subs:
            g = grouped.setdefault((s["glass"], s["optiland_material"]),
                                   {"glass": s["glass"], "surfaces": [],
                                    **{k: v for k, v in s.items()
                                       if k not in ("glass", "surface", "label")}})
            g["surfaces"].append(s["surface"])
        meta["glass_substitutions"] = list(grouped.values())
        sub_note, subs_bad = describe_substitutions(subs)

    model = [i for i, s in enumerate(optic.surfaces) if type(s.material_post).__name__ == "AbbeMaterial"]
    if model and abs(wl - 0.5875618) > 2e-4:
        notes.append(f"model glasses (nd/Vd) on surface(s) {', '.join(map(str, model))} are evaluated at "
                     f"{wl} um by optiland's Buchdahl model; other programs' model-glass dispersion "
                     "differs (expect ~1e-4 relative).")
    for key, v in vals.items():
        if not math.isfinite(v):
            notes.append(f"optiland's {key} is {v}.")
            continue
        entry[key] = v * scale if key in ("efl_mm", "epd_mm") else v
    if scale != 1.0:
        notes.append(f"UNIT {info['unit']}: optiland ignores UNIT; lengths converted to mm (x{scale}).")

    if bad or subs_bad:
        entry["optiland_raw"] = {k: entry[k] for k in ("efl_mm", "f_number", "epd_mm")}
        for k in ("efl_mm", "f_number", "epd_mm"):
            entry[k] = None
    if subs:
        notes.append(sub_note)
    if bad:
        notes.append("optiland found no catalog glass for surface(s) " + ", ".join(sorted(set(bad)))
                     + " and used the GLAS line's placeholder nd/Vd (1.5/40 or 0): not the design; "
                     "values nulled, optiland's raw numbers under optiland_raw.")

    if info["mirrors"] and vals.get("efl_mm") is not None and math.isfinite(vals["efl_mm"]):
        sign = -1.0 if info["mirrors"] % 2 else 1.0
        entry["efl_mm_index_weighted"] = sign * vals["efl_mm"] * scale if not (bad or subs_bad) else None
        if info["mirrors"] % 2:
            notes.append(f"{info['mirrors']} reflection(s), odd: optiland's f2 (and F/#) carry the opposite "
                         "sign of the index-weighted convention (-n0*y1/(n'*u'), believed to be OpticStudio's; unverified); see efl_mm_index_weighted.")

    if "efl_mm" in vals and math.isfinite(vals["efl_mm"]):
        try:
            chk = ynu_efl(info, optic)
        except Exception:  # noqa: BLE001
            chk = None
        if chk is not None:
            rel = abs(chk - vals["efl_mm"]) / max(abs(vals["efl_mm"]), 1e-300)
            meta["ynu_check"] = "agrees" if rel < 1e-9 else f"DIFFERS: y-nu gives {chk * scale}"

    if info["off_axis_power"] and entry["efl_mm"] is not None:
        notes.append("tilted/decentred powered surface(s) after a COORDBRK: optiland traces each leg "
                     "about its local axis, so these are the on-axis (parent-axis) paraxial values, not "
                     "what the tilted beam sees (e.g. an off-axis paraboloid's parent focal length, not "
                     "its reflected focal length): approximate.")
    if entry["efl_mm"] is None:
        entry["reliable"] = False
    elif info["off_axis_power"] or efl_only:
        entry["reliable"] = "approximate" if info["off_axis_power"] else "efl only"
    else:
        entry["reliable"] = True
    if not meta["object_at_infinity"]:
        notes.append(f"object at finite distance (DISZ {info['object_distance']}): EFL is still the "
                     "infinite-conjugate value.")
    if ap == "ImageFNOAperture":
        notes.append("aperture FNUM: f_number is the file's value, EPD = f2/F#.")
    entry["note"] = " ".join(notes)
    return {**entry, **meta}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--print", action="store_true", help="print a table as well")
    args = ap.parse_args()
    files = sorted(WILD.glob("*.zmx"))
    out = {
        "generator": f"optiland {importlib.metadata.version('optiland')}",
        "script": "scripts/wild_reference.py",
        "conventions": {
            "efl_mm": "optic.paraxial.f2() at the primary wavelength, in mm; sign as optiland gives it",
            "efl_mm_index_weighted": "mirror systems only: -n0*y1/(n'*u'), f2 times (-1)^reflections",
            "f_number": "optic.paraxial.FNO(): the file's FNUM if that is the aperture, else f2/EPD "
                        "(paraxial infinite-conjugate image-space F/#, not the working F/#)",
            "epd_mm": "optic.paraxial.EPD(), in mm",
            "primary_wavelength_um": "optic.primary_wavelength",
            "reliable": "true; false (values null); 'approximate' (tilted or decentred powered "
                        "surfaces); 'efl only' (the file defines no aperture size)",
            "optiland_glasses": "file surface -> the optiland database file used for its GLAS glass "
                                "(null: optiland used the GLAS line's nd/Vd)",
            "glass_substitutions": "GLAS names optiland resolved to a differently named glass (see the "
                                   "script's docstring for the rule and delta_nd)",
        },
        "lenses": {},
    }
    for f in files:
        out["lenses"][f.name] = reference(f)
        if args.print:
            r = out["lenses"][f.name]
            print(f"{f.name:40s} efl={r['efl_mm']!s:>22} F/#={r['f_number']!s:>22} "
                  f"epd={r['epd_mm']!s:>22} wl={r['primary_wavelength_um']}")
    # layout of the committed file: one-space indent, no trailing newline
    OUT.write_text(json.dumps(out, indent=1, ensure_ascii=False), encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)} ({len(files)} lenses)", file=sys.stderr)


if __name__ == "__main__":
    main()
