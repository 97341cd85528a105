# Reads tet-mesh files back with meshio and gmsh (and parses TetGen .face with numpy) and
# prints one JSON object {file: facts}; used by test_writers. Fails (nonzero) if a module is missing.
import json
import os
import sys

import numpy as np
import meshio
import gmsh


def tri_facts(P, T, labels):
    out = {}
    for lab in np.unique(labels):
        t = T[labels == lab]
        a, b, c = P[t[:, 0]], P[t[:, 1]], P[t[:, 2]]
        s = 0.5 * np.cross(b - a, c - a).sum(axis=0)
        out[str(int(lab))] = {"count": int(len(t)), "area_sum": [float(x) for x in s]}
    return out


def meshio_facts(path):
    m = meshio.read(path)
    P = np.asarray(m.points, dtype=np.float64)
    tet_blocks = [i for i, c in enumerate(m.cells) if c.type == "tetra"]
    tri_blocks = [i for i, c in enumerate(m.cells) if c.type == "triangle"]
    T = np.concatenate([np.asarray(m.cells[i].data) for i in tet_blocks]).astype(np.int64)
    a, b, c, d = (P[T[:, k]] for k in range(4))
    v6 = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a))
    key = next(k for k in ("gmsh:physical", "medit:ref", "tetgen:ref", "region") if k in m.cell_data)
    lab = np.concatenate([np.asarray(m.cell_data[key][i]).ravel() for i in tet_blocks]).astype(np.int64)
    u, cnt = np.unique(lab, return_counts=True)
    out = {
        "n_points": int(len(P)),
        "n_tets": int(len(T)),
        "min_volume6": float(v6.min()),
        "region_key": key,
        "regions": {str(int(x)): int(y) for x, y in zip(u, cnt)},
        "region_volume": {str(int(x)): float(v6[lab == x].sum() / 6.0) for x in u},
        "first_labels": [int(x) for x in lab[:64]],
        "cell_data": {k: str(np.asarray(v[tet_blocks[0]]).dtype) for k, v in m.cell_data.items()},
    }
    if "min_dihedral" in m.cell_data:
        out["min_dihedral_min"] = float(np.asarray(m.cell_data["min_dihedral"][0]).min())
    if "level" in m.cell_data:
        out["level_sum"] = int(np.asarray(m.cell_data["level"][0]).astype(np.int64).sum())
    if tri_blocks:
        TT = np.concatenate([np.asarray(m.cells[i].data) for i in tri_blocks]).astype(np.int64)
        TL = np.concatenate([np.asarray(m.cell_data[key][i]).ravel() for i in tri_blocks]).astype(np.int64)
        out["triangles"] = tri_facts(P, TT, TL)
    if "gmsh:physical" in m.cell_data:
        out["physical_names"] = {k: [int(v[0]), int(v[1])] for k, v in m.field_data.items()}
    return out


def face_facts(path, P):
    with open(path) as f:
        head = f.readline().split()
        rows = np.loadtxt(f, comments="#", dtype=np.int64, ndmin=2)
    F = rows[:, 1:4] - 1
    return {"header": head, "first_index": int(rows[0, 0]), "triangles": tri_facts(P, F, rows[:, 4])}


def gmsh_facts(path):
    gmsh.clear()
    gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    P = np.zeros((int(tags.max()) + 1, 3))
    P[tags.astype(np.int64)] = np.asarray(coords).reshape(-1, 3)
    out = {"n_nodes": int(len(tags))}
    groups = {}
    for dim, tag in gmsh.model.getPhysicalGroups():
        n = 0
        for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
            _, etags, _ = gmsh.model.mesh.getElements(dim, e)
            n += int(sum(len(x) for x in etags))
        groups["%d:%d" % (dim, tag)] = [gmsh.model.getPhysicalName(dim, tag), n]
    out["groups"] = groups
    vols = {}
    bounds = {}
    vmin = float("inf")
    for dim, tag in gmsh.model.getEntities(3):
        etypes, etags, enodes = gmsh.model.mesh.getElements(3, tag)
        n = 0
        for et, tg, nd in zip(etypes, etags, enodes):
            if et == 4:
                T = np.asarray(nd, dtype=np.int64).reshape(-1, 4)
                a, b, c, d = (P[T[:, k]] for k in range(4))
                v6 = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a))
                vmin = min(vmin, float(v6.min()))
                n += len(T)
        vols[str(tag)] = n
        bounds[str(tag)] = sorted(int(t) for _, t in gmsh.model.getBoundary([(3, tag)], combined=False, oriented=True))
    out["tets_per_volume"] = vols
    out["bounding_surfaces"] = bounds
    out["min_volume6"] = vmin
    return out


def main():
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    res = {}
    for path in sys.argv[1:]:
        ext = os.path.splitext(path)[1]
        facts = {"meshio": meshio_facts(path)}
        if ext in (".msh", ".mesh"):
            facts["gmsh"] = gmsh_facts(path)
        if ext == ".node" and os.path.exists(path[:-5] + ".face"):
            facts["face"] = face_facts(path[:-5] + ".face", np.asarray(meshio.read(path).points))
        res[path] = facts
    gmsh.finalize()
    json.dump(res, sys.stdout)


main()
