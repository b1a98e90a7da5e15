#!/usr/bin/env python3
"""Scan zoo: damaged variants of every mesh in data/, with fixed settings and a seed.

  python3 bench/make_zoo.py [--data data] [--out out/zoo] [--seed 17]

For every mesh M in data/ (.obj, ASCII .ply) it writes, as OBJ (positions and faces only):

  M-noise.obj       Gaussian vertex noise, sigma = 0.05 % of the bounding-box diagonal per coordinate
  M-holes.obj       5 holes: faces with a vertex within 1 % of the diagonal of 5 random vertices removed
  M-flipped.obj     the largest component (the whole mesh for one component) with reversed winding
  M-dupes.obj       1 % of the used vertices duplicated, half of each one's faces moved to the copy
                    (a crack of coincident, unwelded vertices)
  M-reversed.obj    1 % of the faces with reversed winding
  M-nonmanifold.obj 5 non-manifold edges (a third face on an edge) and 5 bow-tie vertices (a small
                    triangle touching the surface at one vertex only)
  M-all.obj         all of the above, in that order

and two raw range images triangulated on their grid (no cleaning: jump edges dropped only where a
pixel has no return):

  range-synthetic.obj      a 160 x 120 height field of bumps with a missing patch and noise
  range-bunny_closed.obj   data/bunny_closed.obj seen along -z, 160 x 160 depth samples, grid
                           cells spanning a depth jump above 2 % of the diagonal dropped

Deterministic: the same seed gives the same files byte for byte. Pure Python 3 (no numpy).
"""
import argparse
import math
import os
import random
import sys

NOISE_SIGMA = 0.0005      # x bbox diagonal
HOLES = 5
HOLE_RADIUS = 0.01        # x bbox diagonal
DUP_FRACTION = 0.01       # of the used vertices
REVERSE_FRACTION = 0.01   # of the faces
NON_MANIFOLD_EDGES = 5
BOW_TIES = 5


def read_obj(path):
    pts, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == 'v':
                pts.append((float(t[1]), float(t[2]), float(t[3])))
            elif t[0] == 'f':
                idx = []
                for tok in t[1:]:
                    i = int(tok.split('/')[0])
                    idx.append(i - 1 if i > 0 else len(pts) + i)
                for k in range(1, len(idx) - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    return pts, faces


def read_ply_ascii(path):
    with open(path, 'rb') as f:
        header = []
        while True:
            line = f.readline().decode('ascii', 'replace').strip()
            header.append(line)
            if line == 'end_header':
                break
        if 'format ascii 1.0' not in header:
            raise ValueError(path + ': only ASCII PLY is read by make_zoo.py')
        nv = nf = 0
        for h in header:
            t = h.split()
            if t[:2] == ['element', 'vertex']:
                nv = int(t[2])
            if t[:2] == ['element', 'face']:
                nf = int(t[2])
        body = f.read().decode('ascii').split('\n')
    pts, faces = [], []
    for i in range(nv):
        t = body[i].split()
        pts.append((float(t[0]), float(t[1]), float(t[2])))
    for i in range(nv, nv + nf):
        t = [int(x) for x in body[i].split()]
        idx = t[1:1 + t[0]]
        for k in range(1, len(idx) - 1):
            faces.append((idx[0], idx[k], idx[k + 1]))
    return pts, faces


def write_obj(path, pts, faces, note):
    with open(path, 'w') as f:
        f.write('# ' + note + '\n')
        for p in pts:
            f.write('v %.9g %.9g %.9g\n' % p)
        for t in faces:
            f.write('f %d %d %d\n' % (t[0] + 1, t[1] + 1, t[2] + 1))


def used_vertices(faces):
    return sorted({v for t in faces for v in t})


def diagonal(pts, faces):
    used = used_vertices(faces)
    lo = [min(pts[v][k] for v in used) for k in range(3)]
    hi = [max(pts[v][k] for v in used) for k in range(3)]
    return math.dist(lo, hi)


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unit(a):
    n = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2) or 1.0
    return (a[0] / n, a[1] / n, a[2] / n)


def mean_edge(pts, faces):
    s = 0.0
    for t in faces:
        s += math.dist(pts[t[0]], pts[t[1]]) + math.dist(pts[t[1]], pts[t[2]]) + math.dist(pts[t[2]], pts[t[0]])
    return s / (3 * len(faces))


def noise(pts, faces, rng):
    sigma = NOISE_SIGMA * diagonal(pts, faces)
    used = set(used_vertices(faces))
    out = [(p[0] + rng.gauss(0, sigma), p[1] + rng.gauss(0, sigma), p[2] + rng.gauss(0, sigma)) if v in used else p
           for v, p in enumerate(pts)]
    return out, faces


def holes(pts, faces, rng):
    r = HOLE_RADIUS * diagonal(pts, faces)
    used = used_vertices(faces)
    centers = [pts[used[rng.randrange(len(used))]] for _ in range(HOLES)]
    gone = {v for v in used if any(math.dist(pts[v], c) < r for c in centers)}
    return pts, [t for t in faces if not (t[0] in gone or t[1] in gone or t[2] in gone)]


def components(faces, nv):
    parent = list(range(nv))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x
    for a, b, c in faces:
        for u, w in ((a, b), (a, c)):
            ru, rw = find(u), find(w)
            if ru != rw:
                parent[max(ru, rw)] = min(ru, rw)
    return [find(t[0]) for t in faces]


def flip_component(pts, faces, rng):
    comp = components(faces, len(pts))
    sizes = {}
    for c in comp:
        sizes[c] = sizes.get(c, 0) + 1
    big = max(sorted(sizes), key=lambda c: sizes[c])
    return pts, [(t[0], t[2], t[1]) if comp[f] == big else t for f, t in enumerate(faces)]


def dupes(pts, faces, rng):
    used = used_vertices(faces)
    pick = sorted(rng.sample(used, max(1, int(DUP_FRACTION * len(used)))))
    pts = list(pts)
    faces = list(faces)
    around = {v: [] for v in pick}
    for f, t in enumerate(faces):
        for v in t:
            if v in around:
                around[v].append(f)
    for v in pick:
        copy = len(pts)
        pts.append(pts[v])
        fan = around[v]
        for f in fan[len(fan) // 2:]:
            faces[f] = tuple(copy if x == v else x for x in faces[f])
    return pts, faces


def reverse_faces(pts, faces, rng):
    pick = set(rng.sample(range(len(faces)), max(1, int(REVERSE_FRACTION * len(faces)))))
    return pts, [(t[0], t[2], t[1]) if f in pick else t for f, t in enumerate(faces)]


def non_manifold(pts, faces, rng):
    pts = list(pts)
    faces = list(faces)
    h = mean_edge(pts, faces)
    for f in rng.sample(range(len(faces)), NON_MANIFOLD_EDGES + BOW_TIES)[:NON_MANIFOLD_EDGES]:
        a, b, c = faces[f]
        n = unit(cross(sub(pts[b], pts[a]), sub(pts[c], pts[a])))
        m = tuple((pts[a][k] + pts[b][k]) / 2 + h * n[k] for k in range(3))
        pts.append(m)
        faces.append((a, b, len(pts) - 1))  # a third face on edge a-b, standing up from the surface
    for f in rng.sample(range(len(faces)), BOW_TIES):
        a, b, c = faces[f]
        n = unit(cross(sub(pts[b], pts[a]), sub(pts[c], pts[a])))
        e = unit(sub(pts[b], pts[a]))
        p1 = tuple(pts[a][k] + h * n[k] for k in range(3))
        p2 = tuple(pts[a][k] + h * n[k] + h * e[k] for k in range(3))
        pts.extend([p1, p2])
        faces.append((a, len(pts) - 2, len(pts) - 1))  # touches the surface at vertex a only
    return pts, faces


DAMAGES = [('noise', noise), ('holes', holes), ('flipped', flip_component), ('dupes', dupes),
           ('reversed', reverse_faces), ('nonmanifold', non_manifold)]


def grid_mesh(depth, nx, ny, x0, y0, dx, dy, jump):
    """Triangulates a depth grid (None = no return) on its grid, two triangles per full cell."""
    pts, index, faces = [], {}, []
    for j in range(ny):
        for i in range(nx):
            if depth[j][i] is not None:
                index[(i, j)] = len(pts)
                pts.append((x0 + i * dx, y0 + j * dy, depth[j][i]))
    for j in range(ny - 1):
        for i in range(nx - 1):
            q = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            if any(c not in index for c in q):
                continue
            z = [depth[c[1]][c[0]] for c in q]
            if max(z) - min(z) > jump:
                continue
            v = [index[c] for c in q]
            faces.append((v[0], v[1], v[2]))
            faces.append((v[0], v[2], v[3]))
    return pts, faces


def range_synthetic(rng):
    nx, ny, d = 160, 120, 0.01
    depth = []
    for j in range(ny):
        row = []
        for i in range(nx):
            x, y = i * d, j * d
            z = 0.15 * math.exp(-((x - 0.5) ** 2 + (y - 0.6) ** 2) / 0.05) + 0.05 * math.sin(6 * x) * math.cos(5 * y)
            if (x - 1.1) ** 2 + (y - 0.4) ** 2 < 0.01:
                row.append(None)  # no return (a dark patch)
            else:
                row.append(z + rng.gauss(0, 0.0005 * 2.0))
        depth.append(row)
    return grid_mesh(depth, nx, ny, 0.0, 0.0, d, d, 1e9)


def range_of_mesh(pts, faces, n=160):
    """Depth along -z (largest z wins) of the mesh, sampled at the centers of an n x n grid."""
    used = used_vertices(faces)
    lo = [min(pts[v][k] for v in used) for k in range(3)]
    hi = [max(pts[v][k] for v in used) for k in range(3)]
    dx = (hi[0] - lo[0]) / (n - 1)
    dy = (hi[1] - lo[1]) / (n - 1)
    depth = [[None] * n for _ in range(n)]
    for a, b, c in faces:
        A, B, C = pts[a], pts[b], pts[c]
        det = (B[0] - A[0]) * (C[1] - A[1]) - (C[0] - A[0]) * (B[1] - A[1])
        if det == 0:
            continue
        i0 = max(0, math.ceil((min(A[0], B[0], C[0]) - lo[0]) / dx))
        i1 = min(n - 1, math.floor((max(A[0], B[0], C[0]) - lo[0]) / dx))
        j0 = max(0, math.ceil((min(A[1], B[1], C[1]) - lo[1]) / dy))
        j1 = min(n - 1, math.floor((max(A[1], B[1], C[1]) - lo[1]) / dy))
        for j in range(j0, j1 + 1):
            y = lo[1] + j * dy
            for i in range(i0, i1 + 1):
                x = lo[0] + i * dx
                u = ((x - A[0]) * (C[1] - A[1]) - (C[0] - A[0]) * (y - A[1])) / det
                v = ((B[0] - A[0]) * (y - A[1]) - (x - A[0]) * (B[1] - A[1])) / det
                if u < 0 or v < 0 or u + v > 1:
                    continue
                z = A[2] + u * (B[2] - A[2]) + v * (C[2] - A[2])
                if depth[j][i] is None or z > depth[j][i]:
                    depth[j][i] = z
    return grid_mesh(depth, n, n, lo[0], lo[1], dx, dy, 0.02 * math.dist(lo, hi))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--data', default=os.path.join(os.path.dirname(__file__), '..', 'data'))
    ap.add_argument('--out', default='out/zoo')
    ap.add_argument('--seed', type=int, default=17)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    names = sorted(f for f in os.listdir(args.data) if f.endswith('.obj') or f.endswith('.ply'))
    for name in names:
        path = os.path.join(args.data, name)
        pts, faces = read_obj(path) if name.endswith('.obj') else read_ply_ascii(path)
        stem = os.path.splitext(name)[0]
        allp, allf = pts, faces
        for i, (tag, fn) in enumerate(DAMAGES):
            # one generator per (mesh, damage): a variant does not depend on the others
            rng = random.Random('%d/%s/%s' % (args.seed, stem, tag))
            p, f = fn(pts, faces, rng)
            write_obj(os.path.join(args.out, '%s-%s.obj' % (stem, tag)), p, f,
                      'make_zoo.py seed %d: %s with damage %s' % (args.seed, name, tag))
            allp, allf = fn(allp, allf, random.Random('%d/%s/all/%s' % (args.seed, stem, tag)))
        write_obj(os.path.join(args.out, '%s-all.obj' % stem), allp, allf,
                  'make_zoo.py seed %d: %s with every damage' % (args.seed, name))
        print('zoo: %s: %d variants' % (name, len(DAMAGES) + 1), file=sys.stderr)
    rng = random.Random('%d/range-synthetic' % args.seed)
    p, f = range_synthetic(rng)
    write_obj(os.path.join(args.out, 'range-synthetic.obj'), p, f, 'make_zoo.py seed %d: synthetic range image' % args.seed)
    pts, faces = read_obj(os.path.join(args.data, 'bunny_closed.obj'))
    p, f = range_of_mesh(pts, faces)
    write_obj(os.path.join(args.out, 'range-bunny_closed.obj'), p, f,
              'make_zoo.py seed %d: bunny_closed.obj seen along -z' % args.seed)
    print('zoo: 2 range images', file=sys.stderr)


if __name__ == '__main__':
    main()
