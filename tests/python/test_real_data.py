"""The readers on the real fixture data (../shared/data/real, README facts); skipped without it."""
import json

import numpy as np
import pytest

import caoa


def test_real_scannet_scene(real):
    folder = real / "scannet" / "scene0000_00"
    scene = caoa.read_scannet_scene(str(folder))
    assert scene.mesh.num_vertices == 81369
    assert scene.meta.axis_alignment is None  # This scan has no axisAlignment line.
    assert len(scene.seg_groups) == 55 and [g.object_id for g in scene.seg_groups] == list(range(55))
    assert scene.mesh.vertex_colors.shape == (81369, 3)
    labelled, attributes = caoa.read_ply_mesh(
        str(folder / "scene0000_00_vh_clean_2.labels.ply"), attributes=True)
    np.testing.assert_array_equal(labelled.vertices, scene.mesh.vertices)
    labels = attributes["label"]
    assert labels.shape == (81369,) and {1, 3, 7} <= set(np.unique(labels).astype(int))


def test_real_instance_ids_resolve_to_their_objects(real):
    # scannet_instance_id is the position among the non-wall, non-floor segGroups: on scene0000_00
    # it resolves the trash can, couch and tv (README facts).
    scene = caoa.read_scannet_scene(str(real / "scannet" / "scene0000_00"))
    annotation = caoa.io.read_s2c_scene(
        str(next((real / "s2c_completion" / "per_scene").glob("*scene0000_00.json"))))
    by_index = {i.nostuff_index: i.label for i in scene.instances if i.nostuff_index >= 0}
    labels = {m.catid_cad: by_index.get(m.scannet_instance_id) for m in annotation.aligned_models
              if m.scannet_instance_id >= 0}
    assert labels["02747177"].replace(" ", "") == "trashcan"
    assert labels["04256520"] == "couch"
    assert labels["03211117"] == "tv"


def test_real_shapenet_meshes_are_normalised(real):
    paths = sorted(real.glob("shapenet*/*/*/models/model_normalized.obj"))
    assert len(paths) == 48
    for path in paths:
        mesh = caoa.read_obj(str(path))
        # ShapeNetCore v2 normalises the box of all vertices (03001627/bdc89254... has 306 that no
        # face uses) to a unit diagonal.
        diagonal = np.linalg.norm(mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0))
        assert diagonal == pytest.approx(1.0, abs=1e-5), path


def test_real_annotations_every_file(real):
    folder = real / "s2c_completion" / "per_scene"
    scans = caoa.read_scan_annotations(str(folder))
    appearances = caoa.read_cad_appearances(str(real / "scan2cad" / "cad_appearances.json"))
    assert len(scans) == len(appearances) == 1505
    assert sum(sum(c.values()) for c in appearances.values()) == 14218
    derived = caoa.io.appearances_from_annotations(scans)
    assert derived == appearances  # Each scan's entry equals the counts of its per-scene file.
    models = [m for s in scans for m in s.aligned_models]
    assert len(models) == 14218
    assert sum(m.scannet_instance_id >= 0 for m in models) >= 11145


def test_real_poses_in_the_scan2cad_convention(real):
    folder = real / "s2c_completion" / "per_scene"
    path = next(folder.glob("*scene0000_00.json"))
    raw = json.loads(path.read_text())
    scan = caoa.io.read_s2c_scene(str(path))
    np.testing.assert_allclose(scan.world_from_scan.rotation, raw["trs"]["rotation"], atol=1e-12)
    for model, record in zip(scan.aligned_models, raw["aligned_models"]):
        t, q, s = (record["trs"][k] for k in ("translation", "rotation", "scale"))
        pose = caoa.Pose9(t, q, s)
        back = caoa.Pose9.from_matrix(pose.matrix())
        np.testing.assert_allclose(back.matrix(), pose.matrix(), atol=1e-9)
        np.testing.assert_allclose(model.world_from_cad.matrix(), pose.matrix(), atol=1e-12)
