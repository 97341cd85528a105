#!/usr/bin/python3
"""A block with a narrow slot, as an OBJ: a U whose gap the feature levels do not open.

The block is [0, 4 + w] x [0, 2] x [0, 2] less the slot [2, 2 + w] x [0, 2] x [0.5, 2] (open at
the top and at both y ends). Its faces are cut into squares of about --step and each square into
two triangles facing out; --open leaves out one triangle of the x = 0 face (a hole, so that the model
takes the winding-number path). Enclosed volume: (4 + w) * 4 - 3 w.

    make_slot.py OUT.obj --width 0.1 [--step 0.25] [--open]
"""

import argparse
import itertools

X_CELLS, Z_CELLS = 3, 2


def filled(i, j, k):
    """The cells of the U: all but the middle column's upper cell."""
    if not (0 <= i < X_CELLS and j == 0 and 0 <= k < Z_CELLS):
        return False
    return not (i == 1 and k == 1)


def slot_model(width, step):
    """Vertices and triangles (1-based) of the block's boundary."""
    axes = [[0.0, 2.0, 2.0 + width, 4.0 + width], [0.0, 2.0], [0.0, 0.5, 2.0]]
    index = {}
    vertices = []
    triangles = []

    def vertex(point):
        if point not in index:
            index[point] = len(vertices) + 1
            vertices.append(point)
        return index[point]

    for cell in itertools.product(range(X_CELLS), range(1), range(Z_CELLS)):
        if not filled(*cell):
            continue
        for axis in range(3):
            for upper in (False, True):
                neighbour = list(cell)
                neighbour[axis] += 1 if upper else -1
                if filled(*neighbour):
                    continue
                lo = [axes[b][cell[b]] for b in range(3)]
                hi = [axes[b][cell[b] + 1] for b in range(3)]
                u, v = [b for b in range(3) if b != axis]
                level = hi[axis] if upper else lo[axis]
                nu = max(1, round((hi[u] - lo[u]) / step))
                nv = max(1, round((hi[v] - lo[v]) / step))

                def point(cu, cv):
                    p = [0.0, 0.0, 0.0]
                    p[axis], p[u], p[v] = level, cu, cv
                    return vertex(tuple(p))

                for iu, iv in itertools.product(range(nu), range(nv)):
                    u0 = lo[u] + (hi[u] - lo[u]) * iu / nu
                    u1 = lo[u] + (hi[u] - lo[u]) * (iu + 1) / nu
                    v0 = lo[v] + (hi[v] - lo[v]) * iv / nv
                    v1 = lo[v] + (hi[v] - lo[v]) * (iv + 1) / nv
                    quad = [point(u0, v0), point(u1, v0), point(u1, v1), point(u0, v1)]
                    # (u, v) in cyclic order after the axis turns counter-clockwise about +axis.
                    if ((axis + 1) % 3 != u) != (not upper):
                        quad.reverse()
                    triangles.append((quad[0], quad[1], quad[2]))
                    triangles.append((quad[0], quad[2], quad[3]))
    return vertices, triangles


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output")
    parser.add_argument("--width", type=float, required=True, help="the slot's width (< 2)")
    parser.add_argument("--step", type=float, default=0.25, help="the triangles' size, about")
    parser.add_argument("--open", action="store_true", help="leave out one triangle (a hole)")
    args = parser.parse_args()
    if not (0.0 < args.width < 2.0) or not args.step > 0.0:
        parser.error("expected 0 < --width < 2 and --step > 0")
    vertices, triangles = slot_model(args.width, args.step)
    if args.open:
        triangles.pop(0)  # the first cell's x = 0 face: its lowest square
    with open(args.output, "w", encoding="utf-8") as out:
        for p in vertices:
            out.write("v %r %r %r\n" % p)
        for t in triangles:
            out.write("f %d %d %d\n" % t)


if __name__ == "__main__":
    main()
