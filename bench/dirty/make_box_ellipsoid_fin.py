#!/usr/bin/python3
"""A dirty model of three defects, as an OBJ: unwelded faces, a self-intersection, a hole, a fin.

- The box [0, 2] x [0, 1] x [0, 1], each face an N x N grid of squares (two triangles each,
  facing out) with its own vertices: the faces are not welded, so its 12 edges are open edges.
- An ellipsoid of semi-axes (0.6, 0.4, 0.35) about (2.1, 0.5, 0.5), through the box's face x = 2,
  its triangles facing out, less those within about 10 degrees of its +x pole (a hole).
- A flat fin (a sheet: 16 triangles) over the box: x in [0.2, 1.8], y = 0.5, z in [1.3, 1.8].

With both flags the solid is the union of the box and the ellipsoid, the hole capped, and a plate
of half thickness h about the fin. Its volume (the box 2, the ellipsoid outside x = 2, the fin
thickened by h: 2 h A + pi h^2 P / 2 + 4 pi h^3 / 3) is printed with --volume H.

    make_box_ellipsoid_fin.py OUT.obj [--grid 12] [--volume H]
"""

import argparse
import math

CENTER = (2.1, 0.5, 0.5)
RADII = (0.6, 0.4, 0.35)
HOLE_COS = 0.985  # a triangle whose centroid is within acos(0.985) of the +x pole is left out
FIN_X, FIN_Y, FIN_Z = (0.2, 1.8), 0.5, (1.3, 1.8)


def add_box(vertices, triangles, n):
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for upper in (False, True):
            first = len(vertices)
            for i in range(n + 1):
                for j in range(n + 1):
                    p = [0.0, 0.0, 0.0]
                    p[axis] = (2.0, 1.0, 1.0)[axis] if upper else 0.0
                    p[u] = (2.0, 1.0, 1.0)[u] * i / n
                    p[v] = (2.0, 1.0, 1.0)[v] * j / n
                    vertices.append(tuple(p))

            def at(i, j, first=first):
                return first + i * (n + 1) + j

            for i in range(n):
                for j in range(n):
                    a, b, c, d = at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)
                    # (u, v, axis) is right-handed: u x v points along +axis.
                    if upper:
                        triangles += [(a, b, c), (a, c, d)]
                    else:
                        triangles += [(a, c, b), (a, d, c)]


def add_ellipsoid(vertices, triangles, rings=24, sectors=48):
    top = len(vertices)
    vertices.append((CENTER[0], CENTER[1], CENTER[2] + RADII[2]))
    for i in range(1, rings):
        theta = math.pi * i / rings
        for j in range(sectors):
            phi = 2.0 * math.pi * j / sectors
            vertices.append(tuple(CENTER[k] + RADII[k] * d for k, d in
                                  enumerate((math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi),
                                             math.cos(theta)))))
    bottom = len(vertices)
    vertices.append((CENTER[0], CENTER[1], CENTER[2] - RADII[2]))

    def ring(i, j):
        return top + 1 + (i - 1) * sectors + j % sectors

    candidates = []
    for j in range(sectors):
        candidates += [(top, ring(1, j), ring(1, j + 1)), (bottom, ring(rings - 1, j + 1), ring(rings - 1, j))]
        for i in range(1, rings - 1):
            candidates += [(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)), (ring(i, j), ring(i + 1, j + 1), ring(i, j + 1))]
    for t in candidates:
        scaled = [(sum(vertices[k][a] for k in t) / 3.0 - CENTER[a]) / RADII[a] for a in range(3)]
        if scaled[0] / math.sqrt(sum(x * x for x in scaled)) > HOLE_COS:
            continue
        triangles.append(t)
    # The vertex at the +x pole is left with no triangle (an unreferenced vertex: one more defect).


def add_fin(vertices, triangles, columns=8):
    first = len(vertices)
    for i in range(columns + 1):
        x = FIN_X[0] + (FIN_X[1] - FIN_X[0]) * i / columns
        vertices += [(x, FIN_Y, FIN_Z[0]), (x, FIN_Y, FIN_Z[1])]
    for i in range(columns):
        a = first + 2 * i
        triangles += [(a, a + 2, a + 3), (a, a + 3, a + 1)]


def union_volume(half_thickness):
    """The box, the ellipsoid's part beyond x = 2, the fin's plate (Steiner's formula)."""
    t0 = (2.0 - CENTER[0]) / RADII[0]  # the cut x = 2 on the unit sphere
    height = 1.0 - t0
    outside_fraction = (math.pi * height * height * (3.0 - height) / 3.0) / (4.0 * math.pi / 3.0)
    ellipsoid = 4.0 * math.pi / 3.0 * RADII[0] * RADII[1] * RADII[2]
    area = (FIN_X[1] - FIN_X[0]) * (FIN_Z[1] - FIN_Z[0])
    perimeter = 2.0 * ((FIN_X[1] - FIN_X[0]) + (FIN_Z[1] - FIN_Z[0]))
    h = half_thickness
    plate = 2.0 * h * area + math.pi * h * h * perimeter / 2.0 + 4.0 * math.pi * h ** 3 / 3.0
    return 2.0 + ellipsoid * outside_fraction + plate


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output")
    parser.add_argument("--grid", type=int, default=12, help="squares along each box face's side")
    parser.add_argument("--volume", type=float, metavar="H",
                        help="print the solid's volume with plates of half thickness H")
    args = parser.parse_args()
    if args.grid < 1:
        parser.error("expected --grid >= 1")
    vertices, triangles = [], []
    add_box(vertices, triangles, args.grid)
    add_ellipsoid(vertices, triangles)
    add_fin(vertices, triangles)
    with open(args.output, "w", encoding="utf-8") as out:
        for p in vertices:
            out.write("v %r %r %r\n" % p)
        for t in triangles:
            out.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))
    if args.volume is not None:
        print(repr(union_volume(args.volume)))


if __name__ == "__main__":
    main()
