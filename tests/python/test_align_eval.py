"""caoa.align and caoa.evaluate on the tiny world with the shipped weights: the per-object results
agree with the files the same job wrote, the score with `caoa eval`, the GIL is released."""
import json
import subprocess

import numpy as np
import pytest

import caoa


def test_align_returns_what_it_wrote(aligned):
    result = aligned["result"]
    assert not result.failures and len(result.scans) == 1
    scan = result.scans[0]
    assert scan.scan_id == "scene9000_00" and result["scene9000_00"].scan_id == scan.scan_id
    assert len(scan.objects) == result.objects_aligned > 0
    assert len(scan.skipped) == result.objects_skipped
    written = json.loads(open(scan.alignment_json).read())
    assert len(written["objects"]) == len(scan.objects)
    rows = caoa.read_prediction_csv(scan.predictions_csv)
    assert len(rows) == len(scan.objects)
    for obj, row in zip(scan.objects, rows):  # Row i of the CSV is object i.
        assert (row.catid_cad, row.id_cad) == (obj.catid_cad, obj.id_cad)
        np.testing.assert_allclose(row.pose.translation, obj.benchmark_pose.translation,
                                   rtol=1e-7, atol=1e-7)
        np.testing.assert_allclose(row.pose.scale, obj.benchmark_pose.scale, rtol=1e-7)
        assert isinstance(obj.symmetry, caoa.Symmetry)
        assert obj.completed.shape[1] == 3 and obj.completed.shape[0] > 0
        assert obj.completed.dtype == np.float32
        # The benchmark pose is scan_from_cad * T(-cad_center).
        np.testing.assert_allclose(obj.benchmark_pose.matrix(),
                                   obj.scan_from_cad.matrix_centered(obj.cad_center), atol=1e-6)
    assert set(scan.seconds) >= {"completion", "retrieval", "alignment", "total"}


def test_completion_points_are_a_view_of_the_result(aligned, tmp_path):
    obj = aligned["result"].scans[0].objects[0]
    points = obj.completed
    assert points.base is obj and not points.flags.owndata
    assert np.shares_memory(points, obj.completed)
    written = caoa.read_ply_point_cloud(
        str(aligned["out"] / "scans" / "scene9000_00" / "completed" /
            f"instance_{obj.instance_id}.ply"))
    np.testing.assert_allclose(written.points, points, atol=1e-6)


def test_gil_is_released_while_align_runs(aligned):
    # A pure-Python thread noted the time every 1000 loops while align ran. With the GIL held for
    # the call it could not run between the call's first and last few milliseconds; released, it
    # runs all along.
    start, end = aligned["call"]
    assert end - start > 0.3, "align too short for the check"
    inside = [t for t in aligned["spinner_times"] if start + 0.05 < t < end - 0.05]
    assert len(inside) >= 3, (start, end, len(aligned["spinner_times"]))
    assert max(inside) - min(inside) > 0.5 * (end - start - 0.1)


def test_evaluate_agrees_with_caoa_eval(aligned, world, caoa_binary, tmp_path):
    predictions = str(aligned["out"] / "predictions")
    result = caoa.evaluate(str(world["annotations"]), predictions,
                           output_json=str(tmp_path / "py.json"))
    subprocess.run([caoa_binary, "eval", "--annotations", str(world["annotations"]),
                    "--predictions", predictions, "--output-json", str(tmp_path / "cli.json")],
                   check=True, capture_output=True)
    assert (tmp_path / "py.json").read_text() == (tmp_path / "cli.json").read_text()
    cli = json.loads((tmp_path / "cli.json").read_text())
    assert result.total == 4 and 0 <= result.aligned <= result.total
    assert result.num_predictions == len(aligned["result"].scans[0].objects)
    assert result.instance_average == pytest.approx(result.aligned / result.total)
    assert sum(c["total"] for c in result.per_class.values()) == result.total
    assert (cli["aligned"], cli["instance_average"]) == (result.aligned, result.instance_average)
    assert "|" in result.table() and "|" in result.table(paper=True)
    # The same numbers from objects in memory, and stricter thresholds never align more.
    scans = caoa.read_scan_annotations(str(world["annotations"]))
    rows = caoa.io.read_prediction_folder(predictions)
    again = caoa.eval.evaluate_benchmark(scans, caoa.io.appearances_from_annotations(scans), rows)
    assert (again.aligned, again.total) == (result.aligned, result.total)
    strict = caoa.evaluate(str(world["annotations"]), predictions, max_translation=0.0,
                           max_rotation=0.0, max_scale=0.0)
    assert strict.aligned == 0


def test_alignment_errors_of_ground_truth_are_zero(world):
    scan = caoa.read_scan_annotations(str(world["annotations"]))[0]
    model = scan.aligned_models[0]
    pose = caoa.io.benchmark_pose_in_scan(scan.world_from_scan, model)
    errors = caoa.eval.compute_alignment_errors(pose, pose, model.sym)
    assert errors.translation_m == pytest.approx(0, abs=1e-9)
    assert errors.rotation_deg == pytest.approx(0, abs=1e-3)
    assert errors.passes() and not caoa.eval.compute_alignment_errors(
        caoa.Pose9(pose.translation + [0.5, 0, 0], pose.rotation, pose.scale), pose,
        model.sym).passes()


def test_simulate_world_report(world):
    report = world["report"]
    assert report["finalized"] and report["scans"] == 1
    assert [s["scene_id"] for s in report["scenes"]] == ["scene9000_00"]
    assert report["scenes"][0]["annotated_objects"] == 4
    assert (world["dir"] / "world.json").is_file()


def test_demo_world_options(work):
    # Generating the demo's room takes half a minute here (examples/align_demo.py does it); the
    # options are checked by DemoWorldOptions::Check() before anything is generated.
    with pytest.raises(caoa.InputError, match="--objects"):
        caoa.sim.simulate_demo_world(work=str(work / "demo"), objects=0)
    with pytest.raises(TypeError, match="unexpected keyword argument 'num_objects'"):
        caoa.sim.simulate_demo_world(work=str(work / "demo"), num_objects=3)
    assert not (work / "demo").exists()
