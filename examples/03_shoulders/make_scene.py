#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the moving-shoulders scene: long hair on the back of a head, over shoulders that rise,
tilt and come back under the hair; everything in centimetres (metres_per_unit 0.01).

The shoulders are a deforming collider: one OBJ per frame (body/body.####.obj, the vertices of
one capsule-shaped mesh whose axis rises, tilts and stretches), plus the rest pose body_rest.obj.
The mesh is inscribed in the capsule of capsule(frame) below, so a test knows its inside.

    make_scene.py OUT_DIR [--frames N] [--guides-x N] [--dense N] [--voxel CM] [--method M]
"""
import argparse
import math
import os

RADIUS = 6.0        # shoulder capsule radius, cm
HEAD_RADIUS = 9.0   # head sphere radius, cm
HAIR_LENGTH = 32.0  # cm
RING = 16           # vertices around the capsule
CAP_RINGS = 4       # rings per hemispherical end


def ease(t):
    return t * t * (3 - 2 * t)


def capsule(frame, frames):
    """The shoulder capsule at `frame` (1..frames): ends a, b (cm) and radius."""
    s = ease((frame - 1) / max(1, frames - 1))
    y, z = -26.0 + 3.0 * s, 4.0 - 6.0 * s    # rises 3 cm and comes back 6 cm under the hair
    half = 16.0 + 1.0 * s                    # stretches by 2 cm
    tilt = 2.0 * s                           # the left shoulder rises 2 cm more than the right
    return (-half, y + tilt, z), (half, y - tilt * 0.5, z), RADIUS


def capsule_mesh(a, b, r):
    """A closed triangle mesh inscribed in the capsule: the same topology for every a, b."""
    ax = [b[i] - a[i] for i in range(3)]
    length = math.sqrt(sum(c * c for c in ax))
    u = [c / length for c in ax]
    # A frame (u, v, w) about the axis; v close to +Y.
    up = (0.0, 1.0, 0.0)
    d = sum(up[i] * u[i] for i in range(3))
    v = [up[i] - d * u[i] for i in range(3)]
    n = math.sqrt(sum(c * c for c in v))
    v = [c / n for c in v]
    w = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    verts, rings = [], []
    # Rings from the a end's pole to the b end's pole.
    profile = []  # (centre point, along-axis offset, ring radius)
    for k in range(1, CAP_RINGS + 1):
        ang = math.pi / 2 * (1 - k / CAP_RINGS)
        profile.append((a, -r * math.sin(ang), r * math.cos(ang)))
    for k in range(CAP_RINGS, 0, -1):
        ang = math.pi / 2 * (1 - k / CAP_RINGS)
        profile.append((b, r * math.sin(ang), r * math.cos(ang)))
    for centre, off, rr in profile:
        ring = []
        for j in range(RING):
            t = 2 * math.pi * j / RING
            p = [centre[i] + u[i] * off + rr * (math.cos(t) * v[i] + math.sin(t) * w[i]) for i in range(3)]
            ring.append(len(verts))
            verts.append(p)
        rings.append(ring)
    pa = len(verts)
    verts.append([a[i] - u[i] * r for i in range(3)])
    pb = len(verts)
    verts.append([b[i] + u[i] * r for i in range(3)])
    tris = []
    for j in range(RING):
        tris.append((pa, rings[0][(j + 1) % RING], rings[0][j]))
        tris.append((pb, rings[-1][j], rings[-1][(j + 1) % RING]))
    for k in range(len(rings) - 1):
        for j in range(RING):
            p0, p1 = rings[k][j], rings[k][(j + 1) % RING]
            q0, q1 = rings[k + 1][j], rings[k + 1][(j + 1) % RING]
            tris.append((p0, p1, q1))
            tris.append((p0, q1, q0))
    return verts, tris


def write_obj(path, verts, tris, name):
    with open(path, "w") as f:
        f.write("o %s\n" % name)
        for p in verts:
            f.write("v %.4f %.4f %.4f\n" % tuple(p))
        for t in tris:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def head_point(theta, phi, r=HEAD_RADIUS):
    return [r * math.sin(theta) * math.cos(phi), r * math.cos(theta), r * math.sin(theta) * math.sin(phi)]


def scalp(nt=10, nphi=14):
    """The back of the head: polar angle 25-105 degrees, azimuth 195-345 (z < 0 is the back)."""
    t0, t1, p0, p1 = math.radians(25), math.radians(105), math.radians(195), math.radians(345)
    verts, tris = [], []
    for i in range(nt + 1):
        for j in range(nphi + 1):
            verts.append(head_point(t0 + (t1 - t0) * i / nt, p0 + (p1 - p0) * j / nphi))
    for i in range(nt):
        for j in range(nphi):
            a, b = i * (nphi + 1) + j, i * (nphi + 1) + j + 1
            c, d = a + nphi + 1, b + nphi + 1
            tris.append((a, b, d))
            tris.append((a, d, c))
    return verts, tris


def resample(path, samples):
    """`samples` points evenly spaced along the polyline `path`."""
    seg = [math.dist(path[i], path[i + 1]) for i in range(len(path) - 1)]
    total, out, i, acc = sum(seg), [], 0, 0.0
    for k in range(samples):
        s = total * k / (samples - 1)
        while i < len(seg) - 1 and acc + seg[i] < s:
            acc += seg[i]
            i += 1
        t = 0.0 if seg[i] == 0 else min(1.0, (s - acc) / seg[i])
        out.append([path[i][c] + (path[i + 1][c] - path[i][c]) * t for c in range(3)])
    return out


def guides(nx, ny, samples=16):
    """Guide strands: out of the scalp along its normal, out over the head's silhouette, down."""
    t0, t1, p0, p1 = math.radians(32), math.radians(98), math.radians(205), math.radians(335)
    strands = []
    for i in range(ny):
        for j in range(nx):
            th = t0 + (t1 - t0) * (i + 0.5) / ny
            ph = p0 + (p1 - p0) * (j + 0.5) / nx
            root = head_point(th, ph)
            nrm = [c / HEAD_RADIUS for c in root]
            out = [root[k] + 1.0 * nrm[k] for k in range(3)]
            path = [root, out]
            rho = math.hypot(out[0], out[2])
            if rho < HEAD_RADIUS + 1.0:  # clear the head before hanging down
                f = (HEAD_RADIUS + 1.0) / rho
                path.append([out[0] * f, out[1], out[2] * f])
            used = sum(math.dist(path[k], path[k + 1]) for k in range(len(path) - 1))
            end = path[-1]
            path.append([end[0], end[1] - (HAIR_LENGTH - used), end[2]])
            strands.append(resample(path, samples))
    return strands


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--guides-x", type=int, default=10, help="guides across (x 6 down)")
    ap.add_argument("--dense", type=int, default=3000, help="dense strands grown from the guides")
    ap.add_argument("--voxel", type=float, default=0, help="level-set voxel, cm (0: automatic)")
    ap.add_argument("--method", default="sr")
    ap.add_argument("--attach", default="deforming", help="the body's attach (static: a rigid, unmoving body)")
    o = ap.parse_args()
    os.makedirs(os.path.join(o.out, "body"), exist_ok=True)
    a, b, r = capsule(1, o.frames)
    write_obj(os.path.join(o.out, "body_rest.obj"), *capsule_mesh(a, b, r), "body")
    for f in range(1, o.frames + 1):
        a, b, r = capsule(f, o.frames)
        write_obj(os.path.join(o.out, "body", "body.%04d.obj" % f), *capsule_mesh(a, b, r), "body")
    write_obj(os.path.join(o.out, "scalp.obj"), *scalp(), "scalp")
    with open(os.path.join(o.out, "guides.obj"), "w") as f:
        n = 0
        for s in guides(o.guides_x, 6):
            for p in s:
                f.write("v %.4f %.4f %.4f\n" % tuple(p))
            f.write("l " + " ".join(str(n + k + 1) for k in range(len(s))) + "\n")
            n += len(s)
    body = {"name": "body", "type": "mesh", "mesh": "body_rest.obj", "attach": o.attach}
    if o.attach == "deforming":
        body["sequence"] = "body/body.####.obj"
    if o.voxel > 0:
        body["voxel_size"] = o.voxel
    import json
    scene = {
        "hairsr_scene": 1,
        "metres_per_unit": 0.01,
        "frames": {"start": 1, "end": o.frames, "fps": 24},
        "scalp": {"mesh": "scalp.obj"},
        "groom": {"file": "guides.obj", "format": "obj"},
        "guides": {"substeps": 4},
        "colliders": [
            {"name": "head", "type": "sphere", "center": [0, 0, 0], "radius": HEAD_RADIUS - 0.3, "attach": "static"},
            body,
        ],
        "upres": {"groom_role": "guides", "dense_count": o.dense, "method": o.method},
        "output": "shoulders.abc",
    }
    with open(os.path.join(o.out, "scene.json"), "w") as f:
        json.dump(scene, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
