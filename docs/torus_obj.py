"""Writes a closed torus mesh as .obj (quads): ring radius R, tube radius r, centre height z.

/usr/bin/python3 torus_obj.py OUT.obj [R r z]
"""
import math
import sys


def main():
    out = sys.argv[1]
    ring, tube, height = (float(x) for x in (sys.argv[2:5] if len(sys.argv) >= 5 else (20, 7, 10)))
    nu, nv = 64, 32
    with open(out, "w") as f:
        for i in range(nu):
            for j in range(nv):
                u, v = 2 * math.pi * i / nu, 2 * math.pi * j / nv
                w = ring + tube * math.cos(v)
                f.write("v %.6f %.6f %.6f\n" % (w * math.cos(u), w * math.sin(u),
                                                 tube * math.sin(v) + height))
        for i in range(nu):
            for j in range(nv):
                a, b = i * nv + j + 1, ((i + 1) % nu) * nv + j + 1
                c, d = ((i + 1) % nu) * nv + (j + 1) % nv + 1, i * nv + (j + 1) % nv + 1
                f.write("f %d %d %d %d\n" % (a, b, c, d))


main()
