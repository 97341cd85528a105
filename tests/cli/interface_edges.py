# Reads a labelled tet mesh (meshio) and prints, as one JSON object, the mean edge length of
# the tets on the interfaces of region R (a face between R and another label, or R and the
# outside) and of the tets on the other interfaces, and every label's volume.
import json
import sys

import meshio
import numpy as np


def main(path, region):
    mesh = meshio.read(path)
    tets = mesh.cells_dict["tetra"]
    labels = np.asarray(mesh.cell_data_dict["gmsh:physical"]["tetra"])
    points = mesh.points
    faces = np.concatenate([tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]])
    owner = np.tile(np.arange(len(tets)), 4)
    faces = np.sort(faces, axis=1)
    order = np.lexsort(faces.T[::-1])
    faces, owner = faces[order], owner[order]
    shared = np.where(np.all(faces[1:] == faces[:-1], axis=1))[0]
    a, b = owner[shared], owner[shared + 1]
    single = np.ones(len(faces), bool)
    single[shared] = False
    single[shared + 1] = False
    pairs = [(x, y) for x, y in zip(a, b) if labels[x] != labels[y]] + [(x, x) for x in owner[single]]
    mine, other = set(), set()
    for x, y in pairs:
        (mine if region in (labels[x], labels[y]) else other).update((int(x), int(y)))
    edges = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    mean_edge = np.mean([np.linalg.norm(points[tets[:, i]] - points[tets[:, j]], axis=1) for i, j in edges], axis=0)
    p = points[tets]
    volume = np.abs(np.einsum("ij,ij->i", p[:, 1] - p[:, 0], np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 0]))) / 6.0
    print(json.dumps({
        "tets": int(len(tets)),
        "region_interface_tets": len(mine),
        "region_interface_mean_edge": float(mean_edge[sorted(mine)].mean()),
        "other_interface_tets": len(other),
        "other_interface_mean_edge": float(mean_edge[sorted(other)].mean()),
        "volumes": {str(int(r)): float(volume[labels == r].sum()) for r in np.unique(labels)},
    }))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
