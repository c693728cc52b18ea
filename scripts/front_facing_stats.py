#!/usr/bin/env python3
"""Which way real annotated CAD models face: for every model without symmetry in the S2C-Completion
per-scene files of scans with at least 3 models, is its front (the CAD frame's -Z axis, posed by
its Scan2CAD `trs` into the Y-up world) turned towards the centroid of the scan's other models
(horizontal dot product > 0)? Prints the share per Scan2CAD benchmark class. This is the evidence
behind the opt-in front prior of the pose refinement (PoseRefinementOptions::front_prior_tolerance).

usage: scripts/front_facing_stats.py [../shared/data/real/s2c_completion/per_scene]
"""
import collections
import glob
import json
import os
import sys

CLASSES = {
    "02808440": "bathtub", "02871439": "bookshelf", "02933112": "cabinet", "03001627": "chair",
    "03211117": "display", "04256520": "sofa", "04379243": "table", "02747177": "trashbin",
}


def rotation_matrix(wxyz):
    w, x, y, z = wxyz
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    folder = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        here, "..", "..", "shared", "data", "real", "s2c_completion", "per_scene")
    files = sorted(glob.glob(os.path.join(folder, "*.json")))
    if not files:
        sys.exit(f"no S2C-Completion files in {folder}")
    counts = collections.defaultdict(lambda: [0, 0])
    for path in files:
        with open(path) as f:
            models = json.load(f)["aligned_models"]
        if len(models) < 3:
            continue
        centres = [m["trs"]["translation"] for m in models]
        for i, model in enumerate(models):
            if model["sym"] != "__SYM_NONE":
                continue
            others = [c for j, c in enumerate(centres) if j != i]
            target = [sum(c[k] for c in others) / len(others) for k in range(3)]
            t = model["trs"]["translation"]
            r = rotation_matrix(model["trs"]["rotation"])
            front = (-r[0][2], -r[2][2])  # CAD -Z in the world's horizontal (x, z) plane.
            toward = (target[0] - t[0], target[2] - t[2])
            c = counts[CLASSES.get(model["catid_cad"], "other")]
            c[0] += front[0] * toward[0] + front[1] * toward[1] > 0
            c[1] += 1
    print(f"{len(files)} files; models without symmetry whose front faces the centroid of the "
          "scan's other models:")
    for name, (facing, total) in sorted(counts.items()):
        print(f"  {name:10s} {facing:5d} / {total:5d} = {100.0 * facing / total:5.1f}%")


if __name__ == "__main__":
    main()
