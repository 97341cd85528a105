#!/usr/bin/python3
"""make_holes.py IN.obj OUT.obj [--holes N] [--diameter F] [--seed S]

Cuts N holes out of a closed triangle surface: the triangles whose centroid lies within
F/2 x (bbox diagonal) of N surface points (vertices picked at random, seeded, at least a
diameter apart). Writes OBJ; prints the triangles removed per hole. A reference for the
open-model acceptance: mesh the holed copy, compare with the closed original.
"""
import argparse, math, random, sys


def read_obj(path):
    vertices, faces = [], []
    for line in open(path):
        s = line.split()
        if not s:
            continue
        if s[0] == 'v':
            vertices.append(tuple(float(x) for x in s[1:4]))
        elif s[0] == 'f':
            idx = [int(x.split('/')[0]) for x in s[1:]]
            idx = [i - 1 if i > 0 else len(vertices) + i for i in idx]
            for k in range(1, len(idx) - 1):
                faces.append((idx[0], idx[k], idx[k + 1]))
    return vertices, faces


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('input'); ap.add_argument('output')
    ap.add_argument('--holes', type=int, default=3)
    ap.add_argument('--diameter', type=float, default=0.04, help='hole diameter / bbox diagonal')
    ap.add_argument('--seed', type=int, default=1)
    a = ap.parse_args()
    v, f = read_obj(a.input)
    lo = [min(p[i] for p in v) for i in range(3)]; hi = [max(p[i] for p in v) for i in range(3)]
    diag = math.dist(lo, hi); r = 0.5 * a.diameter * diag
    rng = random.Random(a.seed)
    centres = []
    while len(centres) < a.holes:
        c = v[rng.randrange(len(v))]
        if all(math.dist(c, o) > 2.5 * r for o in centres):
            centres.append(c)
    keep, removed = [], [0] * a.holes
    for t in f:
        g = [sum(v[i][k] for i in t) / 3.0 for k in range(3)]
        hit = [h for h, c in enumerate(centres) if math.dist(g, c) < r]
        if hit:
            removed[hit[0]] += 1
        else:
            keep.append(t)
    with open(a.output, 'w') as out:
        out.write('# %s with %d holes of diameter %.3g x diagonal (seed %d)\n' % (a.input, a.holes, a.diameter, a.seed))
        for p in v:
            out.write('v %.17g %.17g %.17g\n' % p)
        for t in keep:
            out.write('f %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1))
    print('%s: removed %s triangles' % (a.output, removed))


if __name__ == '__main__':
    sys.exit(main())
