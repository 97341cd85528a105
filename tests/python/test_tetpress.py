# The Python module (build/python): the same meshes as the command line, arrays in and out,
# several levels, keywords, errors, the GIL released while meshing. Run by ctest with pytest.
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import tetpress

SOURCE = os.environ.get("TETPRESS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DATA = os.environ.get("TETPRESS_DATA_DIR", os.path.join(SOURCE, "..", "shared", "data"))
BINARY = os.environ.get("TETPRESS_BINARY", os.path.join(SOURCE, "build", "apps", "tetpress", "tetpress"))
SPOT = os.path.join(SOURCE, "examples", "spot.obj")
SALTDOME = os.path.join(DATA, "multi", "saltdome", "saltdome.msh")


def read_obj(path):
    vertices, triangles = [], []
    with open(path) as lines:
        for line in lines:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                corners = [int(p.split("/")[0]) - 1 for p in parts[1:]]
                for k in range(1, len(corners) - 1):
                    triangles.append([corners[0], corners[k], corners[k + 1]])
    return np.array(vertices), np.array(triangles)


def cube(half, regions):
    """The 12 triangles of the cube [-half, half]^3, normals out, and their region pairs."""
    v = np.array([[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)], dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    t = []
    for a, b, c, d in quads:
        t += [[a, b, c], [a, c, d]]
    return v, np.array(t), np.array([regions] * len(t))


def run_cli(*arguments):
    subprocess.run([BINARY, *arguments, "-q"], check=True)


def test_mesh_file_writes_the_cli_mesh(tmp_path):
    mesh = tetpress.mesh_file(SPOT, max_level=11)
    assert mesh.points.dtype == np.float64 and mesh.points.shape[1] == 3
    assert mesh.tets.shape == (mesh.report["quality"]["tets"], 4) and np.issubdtype(mesh.tets.dtype, np.integer)
    assert mesh.regions.dtype == np.int32 and mesh.regions.shape == (len(mesh.tets),)
    assert mesh.region_names == {1: "spot"}
    assert mesh.report["quality"]["inverted"] == 0 and mesh.report["fidelity"]["measured"]
    mesh.write(tmp_path / "python.msh")
    run_cli(SPOT, "-o", str(tmp_path / "cli.msh"), "-l", "11")
    assert (tmp_path / "python.msh").read_bytes() == (tmp_path / "cli.msh").read_bytes()


def test_arrays_give_the_mesh_of_the_file(tmp_path):
    vertices, triangles = read_obj(SPOT)
    from_arrays = tetpress.mesh(vertices, triangles, max_level=10, region_names={1: "spot"})
    from_file = tetpress.mesh_file(SPOT, max_level=10)
    assert np.array_equal(from_arrays.points, from_file.points)
    assert np.array_equal(from_arrays.tets, from_file.tets)
    assert np.array_equal(from_arrays.regions, from_file.regions)
    # Every tet positively oriented.
    p = from_arrays.points[from_arrays.tets]
    volume6 = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    assert (volume6 > 0).all()


def test_region_pairs_give_several_regions():
    outer_v, outer_t, outer_r = cube(1.0, [1, 0])
    inner_v, inner_t, inner_r = cube(0.4, [2, 1])
    vertices = np.vstack([outer_v, inner_v])
    triangles = np.vstack([outer_t, inner_t + len(outer_v)])
    regions = np.vstack([outer_r, inner_r])
    mesh = tetpress.mesh(vertices, triangles, regions, edge_length="4%", region_names={1: "shell", 2: "core"})
    assert set(np.unique(mesh.regions)) == {1, 2}
    assert mesh.region_names == {1: "shell", 2: "core"}
    volumes = {r["name"]: r["volume"] for r in mesh.report["quality"]["regions"]}
    assert volumes["core"] == pytest.approx(0.8 ** 3, rel=0.02)
    assert volumes["shell"] == pytest.approx(8.0 - 0.8 ** 3, rel=0.02)
    with pytest.raises(ValueError, match="regions: row 0"):
        tetpress.mesh(vertices, triangles, np.zeros_like(regions))


def test_several_levels_are_the_separate_meshes():
    meshes = tetpress.mesh_file(SPOT, max_level=[10, 8])
    assert [m.report["options"]["max_level"] for m in meshes] == [8, 10]
    for mesh in meshes:
        alone = tetpress.mesh_file(SPOT, max_level=mesh.report["options"]["max_level"])
        assert np.array_equal(mesh.points, alone.points) and np.array_equal(mesh.tets, alone.tets)
    assert len(meshes[1].tets) > len(meshes[0].tets)


def test_keywords_of_the_cli():
    mesh = tetpress.mesh_file(SALTDOME, edge_length="4%", region_edge={"salt": "2%"}, finish=False)
    assert mesh.report["options"]["region_edges"][0]["name"] == "salt"
    assert not mesh.report["improve"]["run"]
    loose = tetpress.mesh_file(SPOT, tolerance="2%")
    assert loose.report["options"]["tolerance"] > 0
    assert loose.report["fidelity"]["within_tolerance"] is not None
    grid = tetpress.mesh_file(SPOT, max_level=8, stop_after="grid", focus_levels=0)
    assert set(grid.region_names.values()) == {"inside", "crossing", "outside"}
    assert grid.report["options"]["focus_levels"] == 0
    plain = tetpress.mesh_file(SPOT, max_level=10, polish=False)
    assert plain.report["improve"]["polish_target_deg"] == 0
    assert tetpress.mesh_file(SPOT, max_level=10).report["improve"]["polish_target_deg"] == 28.5
    with pytest.raises(TypeError, match="unknown option 'no_such_option'"):
        tetpress.mesh_file(SPOT, no_such_option=1)


def test_bad_input_raises_value_error_with_the_cli_message(tmp_path):
    with pytest.raises(ValueError, match="cannot open"):
        tetpress.mesh_file(tmp_path / "missing.obj")
    with pytest.raises(ValueError, match="--edge-length abc"):
        tetpress.mesh_file(SPOT, edge_length="abc")
    vertices, triangles, _ = cube(1.0, [1, 0])
    with pytest.raises(ValueError, match="allow-open"):
        tetpress.mesh(vertices, triangles[1:])
    with pytest.raises(ValueError, match="shape"):
        tetpress.mesh(vertices[:, :2], triangles)
    with pytest.raises(ValueError, match="refers to vertex 99"):
        tetpress.mesh(vertices, np.vstack([triangles, [[0, 1, 99]]]))
    with pytest.raises(ValueError, match="output format"):
        tetpress.mesh_file(SPOT, max_level=6, stop_after="grid").write(tmp_path / "mesh.xyz")
    assert not (tmp_path / "mesh.xyz").exists()


def test_formats_and_meshio(tmp_path):
    meshio = pytest.importorskip("meshio")
    mesh = tetpress.mesh_file(SPOT, max_level=9)
    for name in ("m.vtu", "m.mesh", "m.msh"):
        mesh.write(tmp_path / name)
        back = meshio.read(tmp_path / name)
        assert len(back.cells_dict["tetra"]) == len(mesh.tets)
    converted = mesh.to_meshio()
    assert np.array_equal(converted.cells_dict["tetra"], mesh.tets)
    assert np.array_equal(converted.cell_data["region"][0], mesh.regions)


def test_meshing_releases_the_gil():
    done = threading.Event()
    result = {}

    def work():
        result["mesh"] = tetpress.mesh_file(SPOT, max_level=11, threads=1)
        done.set()

    worker = threading.Thread(target=work)
    start = time.perf_counter()
    worker.start()
    ticks = 0
    while not done.is_set():
        # Pure Python work: it only advances while the worker does not hold the GIL.
        sum(range(2000))
        ticks += 1
    worker.join()
    elapsed = time.perf_counter() - start
    assert result["mesh"].report["quality"]["tets"] > 0
    assert elapsed > 0.5 and ticks > 1000, (elapsed, ticks)


def test_picture(tmp_path):
    mesh = tetpress.mesh_file(SPOT, max_level=9)
    mesh.picture(tmp_path / "spot.png", title="spot")
    assert (tmp_path / "spot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    mesh.picture(tmp_path / "spot.svg", cut="y=0.0")
    assert b"<svg" in (tmp_path / "spot.svg").read_bytes()[:400]
    with pytest.raises(ValueError, match="expected x, y or z"):
        mesh.picture(tmp_path / "bad.png", cut="w")
    with pytest.raises(ValueError, match="bad.gif"):
        mesh.picture(tmp_path / "bad.gif")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spot.png", "spot.svg"]
