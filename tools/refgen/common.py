"""Shared helpers for the reference-data generators: the IRB120 model as each peer library builds it,
and the JSON header that names the script and the library versions."""
import datetime
import json
import platform
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

PI = np.pi
# The paper's Table 1 (modified DH), SI units: (alpha_{i-1}, a_{i-1}, theta offset, d_i).
IRB120_MDH = [
    (0.0, 0.0, 0.0, 0.290),
    (-PI / 2, 0.0, -PI / 2, 0.0),
    (0.0, 0.270, 0.0, 0.0),
    (-PI / 2, 0.070, 0.0, 0.302),
    (PI / 2, 0.0, PI, 0.0),
    (PI / 2, 0.0, 0.0, 0.072),
]
# Data-sheet ranges (rad), as in crates/burnish/robots/irb120.toml.
IRB120_LIMITS_DEG = [(-165, 165), (-110, 110), (-110, 70), (-160, 160), (-120, 120), (-400, 400)]
IRB120_LIMITS = [(np.radians(lo), np.radians(hi)) for lo, hi in IRB120_LIMITS_DEG]

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "crates" / "burnish" / "tests" / "data"


def header(script, packages):
    """The provenance block written at the top of every reference file."""
    return {
        "generated_by": f"tools/refgen/{script}",
        "date": datetime.date.today().isoformat(),
        "python": platform.python_version(),
        "packages": {p: metadata.version(p) for p in packages},
        "note": "Reference data from an independent implementation; regenerate with the script, never edit by hand.",
    }


def write(name, doc):
    DATA.mkdir(parents=True, exist_ok=True)
    path = DATA / name
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"wrote {path.relative_to(REPO)}", file=sys.stderr)


def tolist(a):
    return np.asarray(a, dtype=float).tolist()
