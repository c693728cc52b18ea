"""Errors: caoa.InputError (a ValueError) names the file like the CLI; keyword options are the
CLI's, checked the same way; unknown ones are a TypeError."""
import subprocess

import pytest

import caoa


def test_input_error_names_the_file(tmp_path):
    broken = tmp_path / "broken.ply"
    broken.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(caoa.InputError) as error:
        caoa.read_ply_mesh(str(broken))
    assert isinstance(error.value, ValueError) and isinstance(error.value, caoa.Error)
    assert error.value.path == str(broken)
    assert str(error.value) == f"{broken}: {error.value.reason}"
    for reader in (caoa.read_obj, caoa.read_scan_annotations, caoa.read_prediction_csv,
                   caoa.read_cad_appearances):
        with pytest.raises(caoa.InputError, match=str(tmp_path / "absent")):
            reader(str(tmp_path / "absent"))


def test_same_message_as_the_cli(world, caoa_binary, tmp_path):
    with pytest.raises(caoa.InputError) as error:
        caoa.evaluate(str(world["annotations"]), str(tmp_path), max_rotation=-1.0)
    cli = subprocess.run([caoa_binary, "eval", "--annotations", str(world["annotations"]),
                          "--predictions", str(tmp_path), "--max-rotation", "-1"],
                         capture_output=True, text=True)
    assert cli.returncode == 2
    assert str(error.value) in cli.stderr + cli.stdout
    assert error.value.path == "--max-rotation"


def test_align_options(world, tmp_path):
    scan, library = str(world["scan"]), str(world["library"])
    with pytest.raises(TypeError, match="unexpected keyword argument 'no_such_flag'"):
        caoa.align(scan, library, str(tmp_path), no_such_flag=True)
    with pytest.raises(TypeError, match="fit_candidates"):
        caoa.align(scan, library, str(tmp_path), fit_candidates="three")
    with pytest.raises(caoa.InputError, match="no_such_library"):
        caoa.align(scan, str(tmp_path / "no_such_library"), str(tmp_path))
    with pytest.raises(caoa.InputError):
        caoa.align(scan, library, str(tmp_path), method="icp")
    with pytest.raises(caoa.InputError, match="--max-scan-vertices"):
        caoa.align(scan, library, str(tmp_path), max_scan_vertices=0)
    with pytest.raises(caoa.InputError, match="no_such_models"):  # pathlib.Path keywords too.
        caoa.align(world["scan"], world["library"], tmp_path, models=tmp_path / "no_such_models")
    with pytest.raises(TypeError, match="unexpected keyword argument 'scene'"):
        caoa.simulate_world(str(tmp_path), scene=3)
