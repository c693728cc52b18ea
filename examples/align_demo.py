#!/usr/bin/env python3
"""Align the demo scan from Python and plot each object's errors against the Scan2CAD thresholds.

The room is the one `caoa demo` aligns (simulated once into <work>/world_seed7_10 and reused; run
`caoa demo` first or let this script simulate it). The script aligns it as `caoa demo` does
(ground-truth masks, retrieval among the scan's cad_appearances, the shipped weights), scores it
with the Scan2CAD benchmark and draws, for every aligned object, its translation, rotation and
scale error against the ground-truth model the benchmark compares it with, bars green within the
threshold and red beyond it.

    PYTHONPATH=build/python /usr/bin/python3 examples/align_demo.py \
        --work out/demo --png docs/images/python_align_demo.png
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # Headless: write the PNG only.
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import caoa  # noqa: E402


def ground_truth_of(obj, scan, used):
    """The annotated model an aligned object is compared with: among the scan's models of the same
    synset not yet taken, the one its pose fits best (all three errors, as the benchmark's
    thresholds weigh them); None when the synset has no free model."""
    best, best_cost = None, np.inf
    for index, model in enumerate(scan.aligned_models):
        if model.catid_cad != obj.catid_cad or index in used:
            continue
        gt = caoa.io.benchmark_pose_in_scan(scan.world_from_scan, model)
        e = caoa.eval.compute_alignment_errors(obj.benchmark_pose, gt, obj.symmetry)
        cost = e.translation_m / 0.2 + e.rotation_deg / 20 + e.scale_percent / 20
        if cost < best_cost:
            best, best_cost = (index, e), cost
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--work", default="out/demo", help="the demo's working folder")
    parser.add_argument("--png", default="docs/images/python_align_demo.png")
    parser.add_argument("--threads", type=int, default=0, help="LibTorch threads (0 = all)")
    args = parser.parse_args()

    world = pathlib.Path(caoa.sim.simulate_demo_world(work=args.work)["dir"])
    out = pathlib.Path(args.work) / "python_align"
    result = caoa.align(str(world / "scans"), str(world / "shapenet"), str(out),
                        cad_appearances=str(world / "scan2cad" / "cad_appearances.json"),
                        threads=args.threads, quiet=True)
    scores = caoa.evaluate(str(world / "scan2cad" / "full_annotations.json"),
                           str(out / "predictions"),
                           appearances=str(world / "scan2cad" / "cad_appearances.json"))
    print(result.summary().strip())
    print(f"benchmark: {scores.aligned} of {scores.total} aligned "
          f"(instance average {100 * scores.instance_average:.1f}%)")

    annotations = {s.id_scan: s for s in caoa.read_scan_annotations(
        str(world / "scan2cad" / "full_annotations.json"))}
    names, errors = [], []
    for scan_result in result.scans:
        scan, used = annotations[scan_result.scan_id], set()
        for row, obj in enumerate(scan_result.objects):
            match = ground_truth_of(obj, scan, used)
            if match is None:
                continue
            used.add(match[0])
            names.append(f"#{row} {obj.label}")
            errors.append(match[1])
            print(f"  #{row:2d} {obj.label:14s} {obj.key[:20]:20s} "
                  f"t {100 * match[1].translation_m:6.1f} cm  r {match[1].rotation_deg:6.1f} deg"
                  f"  s {match[1].scale_percent:5.1f} %  {'pass' if match[1].passes() else 'miss'}")

    panels = [("translation error (cm)", [100 * e.translation_m for e in errors], 20.0),
              ("rotation error (degrees)", [e.rotation_deg for e in errors], 20.0),
              ("scale error (%)", [e.scale_percent for e in errors], 20.0)]
    figure, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    x = np.arange(len(names))
    for axis, (title, values, threshold) in zip(axes, panels):
        colours = ["#2a9d40" if v <= threshold else "#d1342f" for v in values]
        axis.bar(x, values, color=colours)
        axis.axhline(threshold, color="black", linestyle="--", linewidth=1)
        axis.set_title(title)
        axis.set_xticks(x, names, rotation=60, ha="right", fontsize=8)
        axis.set_ylim(0, max(2 * threshold, 1.05 * max(values, default=0)))
    figure.suptitle(f"caoa.align on the demo scan: {scores.aligned} of {scores.total} annotated "
                    "objects within all three thresholds (dashed)")
    figure.tight_layout()
    pathlib.Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.png, dpi=100)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
