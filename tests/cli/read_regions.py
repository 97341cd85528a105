# Reads a tet mesh with Gmsh and with meshio and prints, as one JSON object, the volume
# physical groups Gmsh sees (tag -> name, element count) and the tet labels meshio reads.
import json
import sys

import gmsh
import meshio
import numpy as np


def gmsh_groups(path):
    gmsh.initialize()
    gmsh.option.setNumber("General.Verbosity", 0)
    try:
        gmsh.open(path)
        groups = {}
        for dim, tag in gmsh.model.getPhysicalGroups(3):
            tets = 0
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                types, tags, _ = gmsh.model.mesh.getElements(dim, entity)
                tets += sum(len(t) for ty, t in zip(types, tags) if ty == 4)
            groups[str(tag)] = {"name": gmsh.model.getPhysicalName(dim, tag), "tets": int(tets)}
        surfaces = [gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups(2)]
        return {"version": gmsh.__version__, "volume_groups": groups, "surface_group_names": surfaces}
    finally:
        gmsh.finalize()


def meshio_labels(path):
    mesh = meshio.read(path)
    blocks = [i for i, c in enumerate(mesh.cells) if c.type == "tetra"]
    labels = np.concatenate([np.asarray(mesh.cell_data["gmsh:physical"][i]).ravel() for i in blocks])
    values, counts = np.unique(labels, return_counts=True)
    return {str(int(v)): int(c) for v, c in zip(values, counts)}


path = sys.argv[1]
print(json.dumps({"gmsh": gmsh_groups(path), "meshio": meshio_labels(path)}))
