#!/usr/bin/python3
"""Two statistics of issue #20 on ScanNet-layout scans with their S2C annotation and a CAD pool:
per annotated model, the share of its posed CAD surface observed (a scan vertex within the
tolerance), and the share of its ground-truth mask (the S2C instance-id rule: the k-th segGroup
after dropping wall and floor) farther than the tolerance from its CAD surface. CAD surfaces are
2,000 (observed share) and 20,000 (mask distance) seeded area-weighted samples of the pool's OBJ;
nearest neighbours by brute force (numpy only). A quick check, not the lead's scan-stats tool.

  /usr/bin/python3 scripts/twin_mask_check.py --pool /work/main/out/real/pool \
      --scan ../shared/data/real/scannet/scene0000_00 \
      --s2c ../shared/data/real/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json \
      --scan out/twin/scans/scene0000_00 \
      --s2c out/twin/s2c_completion/per_scene/s2c_v2_completion_scene0000_00.json
"""
import argparse
import json
import os

import numpy as np

from twin_clutter_rate import read_ply_vertices, STUFF


def trs_matrix(trs):
    w, x, y, z = trs["rotation"]
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r @ np.diag(trs["scale"])
    m[:3, 3] = trs["translation"]
    return m


def read_obj(path):
    v, f = [], []
    with open(path) as lines:
        for line in lines:
            if line.startswith("v "):
                v.append([float(a) for a in line.split()[1:4]])
            elif line.startswith("f "):
                f.append([int(a.split("/")[0]) - 1 for a in line.split()[1:4]])
    return np.array(v), np.array(f)


def sample_surface(v, f, n, rng):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    idx = rng.choice(len(f), n, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(n)), rng.random(n)
    return ((1 - r1)[:, None] * a[idx] + (r1 * (1 - r2))[:, None] * b[idx] +
            (r1 * r2)[:, None] * c[idx])


def nearest(x, y, chunk=2000):
    best = np.full(len(x), np.inf)
    for i in range(0, len(y), chunk):
        best = np.minimum(best, ((x[:, None, :] - y[None, i:i + chunk, :]) ** 2).sum(-1).min(1))
    return np.sqrt(best)


def measure(scan_dir, s2c_path, pool, tolerance):
    scene = os.path.basename(os.path.normpath(scan_dir))
    points = read_ply_vertices(os.path.join(scan_dir, scene + "_vh_clean_2.ply"))
    with open(os.path.join(scan_dir, scene + "_vh_clean_2.0.010000.segs.json")) as f:
        seg = np.array(json.load(f)["segIndices"])
    with open(os.path.join(scan_dir, scene + ".aggregation.json")) as f:
        groups = [g for g in json.load(f)["segGroups"] if g["label"] not in STUFF]
    with open(s2c_path) as f:
        annotation = json.load(f)
    raw_from_world = np.linalg.inv(trs_matrix(annotation["trs"]))
    rng = np.random.default_rng(0)
    observed, off = [], []
    for model in annotation["aligned_models"]:
        v, faces = read_obj(os.path.join(pool, model["catid_cad"], model["id_cad"], "models",
                                         "model_normalized.obj"))
        m = raw_from_world @ trs_matrix(model["trs"])
        v = v @ m[:3, :3].T + m[:3, 3]
        surface = sample_surface(v, faces, 2000, rng)
        lo, hi = surface.min(0) - 2 * tolerance, surface.max(0) + 2 * tolerance
        near = points[np.all((points >= lo) & (points <= hi), axis=1)]
        observed.append(float((nearest(surface, near) <= tolerance).mean()) if len(near) else 0.0)
        k = model["scannet_instance_id"]
        if 0 <= k < len(groups):
            mask = points[np.isin(seg, groups[k]["segments"])]
            if len(mask):
                dense = sample_surface(v, faces, 20000, rng)
                off.append(float((nearest(mask, dense) > tolerance).mean()))
    return np.array(observed), np.array(off)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pool", required=True, help="CAD library in the ShapeNet layout")
    parser.add_argument("--scan", action="append", required=True, help="scan folder (repeat)")
    parser.add_argument("--s2c", action="append", required=True, help="its S2C file (repeat)")
    parser.add_argument("--tolerance", type=float, default=0.05, help="metres (default 0.05)")
    args = parser.parse_args()
    if len(args.scan) != len(args.s2c):
        parser.error("one --s2c per --scan")
    for scan, s2c in zip(args.scan, args.s2c):
        observed, off = measure(scan, s2c, args.pool, args.tolerance)
        print(f"{scan}: {len(observed)} models; observed share median {np.median(observed):.3f} "
              f"(p10 {np.percentile(observed, 10):.3f}); {len(off)} masks, share off the CAD "
              f"median {np.median(off):.3f} (p90 {np.percentile(off, 90):.3f}) at "
              f"{100 * args.tolerance:.0f} cm")


if __name__ == "__main__":
    main()
