"""caoa.io on files of the tiny world: PLY, OBJ, ScanNet scenes, Scan2CAD annotations, prediction
CSVs, compared with what the C++ side wrote and with the files' own headers."""
import json

import numpy as np
import pytest

import caoa


def ply_header_counts(path):
    counts = {}
    with open(path, "rb") as f:
        for line in f:
            line = line.decode("ascii").strip()
            if line.startswith("element"):
                _, name, count = line.split()
                counts[name] = int(count)
            if line == "end_header":
                return counts


def test_scannet_scene_matches_its_files(world):
    scan = world["scan"]
    scene = caoa.read_scannet_scene(str(scan))
    counts = ply_header_counts(scan / "scene9000_00_vh_clean_2.ply")
    assert scene.scene_id == "scene9000_00"
    assert scene.mesh.num_vertices == counts["vertex"] and scene.mesh.num_faces >= counts["face"]
    assert scene.mesh.vertices.base is scene.mesh  # A view of the scene's own mesh.
    segs = json.loads((scan / "scene9000_00_vh_clean_2.0.010000.segs.json").read_text())
    np.testing.assert_array_equal(scene.seg_indices, segs["segIndices"])
    aggregation = json.loads((scan / "scene9000_00.aggregation.json").read_text())
    assert [g.label for g in scene.seg_groups] == [g["label"] for g in aggregation["segGroups"]]
    assert len(scene.instances) == len(aggregation["segGroups"])
    for instance in scene.instances:
        assert np.all(scene.vertex_instance[instance.vertices] >= 0)
    assert scene.meta.axis_alignment is not None and scene.meta.axis_alignment.shape == (4, 4)


def test_ply_obj_round_trips(world, tmp_path):
    mesh, attributes = caoa.read_ply_mesh(
        str(world["scan"] / "scene9000_00_vh_clean_2.ply"), attributes=True)
    assert mesh.vertex_colors.shape == mesh.vertices.shape
    assert all(a.shape == (mesh.num_vertices,) for a in attributes.values())
    caoa.io.write_ply_mesh(str(tmp_path / "m.ply"), mesh)
    again = caoa.read_ply_mesh(str(tmp_path / "m.ply"))
    np.testing.assert_array_equal(again.vertices, mesh.vertices)
    np.testing.assert_array_equal(again.faces, mesh.faces)
    cloud = caoa.read_ply_point_cloud(str(tmp_path / "m.ply"))
    np.testing.assert_array_equal(cloud.points, mesh.vertices)
    obj_path = next(world["library"].glob("*/*/models/model_normalized.obj"))
    obj = caoa.read_obj(str(obj_path))
    v_lines = sum(1 for line in open(obj_path) if line.startswith("v "))
    assert obj.num_vertices == v_lines and obj.num_faces > 0
    caoa.io.write_obj(str(tmp_path / "m.obj"), obj)
    np.testing.assert_allclose(caoa.read_obj(str(tmp_path / "m.obj")).vertices, obj.vertices,
                               rtol=1e-6, atol=1e-7)


def test_annotations_and_appearances(world):
    scans = caoa.read_scan_annotations(str(world["annotations"]))
    raw = json.loads(world["annotations"].read_text())
    assert [s.id_scan for s in scans] == [r["id_scan"] for r in raw]
    for scan, record in zip(scans, raw):
        np.testing.assert_allclose(scan.world_from_scan.rotation, record["trs"]["rotation"],
                                   atol=1e-9)
        for model, m in zip(scan.aligned_models, record["aligned_models"]):
            assert model.key == m["catid_cad"] + "_" + m["id_cad"]
            np.testing.assert_allclose(model.world_from_cad.translation, m["trs"]["translation"])
            np.testing.assert_allclose(model.bbox, m["bbox"])
            assert model.sym == caoa.Symmetry.parse(m["sym"]) and model.sym.label == m["sym"]
    appearances = caoa.read_cad_appearances(str(world["dir"] / "scan2cad" / "cad_appearances.json"))
    assert appearances == caoa.io.appearances_from_annotations(scans)
    per_scene = caoa.io.read_s2c_scene(
        str(world["dir"] / "s2c_completion" / "per_scene" / "s2c_v2_completion_scene9000_00.json"))
    assert [m.scannet_instance_id for m in per_scene.aligned_models] == \
        [m.get("scannet_instance_id", -1)
         for m in json.loads((world["dir"] / "s2c_completion" / "per_scene" /
                              "s2c_v2_completion_scene9000_00.json").read_text())["aligned_models"]]


def test_benchmark_pose_in_scan_is_the_scan2cad_formula(world):
    scan = caoa.read_scan_annotations(str(world["annotations"]))[0]
    for model in scan.aligned_models:
        shift = np.eye(4)
        shift[:3, 3] = -model.center
        expected = np.linalg.inv(scan.world_from_scan.matrix()) @ model.world_from_cad.matrix() \
            @ shift
        pose = caoa.io.benchmark_pose_in_scan(scan.world_from_scan, model)
        np.testing.assert_allclose(pose.matrix(), expected, atol=1e-9)


def test_ground_truth_csv_written_by_the_binary(world, caoa_binary, tmp_path):
    import subprocess
    subprocess.run([caoa_binary, "gt-to-csv", "--annotations", str(world["annotations"]), "--out",
                    str(tmp_path)], check=True, capture_output=True)
    rows = caoa.read_prediction_csv(str(tmp_path / "scene9000_00.csv"))
    expected = caoa.eval.ground_truth_as_predictions(
        caoa.read_scan_annotations(str(world["annotations"]))[0])
    assert [r.catid_cad + r.id_cad for r in rows] == [r.catid_cad + r.id_cad for r in expected]
    array = caoa.io.prediction_array(rows)
    assert array.shape == (len(rows), 10) and array.dtype == np.float64
    np.testing.assert_allclose(array, caoa.io.prediction_array(expected), rtol=1e-7, atol=1e-8)
    # The lenient reader sees the header row as the public evaluator does.
    lenient = caoa.io.read_prediction_rows(str(tmp_path / "scene9000_00.csv"))
    assert lenient[0].header and len(lenient) == len(rows) + 1
    caoa.io.write_prediction_csv(str(tmp_path / "again.csv"), rows)
    assert (tmp_path / "again.csv").read_text() == (tmp_path / "scene9000_00.csv").read_text()


def test_paths_may_be_pathlib_paths(world, tmp_path):
    scene = caoa.read_scannet_scene(world["scan"])  # A pathlib.Path, as open() takes.
    assert scene.scene_id == "scene9000_00"
    assert len(caoa.read_scan_annotations(world["annotations"])) == 1
    caoa.io.write_ply_mesh(tmp_path / "m.ply", scene.mesh)
    assert caoa.read_ply_mesh(tmp_path / "m.ply").num_vertices == scene.mesh.num_vertices
    with pytest.raises(TypeError):
        caoa.read_ply_mesh(b"/bytes/are/not/paths.ply")
