#!/usr/bin/env python3
"""Writes the small binary STL meshes of scara4.urdf (in metres, link frames).

Stand-ins for the CAD export's meshes: boxes and cylinders, a few hundred triangles each.
Run from this directory: python3 make_meshes.py
"""
import math
import struct


def box(x0, x1, y0, y1, z0, z1):
    v = [(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, c, d in quads:
        tris.append((v[a], v[b], v[c]))
        tris.append((v[a], v[c], v[d]))
    return tris


def cylinder(cx, cy, z0, z1, r, n=24):
    tris = []
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        p0 = (cx + r * math.cos(a0), cy + r * math.sin(a0))
        p1 = (cx + r * math.cos(a1), cy + r * math.sin(a1))
        tris.append(((cx, cy, z1), (p0[0], p0[1], z1), (p1[0], p1[1], z1)))
        tris.append(((cx, cy, z0), (p1[0], p1[1], z0), (p0[0], p0[1], z0)))
        tris.append(((p0[0], p0[1], z0), (p1[0], p1[1], z0), (p1[0], p1[1], z1)))
        tris.append(((p0[0], p0[1], z0), (p1[0], p1[1], z1), (p0[0], p0[1], z1)))
    return tris


def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    u = (bx - ax, by - ay, bz - az)
    w = (cx - ax, cy - ay, cz - az)
    n = (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])
    m = math.sqrt(sum(c * c for c in n)) or 1.0
    return tuple(c / m for c in n)


def write(name, tris):
    with open(f"meshes/{name}.STL", "wb") as f:
        header = f"pathtrack scara4 {name}".encode().ljust(80, b" ")
        f.write(header)
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", *normal(t)))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(struct.pack("<H", 0))


# The pedestal: a column up to the shoulder (joint1 at z = 0.35 m).
write("base_link", cylinder(0, 0, 0.0, 0.33, 0.07) + box(-0.12, 0.12, -0.12, 0.12, 0.0, 0.02))
# A cable cover on the pedestal (decorative sub-link).
write("base_cover", box(-0.03, 0.03, -0.09, -0.06, 0.05, 0.30))
# Link 1: 0.25 m between the axes.
write("link1", cylinder(0, 0, -0.02, 0.04, 0.06) + box(0, 0.25, -0.04, 0.04, -0.015, 0.035)
      + cylinder(0.25, 0, -0.02, 0.04, 0.05))
write("link1_cover", box(0.04, 0.21, -0.035, 0.035, 0.0, 0.01))
# Link 2: 0.2 m to the quill, with the motor housing of joints 3 and 4.
write("link2", cylinder(0, 0, 0.04, 0.10, 0.05) + box(0, 0.2, -0.035, 0.035, 0.05, 0.09)
      + cylinder(0.2, 0, 0.04, 0.10, 0.04))
write("link2_cover", box(0.12, 0.24, -0.04, 0.04, 0.10, 0.17))
# The quill (ball screw spline), moving along −z through link 2.
write("quill", cylinder(0, 0, -0.15, 0.20, 0.01, 16))
# The wrist flange and a gripper.
write("wrist", cylinder(0, 0, -0.03, 0.0, 0.025))
write("gripper", box(-0.015, 0.045, -0.02, 0.02, -0.05, 0.0))
