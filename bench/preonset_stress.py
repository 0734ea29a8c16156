#!/usr/bin/env python3
"""preonset_stress.py — the in-plane tension of a run's VTK snapshot, layer by layer.

usage: preonset_stress.py RUN_DIR/lattice_<t>.vtu [more ...]   (Debian's python3-meshio)

For the x- and y-direction nearest-neighbour springs lying in one layer Z (both ends at
Z, not broken), prints per Z: their mean force / F_c, the 99th percentile and the maximum;
for a free sample also the mean in the layer's interior (at least N/4 nodes from every
side) against its outer ring (within 2 nodes of a side). The positive forces are
tension. The snapshot holds only the springs with |f| >= 0.3 F_c, so the forces are
recomputed from its node positions and theta_L: f = k1 (|r| - a0 (1 + kappa (theta_L(Z)
- theta_S))) for an in-plane n.n. spring (eq. eqna0), with the period across a periodic
seam; the listed springs check the recomputation. The snapshot's run directory gives
N_x, N_y, N_z, k1, kappa, theta_S, F_c and boundary_xy."""
import configparser, os, sys
import numpy as np
import meshio

def params(run_dir):
    c = configparser.ConfigParser(inline_comment_prefixes=('#',))
    with open(os.path.join(run_dir, 'params.ini')) as f:
        c.read_string(''.join(l for l in f if not l.startswith('#') or l.startswith('[')))
    L = c['lattice']
    E = c['elastic']
    return (int(L['N_x']), int(L['N_y']), int(L['N_z']), L['boundary_xy'].strip(), float(E['F_c']),
            float(E['k1']), float(E['kappa']), float(c['water']['theta_S']))

def layer_table(path):
    run_dir = os.path.dirname(path) or '.'
    Nx, Ny, Nz, bxy, Fc, k1, kappa, theta_S = params(run_dir)
    per = bxy == 'periodic'
    nx, ny, nz = (Nx, Ny, Nz + 1) if per else (Nx + 1, Ny + 1, Nz + 1)
    m = meshio.read(path)
    P = m.points.reshape(nz, ny, nx, 3)
    theta = np.asarray(m.point_data['theta_L']).reshape(nz, ny, nx)[:, 0, 0]
    rest = 1.0 + kappa * (theta - theta_S)
    period = m.field_data['period'] if per else None
    # broken in-plane n.n. springs, from the listed cells: (axis, Z, Y, X) of the first end
    cells = m.cells_dict['line']
    broken = np.asarray(m.cell_data_dict['broken']['line']).astype(bool)
    listed_f = np.asarray(m.cell_data_dict['force']['line'], dtype=float)
    mask = np.zeros((2, nz, ny, nx), dtype=bool)
    listed = []
    for (a, b), br, fl in zip(cells, broken, listed_f):
        Za, Ya, Xa = a // (nx * ny), (a // nx) % ny, a % nx
        Zb, Yb, Xb = b // (nx * ny), (b // nx) % ny, b % nx
        if Za != Zb:
            continue
        if Ya == Yb and (Xb - Xa) % nx == 1:
            ax = 0
        elif Xa == Xb and (Yb - Ya) % ny == 1:
            ax = 1
        else:
            continue
        if br:
            mask[ax, Za, Ya, Xa] = True
        elif len(listed) < 2000:
            listed.append((ax, Za, Ya, Xa, fl))
    F = []
    for ax in (0, 1):
        far = np.roll(P, -1, axis=2 - ax)
        d = far - P
        if per:
            d[..., ax] += np.where(d[..., ax] < 0, period[ax], 0.0)  # the seam's image
        else:  # no far end past the last node
            d = d[:, :, :-1] if ax == 0 else d[:, :-1, :]
        f = k1 * (np.linalg.norm(d, axis=-1) - rest[:, None, None])
        F.append(f)
    err = max((abs(F[ax][Z, Y, X] - fl) for ax, Z, Y, X, fl in listed), default=float('nan'))
    print(f'# {path}: {Nx}x{Ny}x{Nz} {bxy}; x/y n.n. springs in layer Z, unbroken; force / F_c; '
          f'recomputed forces against the {len(listed)} listed ones: max |diff| {err / Fc:.1e} F_c')
    head = 'Z\tn\tmean\tp99\tmax'
    if not per:
        head += '\tmean_interior\tmean_ring'
    print(head)
    for Z in range(nz):
        vals, inn, ring = [], [], []
        for ax in (0, 1):
            f = F[ax][Z] / Fc
            ok = ~mask[ax, Z][:f.shape[0], :f.shape[1]]
            vals.append(f[ok])
            if not per:
                Y, X = np.indices(f.shape)
                side = np.minimum.reduce([X, Y, nx - 1 - X, ny - 1 - Y])
                inn.append(f[ok & (side >= min(nx, ny) // 4)])
                ring.append(f[ok & (side <= 2)])
        v = np.concatenate(vals)
        row = f'{Z}\t{v.size}\t{v.mean():.4f}\t{np.percentile(v, 99):.4f}\t{v.max():.4f}'
        if not per:
            row += f'\t{np.concatenate(inn).mean():.4f}\t{np.concatenate(ring).mean():.4f}'
        print(row)

for p in sys.argv[1:]:
    layer_table(p)
