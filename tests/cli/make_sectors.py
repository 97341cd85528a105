#!/usr/bin/python3
"""Writes a multi-region patch manifest: a cylinder (radius 1, z in [-1, 1], a regular polygon of
SEGMENTS sides) cut by planes through its axis at the given angles (degrees) into one region per
sector. The walls meet along the axis (a junction curve of all sectors) and end on the caps at
junction points of the sectors and the exterior.

usage: make_sectors.py OUT_DIR ANGLES [SEGMENTS]   e.g. make_sectors.py out 0,30,180 72
"""
import json
import math
import os
import sys

RINGS = 8    # radial subdivisions of the caps and walls
LAYERS = 16  # axial subdivisions of the side and walls


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    out_dir = sys.argv[1]
    angles = [float(a) for a in sys.argv[2].split(",")]
    segments = int(sys.argv[3]) if len(sys.argv) == 4 else 72
    bounds = [int(round(a / 360.0 * segments)) % segments for a in angles]
    if len(bounds) < 2 or sorted(set(bounds)) != bounds:
        sys.exit(f"{sys.argv[2]}: expected two or more increasing angles in [0, 360) on the {segments}-gon")
    os.makedirs(out_dir, exist_ok=True)

    def point(ring, segment, layer):
        z = -1.0 + 2.0 * layer / LAYERS
        if ring == 0:
            return (0.0, 0.0, z)
        r = ring / RINGS
        a = 2.0 * math.pi * (segment % segments) / segments
        return (r * math.cos(a), r * math.sin(a), z)

    patches = []

    def write_patch(name, regions, triangles, direction):
        """Writes the triangles oriented so that their normals have a positive component along
        direction(triangle) (out of regions[0] into regions[1]); degenerate ones are dropped."""
        index, vertices, faces = {}, [], []
        for tri in triangles:
            a, b, c = tri
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            if math.sqrt(sum(x * x for x in n)) < 1e-14:
                continue
            d = direction(tri)
            if sum(n[i] * d[i] for i in range(3)) < 0.0:
                tri = (a, c, b)
            ids = []
            for p in tri:
                if p not in index:
                    index[p] = len(vertices)
                    vertices.append(p)
                ids.append(index[p])
            faces.append(ids)
        with open(os.path.join(out_dir, name), "w") as f:
            f.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
            for p in vertices:
                f.write("%.17g %.17g %.17g\n" % p)
            for t in faces:
                f.write("3 %d %d %d\n" % tuple(t))
        patches.append({"file": name, "regions": regions})

    def quads(corners):  # two triangles per quad
        a, b, c, d = corners
        return [(a, b, c), (a, c, d)]

    count = len(bounds)
    for k in range(count):
        first, last = bounds[k], bounds[(k + 1) % count]
        if last <= first:
            last += segments
        region = k + 1
        for layer, up in ((0, -1.0), (LAYERS, 1.0)):
            triangles = []
            for ring in range(RINGS):
                for s in range(first, last):
                    if ring == 0:
                        triangles.append((point(0, s, layer), point(1, s, layer), point(1, s + 1, layer)))
                    else:
                        triangles += quads([point(ring, s, layer), point(ring + 1, s, layer),
                                            point(ring + 1, s + 1, layer), point(ring, s + 1, layer)])
            write_patch(f"cap{k}_{layer}.off", [region, 0], triangles, lambda t, up=up: (0.0, 0.0, up))
        side = []
        for layer in range(LAYERS):
            for s in range(first, last):
                side += quads([point(RINGS, s, layer), point(RINGS, s + 1, layer),
                               point(RINGS, s + 1, layer + 1), point(RINGS, s, layer + 1)])
        write_patch(f"side{k}.off", [region, 0], side,
                    lambda t: (sum(p[0] for p in t), sum(p[1] for p in t), 0.0))
    for k in range(count):  # the wall at bounds[k]: from the sector before it into sector k
        a = 2.0 * math.pi * bounds[k] / segments
        wall = []
        for layer in range(LAYERS):
            for ring in range(RINGS):
                wall += quads([point(ring, bounds[k], layer), point(ring + 1, bounds[k], layer),
                               point(ring + 1, bounds[k], layer + 1), point(ring, bounds[k], layer + 1)])
        write_patch(f"wall{k}.off", [(k - 1) % count + 1, k + 1], wall,
                    lambda t, a=a: (-math.sin(a), math.cos(a), 0.0))
    manifest = {"model": "sectors", "regions": {str(k + 1): f"sector{k}" for k in range(count)},
                "exterior_region": 0, "patches": patches}
    with open(os.path.join(out_dir, "multi.json"), "w") as f:
        json.dump(manifest, f, indent=1)


if __name__ == "__main__":
    main()
