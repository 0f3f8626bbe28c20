#!/usr/bin/env python3
"""Write the rotating drum of repose's drum test as ASCII STL (metres), normals inward.

Drum: a horizontal cylinder of radius R = 0.04 m and length L = 0.024 m, axis along +y
through (0, 0, 0.04): inner bottom at z = 0, end walls at y = -L/2 and y = +L/2.

  meshes/shell.stl  the cylindrical shell: N_AZ = 128 facets round (sagitta
                    R (1 - cos(pi/128)) = 0.012 mm, 0.6 % of the 2 mm particle radius;
                    the 1 % bound, 0.02 mm, needs n >= 100), N_AX = 6 rings along y (4 mm)
  meshes/ends.stl   the two end disks, y = -L/2 and y = +L/2, rings every 10 mm out to R,
                    with the shell's 128 vertices on the rim (no gap at the corner)

Standard library only:  python3 mesh.py [out_dir]   (out_dir defaults to ./meshes beside
this script).
"""
import math
import os
import sys

R = 0.04          # drum radius, m
L = 0.024         # drum length along y, m
ZC = 0.04         # axis height (x = 0, z = ZC)
N_AZ = 128        # facets round the circumference
N_AX = 6          # facets along the axis on the shell
DR_END = 0.01     # ring spacing on the end disks, m


def point(r, phi, y):
    """Point at radius r and angle phi round the axis (phi from +x towards +z), at y."""
    return (r * math.cos(phi), y, ZC + r * math.sin(phi))


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def facet(out, a, b, c, inward):
    """Write triangle abc, its vertex order set so the normal (right hand) is along inward."""
    n = cross(sub(b, a), sub(c, a))
    if dot(n, inward) < 0:
        b, c = c, b
        n = (-n[0], -n[1], -n[2])
    m = math.sqrt(dot(n, n))
    n = (n[0] / m, n[1] / m, n[2] / m)
    out.write(" facet normal %.9e %.9e %.9e\n  outer loop\n" % n)
    for v in (a, b, c):
        out.write("   vertex %.9e %.9e %.9e\n" % v)
    out.write("  endloop\n endfacet\n")


def shell(out):
    out.write("solid shell\n")
    for i in range(N_AZ):
        p0 = 2 * math.pi * i / N_AZ
        p1 = 2 * math.pi * (i + 1) / N_AZ
        pm = 0.5 * (p0 + p1)
        inward = (-math.cos(pm), 0.0, -math.sin(pm))   # towards the axis
        for j in range(N_AX):
            y0 = -L / 2 + L * j / N_AX
            y1 = -L / 2 + L * (j + 1) / N_AX
            a, b = point(R, p0, y0), point(R, p1, y0)
            c, d = point(R, p1, y1), point(R, p0, y1)
            facet(out, a, b, c, inward)
            facet(out, a, c, d, inward)
    out.write("endsolid shell\n")


def ends(out):
    out.write("solid ends\n")
    nring = int(round(R / DR_END))
    radii = [R * k / nring for k in range(nring + 1)]
    for y, inward in ((-L / 2, (0.0, 1.0, 0.0)), (L / 2, (0.0, -1.0, 0.0))):
        centre = (0.0, y, ZC)
        for i in range(N_AZ):
            p0 = 2 * math.pi * i / N_AZ
            p1 = 2 * math.pi * (i + 1) / N_AZ
            facet(out, centre, point(radii[1], p0, y), point(radii[1], p1, y), inward)
            for k in range(1, nring):
                a, b = point(radii[k], p0, y), point(radii[k], p1, y)
                c, d = point(radii[k + 1], p1, y), point(radii[k + 1], p0, y)
                facet(out, a, b, c, inward)
                facet(out, a, c, d, inward)
    out.write("endsolid ends\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "meshes")
    os.makedirs(out_dir, exist_ok=True)
    for name, writer in (("shell.stl", shell), ("ends.stl", ends)):
        path = os.path.join(out_dir, name)
        with open(path, "w") as out:
            writer(out)
        print("%s: %d bytes" % (path, os.path.getsize(path)))
    print("sagitta R(1-cos(pi/%d)) = %.4f mm" % (N_AZ, 1e3 * R * (1 - math.cos(math.pi / N_AZ))))


if __name__ == "__main__":
    main()
