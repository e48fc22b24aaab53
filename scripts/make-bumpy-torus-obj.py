#!/usr/bin/env python3
# A large OBJ for `tessera bench load` (docs/performance.md, "Loading meshes"): a bumpy torus as a
# scanner's exporter writes one, v and f lines only with six decimals. N x N quads make 2 N^2
# triangles; N = 660 gives 871,200 triangles in 32.7 MB, the size of issue 16's scan.
# Usage: scripts/make-bumpy-torus-obj.py [N] [OUT.obj]
import math
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 660
out = sys.argv[2] if len(sys.argv) > 2 else "scan.obj"
R, r = 1.0, 0.35
with open(out, "w") as f:
    f.write("# bumpy torus, %d triangles\n" % (2 * n * n))
    lines = []
    for i in range(n):
        u = 2 * math.pi * i / n
        for j in range(n):
            v = 2 * math.pi * j / n
            bump = 1 + 0.03 * math.sin(7 * u) * math.sin(11 * v) + 0.01 * math.sin(37 * u + 23 * v)
            rr = r * bump
            x = (R + rr * math.cos(v)) * math.cos(u)
            y = rr * math.sin(v)
            z = (R + rr * math.cos(v)) * math.sin(u)
            lines.append("v %.6f %.6f %.6f\n" % (x, y, z))
    f.writelines(lines)
    lines = []
    for i in range(n):
        for j in range(n):
            a = i * n + j + 1
            b = ((i + 1) % n) * n + j + 1
            c = ((i + 1) % n) * n + (j + 1) % n + 1
            d = i * n + (j + 1) % n + 1
            lines.append("f %d %d %d\nf %d %d %d\n" % (a, b, c, a, c, d))
    f.writelines(lines)
