#!/usr/bin/python3
"""Meshes a closed triangle surface (OBJ or OFF) with Gmsh for the pipeline benchmark.

The surface is classified into patches and remeshed at a uniform size, then the volume is
tetrahedralized with the chosen 3D algorithm (10 = HXT, 1 = Delaunay), as a Gmsh user would.
Usage: gmsh_hxt.py SURFACE SIZE OUT.msh [ALGORITHM [THREADS]]
Needs Debian's python3-gmsh (run with /usr/bin/python3).
"""
import math
import os
import sys
import tempfile

import gmsh


def read_surface(path):
    vertices, faces = [], []
    with open(path) as f:
        if path.endswith(".off"):
            lines = [l for l in f.read().splitlines() if l.strip() and not l.startswith("#")]
            nv, nf = map(int, lines[1].split()[:2])
            vertices = [tuple(map(float, l.split()[:3])) for l in lines[2:2 + nv]]
            faces = [list(map(int, l.split()[1:])) for l in lines[2 + nv:2 + nv + nf]]
        else:
            for line in f:
                t = line.split()
                if t and t[0] == "v":
                    vertices.append(tuple(map(float, t[1:4])))
                elif t and t[0] == "f":
                    faces.append([int(x.split("/")[0]) - 1 for x in t[1:]])
    return vertices, faces


def write_stl(vertices, faces, path):
    with open(path, "w") as out:
        out.write("solid s\n")
        for face in faces:
            for k in range(1, len(face) - 1):
                a, b, c = (vertices[face[0]], vertices[face[k]], vertices[face[k + 1]])
                out.write("facet normal 0 0 0\nouter loop\n")
                for p in (a, b, c):
                    out.write(f"vertex {p[0]!r} {p[1]!r} {p[2]!r}\n")
                out.write("endloop\nendfacet\n")
        out.write("endsolid s\n")


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    surface, size, output = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    algorithm = int(sys.argv[4]) if len(sys.argv) > 4 else 10
    threads = int(sys.argv[5]) if len(sys.argv) > 5 else os.cpu_count()
    vertices, faces = read_surface(surface)
    with tempfile.TemporaryDirectory() as work:
        stl = os.path.join(work, "surface.stl")
        write_stl(vertices, faces, stl)
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", threads)
        gmsh.merge(stl)
        gmsh.model.mesh.classifySurfaces(40 * math.pi / 180, True, True, 180 * math.pi / 180)
        gmsh.model.mesh.createGeometry()
        loop = gmsh.model.geo.addSurfaceLoop([tag for _, tag in gmsh.model.getEntities(2)])
        gmsh.model.geo.addVolume([loop])
        gmsh.model.geo.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.Algorithm3D", algorithm)
        gmsh.model.mesh.generate(3)
        gmsh.write(output)
        gmsh.finalize()


if __name__ == "__main__":
    main()
