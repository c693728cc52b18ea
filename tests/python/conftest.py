"""Fixtures of the Python tests: the module of this build, the caoa binary, a tiny simulated world
aligned once per session (with a thread spinning beside the call, for the GIL test), the real data.

Run them with the module of a build tree on the path, as CTest does (caoa_python_test):
    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""
import os
import pathlib
import subprocess
import threading
import time

import pytest

import caoa

REPO = pathlib.Path(__file__).resolve().parents[2]


def real_data_dir():
    """../shared/data/real beside the checkout (or $CAOA_REAL_DATA), as the C++ tests find it."""
    env = os.environ.get("CAOA_REAL_DATA")
    if env:
        return pathlib.Path(env) if pathlib.Path(env).is_dir() else None
    candidate = REPO.parent / "shared" / "data" / "real"
    return candidate if (candidate / "scannet").is_dir() else None


@pytest.fixture(scope="session")
def real():
    path = real_data_dir()
    if path is None:
        pytest.skip("real fixture data not found (../shared/data/real or $CAOA_REAL_DATA); skipping")
    return path


@pytest.fixture(scope="session")
def caoa_binary():
    """The caoa binary of this build ($CAOA_BINARY, set by CTest, or build/caoa)."""
    path = pathlib.Path(os.environ.get("CAOA_BINARY", REPO / "build" / "caoa"))
    if not path.is_file():
        pytest.skip(f"caoa binary not found at {path} (set $CAOA_BINARY)")
    return str(path)


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("caoa_python")


@pytest.fixture(scope="session")
def world(work):
    """One scene of the tiny world (4 annotated objects, 24 frames), simulated from Python."""
    out = work / "world"
    report = caoa.simulate_world(str(out), world="tiny", scenes=1, objects=4, frames=24,
                                 pictures=0)
    return {"dir": out, "report": report, "scan": out / "scans" / "scene9000_00",
            "library": out / "shapenet",
            "annotations": out / "scan2cad" / "full_annotations.json"}


class Spinner:
    """A pure-Python thread that notes the time every 1000 loops (it runs only with the GIL)."""

    def __init__(self):
        self.times = []
        self._stop = False
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        count = 0
        while not self._stop:
            count += 1
            if count % 1000 == 0:
                self.times.append(time.perf_counter())

    def __enter__(self):
        self._thread.start()
        time.sleep(0.05)
        return self

    def __exit__(self, *args):
        self._stop = True
        self._thread.join()


@pytest.fixture(scope="session")
def aligned(world, work):
    """caoa.align on the tiny world's scan with the shipped weights, once; a thread counts beside
    the call: how far it got while align ran is the GIL test's evidence."""
    out = work / "align"
    with Spinner() as spinner:
        start = time.perf_counter()
        result = caoa.align(str(world["scan"]), str(world["library"]), str(out), threads=1,
                            quiet=True, no_render=True)
        end = time.perf_counter()
    return {"result": result, "out": out, "call": (start, end), "spinner_times": spinner.times}


@pytest.fixture(scope="session")
def dataset(world, work, caoa_binary):
    """The tiny world's S2C-Completion dataset, built by the caoa binary."""
    out = work / "dataset"
    subprocess.run([caoa_binary, "dataset", "s2c", "--world", str(world["dir"]), "--out",
                    str(out), "--name", "tiny", "--target-points", "512"],
                   check=True, capture_output=True)
    return {"dir": out, "name": "tiny"}
