"""tetpress: tetrahedral meshes of single- and multi-region boundary models.

The mesher of the ``tetpress`` command line (physical compression of an adaptive bisection
grid onto the boundary), with numpy arrays in and out::

    import tetpress
    mesh = tetpress.mesh_file("spot.obj", edge_length="1%")
    print(mesh.tets.shape, mesh.report["quality"]["min_dihedral_deg"])
    mesh.write("spot.msh")

Every meshing option of the command line is a keyword, named as its long option:
``edge_length`` ("1%" or 0.01, or a list for several resolutions), ``max_level`` (an int or a
list), ``min_level``, ``tolerance``, ``region_edge`` ({"salt": "0.5%"} or ["salt=0.5%"]),
``coarse_cell``, ``feature_levels``, ``focus_levels``, ``stop_after``, ``allow_open``,
``allow_self_intersections``, ``finish`` (False: the CLI's --no-finish), ``polish`` (False:
--no-polish). A bad input raises
ValueError with the command line's message; an internal failure raises RuntimeError.
"""

import json
import os

from . import _tetpress

__all__ = ["Mesh", "mesh", "mesh_file", "set_log_level"]

set_log_level = _tetpress.set_log_level


class _DefaultEdge(str):
    """The default edge length, "1%": not passed on, so that the command line's default holds
    (1% of the diagonal, or the tolerance when one is given)."""


_DEFAULT_EDGE = _DefaultEdge("1%")


class Mesh:
    """A labelled tetrahedral mesh.

    points: (N, 3) float64; tets: (T, 4) int64, positively oriented; regions: (T,) int32,
    the region id of each tet; region_names: {id: name}; cell_data: {name: (T,) int32} (the
    grid level of each tet); report: the JSON report of the command line as a dict.
    """

    def __init__(self, points, tets, regions, region_names, report, cell_data=None):
        self.points = points
        self.tets = tets
        self.regions = regions
        self.region_names = dict(region_names)
        self.report = report
        self.cell_data = dict(cell_data or {})

    def __repr__(self):
        quality = self.report.get("quality", {}) if self.report else {}
        angles = ""
        if "min_dihedral_deg" in quality:
            angles = ", dihedral %.1f..%.1f deg" % (quality["min_dihedral_deg"], quality["max_dihedral_deg"])
        return "<tetpress.Mesh %d points, %d tets, %d regions%s>" % (
            len(self.points), len(self.tets), len(set(self.region_names)) or 1, angles)

    def write(self, path, msh_version="4.1", binary=False):
        """Writes the mesh as the command line does, the format by the extension: .msh (Gmsh
        4.1, or msh_version="2.2"; binary=True), .mesh (Medit), .vtu (VTK), .node (TetGen)."""
        _tetpress.write_mesh(os.fspath(path), self.points, self.tets, self.regions, self.region_names,
                             self.cell_data, msh_version, binary)

    def picture(self, path, cut=None, title="", width=1600, height=1000):
        """Draws the picture of the command line's --picture to a .png or .svg: a cut view
        coloured by region (by min dihedral for one region), the min-dihedral histogram, a
        title with the figures. cut: None (the axis that shows most), "x" / "y" / "z", or
        "z=0.25" / ("z", 0.25) for a plane at that coordinate."""
        axis, value = -1, None
        if cut is not None:
            if isinstance(cut, str) and "=" in cut:
                name, _, number = cut.partition("=")
                cut = (name, float(number))
            name, value = (cut, None) if isinstance(cut, str) else cut
            if name not in ("x", "y", "z"):
                raise ValueError("cut %r: expected x, y or z, or an axis and a coordinate like z=0.25" % (cut,))
            axis = "xyz".index(name)
        fidelity = self.report.get("fidelity", {}) if self.report else {}
        hausdorff = fidelity.get("hausdorff_over_finest_edge") if fidelity.get("measured") else None
        _tetpress.write_picture(os.fspath(path), self.points, self.tets, self.regions, self.region_names, axis,
                                None if value is None else float(value), str(title),
                                float("nan") if hausdorff is None else float(hausdorff), int(width), int(height))

    def to_meshio(self):
        """The mesh as a meshio.Mesh (tetra cells, cell data "region" and the level)."""
        import meshio  # optional: only this method needs it

        cell_data = {"region": [self.regions]}
        for name, values in self.cell_data.items():
            cell_data[name] = [values]
        return meshio.Mesh(self.points, [("tetra", self.tets)], cell_data=cell_data)


def _meshes(levels):
    meshes = [Mesh(level["points"], level["tets"], level["regions"], level["region_names"],
                   json.loads(level["report"]), level["cell_data"]) for level in levels]
    return meshes


def _is_list(value):
    return isinstance(value, (list, tuple))


def _options(edge_length, max_level, options):
    merged = dict(options)
    if max_level is not None:
        merged["max_level"] = max_level
    elif edge_length is not None and edge_length is not _DEFAULT_EDGE:
        merged["edge_length"] = edge_length
    several = _is_list(merged.get("max_level")) or _is_list(merged.get("edge_length"))
    return merged, several


def mesh(vertices, triangles, regions=None, edge_length=_DEFAULT_EDGE, max_level=None, threads=None, region_names=None,
         **options):
    """Meshes a boundary given as arrays.

    vertices: (n, 3) floats; triangles: (m, 3) ints; regions: (m, 2) ints, the region pair
    [a, b] of each triangle (its normal points from region a into region b, 0 the exterior),
    or None for one closed surface. region_names: {id: name} (optional). max_level, when
    given, replaces edge_length. A list of levels or edge lengths gives a list of meshes,
    coarse to fine, from one hierarchy. threads: the worker threads (None: all cores).
    """
    import numpy as np

    merged, several = _options(edge_length, max_level, options)
    levels = _tetpress.mesh_arrays(np.asarray(vertices, dtype=np.float64), np.asarray(triangles, dtype=np.int64),
                                   None if regions is None else np.asarray(regions, dtype=np.int64),
                                   {int(k): str(v) for k, v in (region_names or {}).items()}, merged, threads)
    meshes = _meshes(levels)
    return meshes if several else meshes[0]


def mesh_file(path, edge_length=_DEFAULT_EDGE, max_level=None, threads=None, **options):
    """Meshes the model in a file (every input of the command line: .obj .off .stl .ply, a
    .msh surface mesh with volumes, a .json patch manifest) or a list of closed surface files.
    Options and the result as for mesh()."""
    paths = [os.fspath(p) for p in path] if _is_list(path) else [os.fspath(path)]
    merged, several = _options(edge_length, max_level, options)
    meshes = _meshes(_tetpress.mesh_file(paths, merged, threads))
    return meshes if several else meshes[0]
