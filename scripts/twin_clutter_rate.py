#!/usr/bin/python3
"""Instances of a real ScanNet scan that have no Scan2CAD model (the clutter of the twin world).

Reads a scan's `_vh_clean_2.ply`, `.segs.json`, `.aggregation.json` and its S2C-Completion
per-scene file, resolves each model's `scannet_instance_id` to the k-th segGroup left after
dropping wall and floor groups (the data README's rule), and prints, per segGroup without a model:
label, vertex count and box extents; then counts and size quantiles. The numbers calibrate
TwinClutterOptions in src/caoa/sim/twin_world.h (docs/twin-world.md).

  /usr/bin/python3 scripts/twin_clutter_rate.py \
      --scan ../shared/data/real/scannet/scene0000_00 \
      --s2c ../shared/data/real/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json
"""
import argparse
import json
import os
import sys

import numpy as np

STUFF = {"wall", "walls", "floor", "floors"}
# Structure and openings: the twin builds them as room parts, not as clutter.
STRUCTURE = {"ceiling", "door", "doors", "window", "windows", "doorframe"}


def read_ply_vertices(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii").strip()
            header.append(line)
            if line == "end_header":
                break
        if "format binary_little_endian 1.0" not in header:
            sys.exit(f"{path}: not a binary little-endian PLY")
        count, props, in_vertex = 0, [], False
        for line in header:
            parts = line.split()
            if parts[:2] == ["element", "vertex"]:
                count, in_vertex = int(parts[2]), True
            elif parts[:1] == ["element"]:
                in_vertex = False
            elif parts[:1] == ["property"] and in_vertex:
                props.append((parts[2], {"float": "<f4", "uchar": "u1", "ushort": "<u2"}[parts[1]]))
        data = np.frombuffer(f.read(count * np.dtype(props).itemsize), dtype=props, count=count)
    return np.stack([data["x"], data["y"], data["z"]], axis=1).astype(np.float64)


def footprint_extent(p):
    """Extents (long side, short side, height) of the smallest-area footprint rectangle over
    yaws in 1-degree steps (the raw frame is turned against the room's axes)."""
    best = None
    for deg in range(90):
        a = np.radians(deg)
        xy = p[:, :2] @ np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        e = xy.max(0) - xy.min(0)
        if best is None or e[0] * e[1] < best[0] * best[1]:
            best = e
    return np.array([max(best), min(best), p[:, 2].max() - p[:, 2].min()])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scan", required=True, help="ScanNet scene folder")
    parser.add_argument("--s2c", required=True, help="S2C-Completion per-scene JSON")
    args = parser.parse_args()
    scene = os.path.basename(os.path.normpath(args.scan))
    vertices = read_ply_vertices(os.path.join(args.scan, scene + "_vh_clean_2.ply"))
    with open(os.path.join(args.scan, scene + "_vh_clean_2.0.010000.segs.json")) as f:
        seg = np.array(json.load(f)["segIndices"])
    with open(os.path.join(args.scan, scene + ".aggregation.json")) as f:
        groups = json.load(f)["segGroups"]
    with open(args.s2c) as f:
        models = json.load(f)["aligned_models"]
    nostuff = [g for g in groups if g["label"] not in STUFF]
    modelled = {m["scannet_instance_id"] for m in models if m["scannet_instance_id"] >= 0}
    rows = []
    for k, group in enumerate(nostuff):
        mask = np.isin(seg, group["segments"])
        p = vertices[mask]
        extent = footprint_extent(p) if len(p) else np.zeros(3)
        rows.append((k, group["label"], int(mask.sum()), extent, k in modelled))
    print(f"{scene}: {len(groups)} segGroups, {len(groups) - len(nostuff)} wall/floor, "
          f"{len(nostuff)} others; {len(models)} S2C models, {len(modelled)} with an instance id")
    clutter = [r for r in rows if not r[4] and r[1] not in STRUCTURE]
    structure = [r for r in rows if not r[4] and r[1] in STRUCTURE]
    print(f"without a model: {len(clutter)} clutter instances, {len(structure)} structure "
          f"({', '.join(sorted({r[1] for r in structure}))})")
    print(f"{'k':>3} {'label':<18} {'verts':>6}  {'long':>5} {'short':>5} {'dz':>5}  (m)")
    for k, label, n, e, _ in clutter:
        print(f"{k:>3} {label:<18} {n:>6}  {e[0]:5.2f} {e[1]:5.2f} {e[2]:5.2f}")
    if clutter:
        n = np.array([r[2] for r in clutter])
        horizontal = np.array([r[3][0] for r in clutter])
        height = np.array([r[3][2] for r in clutter])
        q = [10, 25, 50, 75, 90]
        print("quantiles " + " / ".join(f"p{x}" for x in q))
        print("  vertices:          " + " / ".join(f"{v:.0f}" for v in np.percentile(n, q)))
        print("  horizontal extent: " + " / ".join(f"{v:.2f}" for v in np.percentile(horizontal, q)))
        print("  height:            " + " / ".join(f"{v:.2f}" for v in np.percentile(height, q)))
        print(f"clutter per S2C model: {len(clutter) / max(1, len(models)):.2f}; "
              f"share of vertices in clutter: {n.sum() / len(vertices):.3f}")


if __name__ == "__main__":
    main()
