#!/usr/bin/env python3
"""make_data.py -- write the dryfrac spring network (paper Sec. II.A, eqs. eqna0-eqna2)
as a LAMMPS data file (atom_style bond) plus a bond_coeff include for a theta centre.

Bond types: one per (spring class, layer): nn in-plane (Z), nn vertical (Z..Z+1),
nnn in-plane (Z), nnn inclined (Z..Z+1). LAMMPS harmonic E = K (r - r0)^2, so
K = k/2 gives dryfrac's 1/2 k (|r| - a)^2 (eqnEne).

usage: make_data.py N data.lmp                    -> network (undeformed positions)
       make_data.py N coeffs.in --centre C        -> bond_coeff lines for theta centre C (N = N_z)
       make_data.py N data.lmp --periodic NX NY [BROKEN]
                                                  -> laterally periodic network (lattice.boundary_xy =
                                                     periodic): NX x NY nodes per layer, N+1 layers,
                                                     periods NX, NY; for `boundary p p f`; BROKEN: a
                                                     file of "X Y Z d" lines, springs left out
       make_data.py N theta.tsv --theta C         -> dryfrac's --theta table for centre C
"""
import math
import sys

K1, K2, KAPPA, THETA_S = 1.0, 0.5, 0.2, 0.5
DIRS = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, -1, 0), (1, 0, 1), (1, 0, -1), (0, 1, 1), (0, 1, -1)]


def theta(Z, c):
    return 0.05 + 0.45 / (1.0 + math.exp(-(Z - c) / 1.5))


def btype(N, d, Z, dz):
    """1-based bond type for direction d starting in layer Z."""
    nz = N + 1
    if d < 2:
        return 1 + Z                       # nn in-plane
    if d == 2:
        return 1 + nz + Z                  # nn vertical, layers Z..Z+1
    if d < 5:
        return 1 + 2 * nz + Z              # nnn in-plane
    zlo = Z if dz > 0 else Z - 1           # nnn inclined between zlo, zlo+1
    return 1 + 3 * nz + zlo


def ntypes(N):
    return 4 * (N + 1)


def coeffs(N, c, out):
    nz = N + 1
    with open(out, "w") as f:
        for Z in range(nz):
            th = theta(Z, c)
            th2 = theta(min(Z + 1, N), c)
            a_in = 1.0 + KAPPA * (th - THETA_S)
            a_v = 1.0 + KAPPA * (0.5 * (th + th2) - THETA_S)
            f.write("bond_coeff %d %.17g %.17g\n" % (1 + Z, K1 / 2, a_in))
            f.write("bond_coeff %d %.17g %.17g\n" % (1 + nz + Z, K1 / 2, a_v))
            f.write("bond_coeff %d %.17g %.17g\n" % (1 + 2 * nz + Z, K2 / 2, math.sqrt(2) * a_in))
            f.write("bond_coeff %d %.17g %.17g\n" % (1 + 3 * nz + Z, K2 / 2, math.sqrt(2) * a_v))


def data(N, out):
    s = N + 1
    node = lambda X, Y, Z: 1 + X + s * (Y + s * Z)
    bonds = []
    for d, (dx, dy, dz) in enumerate(DIRS):
        for Z in range(s):
            for Y in range(s):
                for X in range(s):
                    X2, Y2, Z2 = X + dx, Y + dy, Z + dz
                    if 0 <= X2 < s and 0 <= Y2 < s and 0 <= Z2 < s:
                        bonds.append((btype(N, d, Z, dz), node(X, Y, Z), node(X2, Y2, Z2)))
    with open(out, "w") as f:
        f.write("dryfrac spring network N=%d\n\n%d atoms\n%d bonds\n1 atom types\n%d bond types\n\n" %
                (N, s ** 3, len(bonds), ntypes(N)))
        f.write("-2 %d xlo xhi\n-2 %d ylo yhi\n-2 %d zlo zhi\n\nMasses\n\n1 1.0\n\nAtoms # bond\n\n" % (N + 2, N + 2, N + 2))
        for Z in range(s):
            for Y in range(s):
                for X in range(s):
                    f.write("%d 1 1 %d %d %d\n" % (node(X, Y, Z), X, Y, Z))
        f.write("\nBonds\n\n")
        for i, (t, a, b) in enumerate(bonds):
            f.write("%d %d %d %d\n" % (i + 1, t, a, b))


def data_periodic(N, nx, ny, out, broken=frozenset()):
    """Springs wrap in x and y (node nx is node 0), z is free: the bonds of every slot
    of dryfrac's periodic stencil (src/lattice/stencil.h); LAMMPS takes the minimum
    image, which is the stencil's image for nx, ny >= 3."""
    s = N + 1
    node = lambda X, Y, Z: 1 + X + nx * (Y + ny * Z)
    bonds = []
    for d, (dx, dy, dz) in enumerate(DIRS):
        for Z in range(s):
            for Y in range(ny):
                for X in range(nx):
                    Z2 = Z + dz
                    if 0 <= Z2 < s and (X, Y, Z, d) not in broken:
                        bonds.append((btype(N, d, Z, dz), node(X, Y, Z), node((X + dx) % nx, (Y + dy) % ny, Z2)))
    with open(out, "w") as f:
        f.write("dryfrac periodic spring network %dx%dx%d\n\n%d atoms\n%d bonds\n1 atom types\n%d bond types\n\n" %
                (nx, ny, N, nx * ny * s, len(bonds), ntypes(N)))
        f.write("-0.5 %.17g xlo xhi\n-0.5 %.17g ylo yhi\n-2 %d zlo zhi\n\nMasses\n\n1 1.0\n\nAtoms # bond\n\n" %
                (nx - 0.5, ny - 0.5, N + 2))
        for Z in range(s):
            for Y in range(ny):
                for X in range(nx):
                    f.write("%d 1 1 %d %d %d\n" % (node(X, Y, Z), X, Y, Z))
        f.write("\nBonds\n\n")
        for i, (t, a, b) in enumerate(bonds):
            f.write("%d %d %d %d\n" % (i + 1, t, a, b))


def theta_table(N, c, out):
    with open(out, "w") as f:
        f.write("Z\ttheta_L\n")
        for Z in range(N + 1):
            f.write("%d\t%.17g\n" % (Z, theta(Z, c)))


if __name__ == "__main__":
    N = int(sys.argv[1])
    if len(sys.argv) > 3 and sys.argv[3] == "--periodic":
        br = frozenset()
        if len(sys.argv) > 6:
            br = frozenset(tuple(int(v) for v in l.split()) for l in open(sys.argv[6])
                           if l.strip() and not l.startswith("#"))
        data_periodic(N, int(sys.argv[4]), int(sys.argv[5]), sys.argv[2], br)
    elif len(sys.argv) > 3 and sys.argv[3] == "--theta":
        theta_table(N, float(sys.argv[4]), sys.argv[2])
    elif len(sys.argv) > 3 and sys.argv[3] == "--centre":
        coeffs(N, float(sys.argv[4]), sys.argv[2])
    else:
        data(N, sys.argv[2])
