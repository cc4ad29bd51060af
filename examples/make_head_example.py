#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Generates examples/01_head_shake: a head, its scalp patch, a dense groom and a scene.

The files are committed; this script documents how they were made and remakes them
(deterministic from the seed). Plain Python 3, no packages.

  python3 examples/make_head_example.py [--strands 3000] [--points 24]
"""
import argparse
import math
import os
import random
import struct
import json

HEAD_CENTRE = (0.0, 1.6, 0.0)   # metres
HEAD_RADIUS = 0.1


def sphere_point(theta, phi):
    # theta from +y (top) down, phi around y
    s = math.sin(theta)
    return (HEAD_CENTRE[0] + HEAD_RADIUS * s * math.cos(phi),
            HEAD_CENTRE[1] + HEAD_RADIUS * math.cos(theta),
            HEAD_CENTRE[2] + HEAD_RADIUS * s * math.sin(phi))


def uv_sphere(rings, segments, theta_max=math.pi):
    """Vertices and triangles of a UV sphere (or a cap down to theta_max)."""
    verts = [sphere_point(0.0, 0.0)]
    for r in range(1, rings + 1):
        theta = theta_max * r / rings
        for s in range(segments):
            verts.append(sphere_point(theta, 2 * math.pi * s / segments))
    closed = theta_max >= math.pi - 1e-9
    if closed:
        verts = verts[:1 + (rings - 1) * segments] + [sphere_point(math.pi, 0.0)]
    tris = []
    for s in range(segments):
        tris.append((0, 1 + (s + 1) % segments, 1 + s))
    ring_count = rings - 1 if closed else rings
    for r in range(ring_count - 1):
        a0 = 1 + r * segments
        b0 = 1 + (r + 1) * segments
        for s in range(segments):
            a, a1 = a0 + s, a0 + (s + 1) % segments
            b, b1 = b0 + s, b0 + (s + 1) % segments
            tris.append((a, a1, b1))
            tris.append((a, b1, b))
    if closed:
        last = len(verts) - 1
        a0 = 1 + (rings - 2) * segments
        for s in range(segments):
            tris.append((a0 + s, a0 + (s + 1) % segments, last))
    return verts, tris


def write_obj(path, name, verts, tris):
    with open(path, "w") as f:
        f.write("# hairsr example mesh, metres\n")
        f.write("o %s\n" % name)
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % v)
        for t in tris:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


def sub(a, b): return (a[0] - b[0], a[1] - b[1], a[2] - b[2])
def add(a, b): return (a[0] + b[0], a[1] + b[1], a[2] + b[2])
def mul(a, s): return (a[0] * s, a[1] * s, a[2] * s)
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a):
    l = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    return (a[0] / l, a[1] / l, a[2] / l)


def grow_groom(rng, scalp_verts, scalp_tris, strands, points):
    areas = []
    total = 0.0
    for t in scalp_tris:
        a, b, c = (scalp_verts[i] for i in t)
        n = cross(sub(b, a), sub(c, a))
        total += 0.5 * math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
        areas.append(total)
    out = []
    for _ in range(strands):
        x = rng.random() * total
        lo, hi = 0, len(areas) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if areas[mid] < x:
                lo = mid + 1
            else:
                hi = mid
        a, b, c = (scalp_verts[i] for i in scalp_tris[lo])
        u, v = rng.random(), rng.random()
        if u + v > 1:
            u, v = 1 - u, 1 - v
        root = add(a, add(mul(sub(b, a), u), mul(sub(c, a), v)))
        normal = norm(sub(root, HEAD_CENTRE))
        # Push the root onto the sphere so strands start on the surface.
        root = add(HEAD_CENTRE, mul(normal, HEAD_RADIUS))
        length = 0.12 + 0.10 * rng.random()          # 12-22 cm
        curl_amp = 0.004 * rng.random()               # up to 4 mm wave
        curl_freq = 2 + 4 * rng.random()
        phase = rng.random() * 2 * math.pi
        side = norm(cross(normal, (0.0, 1.0, 0.0 + 1e-3)))
        seg = length / (points - 1)
        p = root
        d = normal
        pts = [root]
        for j in range(1, points):
            # Bend from the normal toward gravity, as combed hair falls over the head.
            t = j / (points - 1)
            target = norm(add(mul(normal, max(0.0, 1.0 - 2.2 * t)), (0.0, -1.0 * min(1.0, 1.6 * t), 0.0)))
            d = norm(add(mul(d, 0.7), mul(target, 0.3)))
            p = add(p, mul(d, seg))
            # Keep clear of the head: hair falls outside the skull.
            r = sub(p, HEAD_CENTRE)
            rl = math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
            if rl < HEAD_RADIUS * 1.04:
                p = add(HEAD_CENTRE, mul(r, HEAD_RADIUS * 1.04 / rl))
            wave = mul(side, curl_amp * math.sin(curl_freq * 2 * math.pi * t + phase))
            pts.append(add(p, wave))
        out.append(pts)
    return out


def write_cyhair(path, strands, width):
    points = sum(len(s) for s in strands)
    with open(path, "wb") as f:
        header = b"HAIR" + struct.pack("<IIIIfff", len(strands), points, 1 | 2, 0, width, 1.0, 0.0)
        header += struct.pack("<ff", 0.0, 0.0)
        info = b"hairsr example groom (metres)"
        header += info + b"\0" * (88 - len(info))
        assert len(header) == 128
        f.write(header)
        f.write(struct.pack("<%dH" % len(strands), *[len(s) - 1 for s in strands]))
        for s in strands:
            for p in s:
                f.write(struct.pack("<fff", *p))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--strands", type=int, default=3000)
    ap.add_argument("--points", type=int, default=24)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "01_head_shake"))
    a = ap.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    hv, ht = uv_sphere(24, 48)
    write_obj(os.path.join(a.out, "head.obj"), "head", hv, ht)
    # The scalp: a cap of 70 degrees tilted 30 degrees toward the back (-z), so the face (+z)
    # stays clear.
    sv, st = uv_sphere(8, 48, theta_max=math.radians(70))
    tilt = math.radians(30)
    def tilt_back(v):
        x, y, z = v[0] - HEAD_CENTRE[0], v[1] - HEAD_CENTRE[1], v[2] - HEAD_CENTRE[2]
        y2 = y * math.cos(tilt) + z * math.sin(tilt)
        z2 = -y * math.sin(tilt) + z * math.cos(tilt)
        return (x + HEAD_CENTRE[0], y2 + HEAD_CENTRE[1], z2 + HEAD_CENTRE[2])
    sv = [tilt_back(v) for v in sv]
    write_obj(os.path.join(a.out, "scalp.obj"), "scalp", sv, st)
    groom = grow_groom(rng, sv, st, a.strands, a.points)
    write_cyhair(os.path.join(a.out, "groom.hair"), groom, 0.00008)
    keys = []
    for i, f in enumerate(range(1, 49, 6)):
        angle = 35.0 * math.sin(2 * math.pi * (f - 1) / 24.0)
        keys.append({"frame": f, "rotation_euler_deg": [0.0, round(angle, 3), 0.0]})
    scene = {
        "hairsr_scene": 1,
        "metres_per_unit": 1.0,
        "frames": {"start": 1, "end": 48, "fps": 24},
        "scalp": {"mesh": "scalp.obj"},
        "groom": {"file": "groom.hair", "format": "hair", "samples": 16},
        "colliders": [{"name": "head", "type": "mesh", "mesh": "head.obj", "attach": "head"},
                      {"name": "neck", "type": "capsule", "a": [0.0, 1.35, -0.01], "b": [0.0, 1.52, -0.01],
                       "radius": 0.05, "attach": "head"}],
        "head_motion": {"pivot": [0.0, 1.5, 0.0], "keys": keys},
        "upres": {"guide_ratio": 0.1, "lr_size": 16, "hr_size": 32, "method": "sr"},
        "output": "head_shake.abc",
    }
    with open(os.path.join(a.out, "scene.json"), "w") as f:
        json.dump(scene, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
