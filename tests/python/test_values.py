"""Values as NumPy arrays: round trips, views without copies, arrays handed in checked like files."""
import gc

import numpy as np
import pytest

import patina
from conftest import ROOT

TETRA_V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float64)
TETRA_F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)


def address(a):
    return a.__array_interface__["data"][0]


def test_a_mesh_round_trips_its_arrays():
    colors = np.linspace(0, 1, 12).reshape(4, 3)
    uvs = np.random.default_rng(1).random((4, 3, 2))
    m = patina.mesh(TETRA_V * 0.3 + 0.1, TETRA_F, vertex_colors=colors, corner_uvs=uvs)
    assert m.type == "TriMesh"
    assert m.vertices.dtype == np.float64 and m.vertices.shape == (4, 3)
    assert m.faces.dtype == np.int32 and m.faces.shape == (4, 3)
    assert m.vertices.tobytes() == (TETRA_V * 0.3 + 0.1).tobytes()
    assert np.array_equal(m.faces, TETRA_F)
    assert m.vertex_colors.tobytes() == colors.tobytes()
    assert m.corner_uvs.shape == (4, 3, 2) and m.corner_uvs.tobytes() == uvs.tobytes()
    normals = m.face_normals
    assert np.allclose(np.linalg.norm(normals, axis=1), 1)
    assert np.allclose(normals[3], np.ones(3) / np.sqrt(3))  # the slanted face, outward


def test_a_mesh_file_round_trips_through_python(small_run):
    loaded = small_run["load.mesh"]
    again = patina.mesh(loaded.vertices, loaded.faces)
    assert again.vertices.tobytes() == loaded.vertices.tobytes()
    assert again.faces.tobytes() == loaded.faces.tobytes()
    assert again.face_normals.tobytes() == loaded.face_normals.tobytes()


def test_views_share_the_cpp_storage_and_keep_it_alive(small_run):
    m = small_run["load.mesh"]
    v = m.vertices
    assert not v.flags.writeable and v.base is m
    assert address(v) == m._storage_address("vertices") == address(m.vertices)
    assert address(m.face_normals) == m._storage_address("face_normals")
    with pytest.raises(ValueError):
        v[0, 0] = 1.0
    # faces come from OpenMesh's half-edges: a fresh, writable copy each time
    assert m.faces.flags.owndata and address(m.faces) != address(m.faces)
    labels = small_run["pn.partition"].labels
    assert labels.dtype == np.int32 and address(labels) == labels.base._storage_address("labels")
    sn = small_run["quads"].shape_numbers
    assert address(sn) == sn.base._storage_address("shape_numbers")
    # the array outlives every Python name of its value
    mesh = patina.mesh(TETRA_V, TETRA_F)
    view = mesh.vertices
    del mesh
    gc.collect()
    assert view.tobytes() == TETRA_V.tobytes()


def test_images_are_views_too():
    px = np.random.default_rng(2).random((5, 7, 3)).astype(np.float32)
    im = patina.image(px)
    assert im.pixels.shape == (5, 7, 3) and im.pixels.tobytes() == px.tobytes()
    assert address(im.pixels) == im._storage_address("pixels") and not im.pixels.flags.writeable
    assert np.array_equal(patina.image((px * 255).astype(np.uint8)).pixels, (px * 255).astype(np.uint8) / np.float32(255))


def reader_message(tmp, name, data):
    """What load-mesh says about a file (the part after the file name)."""
    path = tmp / name
    path.write_bytes(data)
    with pytest.raises(patina.InvalidInput) as err:
        patina.nodes.load_mesh(path)
    msg = str(err.value)
    assert msg.startswith(name + ": "), msg
    return msg[len(name) + 2:]


def binary_ply(v, f):
    """A binary PLY of doubles and int ids: values reach the mesh checks as they are (a text
    file's 'nan' token is refused earlier, at its line)."""
    head = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\nproperty double y\n"
            "property double z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
            % (len(v), len(f))).encode()
    faces = b"".join(bytes([len(t)]) + np.asarray(t, dtype="<i4").tobytes() for t in f)
    return head + np.asarray(v, dtype="<f8").tobytes() + faces


def test_bad_arrays_are_refused_with_the_readers_messages(workdir):
    bad_v = TETRA_V.copy()
    bad_v[2, 1] = np.nan
    with pytest.raises(patina.InvalidInput) as err:
        patina.mesh(bad_v, TETRA_F, name="arrays")
    assert str(err.value) == "arrays: " + reader_message(workdir, "nan.ply", binary_ply(bad_v, TETRA_F))
    assert "vertex 2 has a non-finite coordinate" in str(err.value)

    bad_f = TETRA_F.copy()
    bad_f[1, 2] = 7
    with pytest.raises(patina.InvalidInput) as err:
        patina.mesh(TETRA_V, bad_f, name="arrays")
    assert str(err.value) == "arrays: " + reader_message(workdir, "index.ply", binary_ply(TETRA_V, bad_f))
    assert "face 1 refers to vertex 7" in str(err.value)

    # a degenerate face: the same check as files, and repair drops it as for files
    deg = np.vstack([TETRA_F, [[1, 1, 2]]])
    with pytest.raises(patina.InvalidInput) as err:
        patina.mesh(TETRA_V, deg, name="arrays")
    assert str(err.value) == "arrays: " + reader_message(workdir, "deg.ply", binary_ply(TETRA_V, deg))
    assert patina.mesh(TETRA_V, deg, repair=True).faces.shape == (4, 3)


def test_wrong_shapes_and_types_name_the_argument():
    with pytest.raises(ValueError, match=r"patina.mesh: vertices must have shape \(n, 3\), got \(4, 2\)"):
        patina.mesh(TETRA_V[:, :2], TETRA_F)
    with pytest.raises(ValueError, match=r"faces must have shape \(m, 3\)"):
        patina.mesh(TETRA_V, TETRA_F[:, :2])
    with pytest.raises(TypeError, match=r"faces must hold integer vertex ids"):
        patina.mesh(TETRA_V, TETRA_F.astype(float))
    with pytest.raises(patina.InvalidInput, match=r"refers to vertex 5000000000"):
        patina.mesh(TETRA_V, np.array([[0, 1, 5_000_000_000]]))
    with pytest.raises(patina.InvalidInput, match=r"channel 0 is 1.5"):
        patina.image(np.full((2, 2, 3), 1.5))
    with pytest.raises(ValueError, match=r"1, 3 or 4 channels, got 2"):
        patina.image(np.zeros((2, 2, 2)))


def test_partitions_and_fields_from_arrays_are_checked(small_run):
    mesh = small_run["load.mesh"]
    pn = small_run["pn.partition"]
    again = patina.partition(mesh, pn.labels)
    assert np.array_equal(again.labels, pn.labels) and again.num_regions == pn.num_regions
    for k in ("normal", "center", "area", "faces"):
        assert np.allclose(again.regions[k], pn.regions[k]), k
    with pytest.raises(patina.InvalidInput, match="partition labels 3 faces"):
        patina.partition(mesh, np.zeros(3, dtype=np.int32))
    labels = np.array(pn.labels)
    labels[5] = -1
    with pytest.raises(patina.InvalidInput, match=r"face 5 has label -1"):
        patina.partition(mesh, labels)
    with pytest.raises(patina.InvalidInput, match=r"vectors for a mesh of"):
        patina.face_field(mesh, np.zeros((2, 3)))
    nf = small_run["normals.normals"]
    assert patina.face_field(mesh, nf.values).values.tobytes() == nf.values.tobytes()


def test_constraints_from_curves_use_the_constraint_files_checks(small_run):
    mesh = small_run["load.mesh"]
    n = mesh.vertices.shape[0]
    c = patina.constraints(mesh, [{"vertices": mesh.faces[0].tolist()}])
    assert c.edges.shape[1] == 2 and c.edges.shape[0] >= 2
    with pytest.raises(patina.InvalidInput, match=r"vertex id %d outside \[0, " % (n + 3)):
        patina.constraints(mesh, [{"vertices": [0, n + 3]}])


def test_an_edited_atlas_image_goes_back_through_apply_atlas(small_run):
    atlas = patina.nodes.atlas(small_run["load.mesh"], small_run["pn.partition"], width=128, height=128)
    assert atlas.image.shape == (128, 128, atlas.image.shape[2]) and atlas.image.dtype == np.float32
    assert atlas.corner_uvs.shape == (len(atlas.faces), 3, 2)
    assert address(atlas.image) == atlas._storage_address("image")
    # the image unchanged: written to a file (16-bit TIFF), read back by apply-atlas, no chart changed
    same = patina.nodes.apply_atlas(atlas, patina.image(atlas.image))
    assert same["changes"]["charts_changed"] == 0, same["changes"]
    edited = np.array(atlas.image)
    edited[:, :, 0] = 1.0
    changed = patina.nodes.apply_atlas(atlas, patina.image(edited))["changes"]
    assert changed["charts_changed"] > 0


def test_the_fields_of_the_shape_paths_values_agree_with_each_other(small_run):
    mesh, pn, quads = small_run["load.mesh"], small_run["pn.partition"], small_run["quads"]
    nf = len(mesh.faces)
    assert pn.labels.shape == (nf,) and pn.labels.max() == pn.num_regions - 1
    assert pn.regions["faces"].sum() == nf and np.array_equal(pn.regions["faces"], np.bincount(pn.labels))
    assert np.allclose(pn.regions["area"].sum(), 0.5 * np.linalg.norm(np.cross(
        mesh.vertices[mesh.faces[:, 1]] - mesh.vertices[mesh.faces[:, 0]],
        mesh.vertices[mesh.faces[:, 2]] - mesh.vertices[mesh.faces[:, 0]]), axis=1).sum())
    assert quads.faces.shape[1] == 4 and quads.faces.max() == len(quads.points) - 1
    assert quads.shape_numbers.shape == (len(quads.faces),) and np.all(quads.shape_numbers >= 1)
    # each quad edge counted once per side: the valences add up to twice the edges
    edges = {tuple(sorted((q[k], q[(k + 1) % 4]))) for q in quads.faces.tolist() for k in range(4)}
    assert quads.valences.sum() == 2 * len(edges)
    surface, finest = small_run["surface.surface"], small_run["surface.finest"]
    levels = surface.levels
    # M_H0 keeps its connectivity; its control points are fitted to the scan
    assert len(levels) == 2 and np.array_equal(levels[0]["faces"], quads.faces)
    assert levels[0]["points"].shape == quads.points.shape
    assert len(surface.details[1]) == len(levels[1]["points"]) and len(surface.details[0]) == 0
    assert np.array_equal(finest.vertices, levels[-1]["points"])
    assert len(finest.faces) == 2 * len(levels[-1]["faces"])
    coarse = small_run["coarse"]
    assert len(coarse.faces) == len(coarse.face_region)
    assert np.array_equal(mesh.vertices[coarse.point_input_vertex], coarse.points)
    features = small_run["features"]
    assert features.edges.shape[1] == 2 and np.all(features.edges[:, 0] < features.edges[:, 1])
    err = small_run["metrics.error"]
    assert len(err.error) == len(err.points) and err.normalizer > 0
