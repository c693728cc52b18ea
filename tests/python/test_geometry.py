"""caoa.geometry: Pose9 in the Scan2CAD convention (M = T * R * S, [qw, qx, qy, qz]), meshes."""
import pickle

import numpy as np
import pytest

import caoa


def quaternion_matrix(w, x, y, z):
    """The rotation matrix of a unit quaternion, written out here independently of caoa."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def random_pose(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return caoa.Pose9(rng.normal(size=3), q, rng.uniform(0.2, 3.0, size=3))


def test_matrix_is_t_r_s_with_wxyz_quaternions():
    pose = caoa.Pose9([1.0, -2.0, 0.5], [0.5, 0.5, 0.5, 0.5], [2.0, 3.0, 4.0])
    expected = np.eye(4)
    expected[:3, :3] = quaternion_matrix(0.5, 0.5, 0.5, 0.5) @ np.diag([2.0, 3.0, 4.0])
    expected[:3, 3] = [1.0, -2.0, 0.5]
    np.testing.assert_allclose(pose.matrix(), expected, atol=1e-12)
    np.testing.assert_allclose(pose.rotation, [0.5, 0.5, 0.5, 0.5])


def test_round_trip_through_the_matrix():
    rng = np.random.default_rng(7)
    for _ in range(100):
        pose = random_pose(rng)
        back = caoa.Pose9.from_matrix(pose.matrix())
        np.testing.assert_allclose(back.matrix(), pose.matrix(), atol=1e-9)
        np.testing.assert_allclose(back.translation, pose.translation, atol=1e-12)
        np.testing.assert_allclose(back.scale, pose.scale, rtol=1e-9)
        # q and -q are one rotation.
        assert abs(abs(np.dot(back.rotation, pose.rotation)) - 1.0) < 1e-9


def test_matrix_centered_is_the_benchmark_convention():
    rng = np.random.default_rng(3)
    pose = random_pose(rng)
    center = np.array([0.1, -0.2, 0.3])
    shift = np.eye(4)
    shift[:3, 3] = -center
    np.testing.assert_allclose(pose.matrix_centered(center), pose.matrix() @ shift, atol=1e-12)
    row = caoa.io.benchmark_pose_from_scan_from_cad(pose.matrix(), center)
    np.testing.assert_allclose(row.matrix(), pose.matrix() @ shift, atol=1e-9)


def test_apply_inverse_compose_and_rotation_error():
    rng = np.random.default_rng(5)
    a, b = random_pose(rng), random_pose(rng)
    points = rng.normal(size=(20, 3)).astype(np.float32)
    mapped = a.apply(points)
    assert mapped.dtype == np.float32 and mapped.shape == (20, 3)
    homogeneous = np.c_[points, np.ones(20)] @ a.matrix().T
    np.testing.assert_allclose(mapped, homogeneous[:, :3], rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(a.inverse_matrix() @ a.matrix(), np.eye(4), atol=1e-9)
    # Exact when the left pose's scale is uniform (no shear in R_a s R_b S_b).
    uniform = caoa.Pose9(a.translation, a.rotation, [1.5, 1.5, 1.5])
    composed = caoa.geometry.compose(uniform.matrix(), b.matrix())
    np.testing.assert_allclose(composed.matrix(), uniform.matrix() @ b.matrix(), atol=1e-9)
    turn = caoa.Pose9([0, 0, 0], [np.cos(np.pi / 8), 0, np.sin(np.pi / 8), 0])  # 45 deg about Y
    assert caoa.geometry.rotation_error_degrees([1, 0, 0, 0], turn.rotation) == pytest.approx(45)


def test_pickle_and_zero_quaternion():
    pose = caoa.Pose9([1, 2, 3], [0.0, 1.0, 0.0, 0.0], [1, 2, 1])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(pose)).matrix(), pose.matrix())
    with pytest.raises(caoa.Error):
        caoa.Pose9([0, 0, 0], [0, 0, 0, 0])


def test_mesh_arrays_are_views_of_the_mesh():
    mesh = caoa.TriangleMesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]])
    vertices = mesh.vertices
    assert vertices.dtype == np.float32 and vertices.shape == (3, 3)
    assert mesh.faces.dtype == np.int32 and mesh.faces.tolist() == [[0, 1, 2]]
    assert vertices.base is mesh and not vertices.flags.owndata
    assert np.shares_memory(vertices, mesh.vertices)
    vertices[1, 0] = 2.0  # A write through the view changes the mesh.
    assert mesh.surface_area() == pytest.approx(1.0)
    assert mesh.vertex_colors.shape == (0, 3)
    with pytest.raises(caoa.Error):
        caoa.TriangleMesh(np.zeros((3, 3)), [[0, 1, 5]])
    with pytest.raises(ValueError):
        caoa.TriangleMesh(np.zeros((3, 2)), [[0, 1, 2]])
