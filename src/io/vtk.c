/* vtk.c — ASCII VTK XML UnstructuredGrid writer of the spring lattice
 * (positions, theta_L, per-spring force of eq. 3, broken flags). */
#include "io/vtk.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int keep(const lattice *L, size_t sid, double thr)
{
    if (!lattice_slot_valid(L, sid))
        return 0;
    if (lattice_is_broken(L, sid) || thr <= 0.0)
        return 1;
    return fabs(lattice_spring_force(L, sid)) >= thr;
}

int vtk_write_lattice(const char *path, const lattice *L, const double *theta_nodes, double thr, df_error *e)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return df_error_set(e, DF_EIO, "cannot write VTK file '%s': %s", path, strerror(errno));
    const size_t n = lattice_n_nodes(L), ns = lattice_n_slots(L);
    size_t ncell = 0;
    for (size_t s = 0; s < ns; s++)
        ncell += keep(L, s, thr);
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    const double *x = lattice_positions_const(L);
    const double *th = lattice_theta(L);
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n",
            n, ncell);
    fprintf(f, "      <PointData Scalars=\"theta_L\">\n        <DataArray type=\"Float64\" Name=\"theta_L\" format=\"ascii\">\n");
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%.9g\n", theta_nodes ? theta_nodes[i] : th[i / ((size_t)sx * sy)]);
    fprintf(f, "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                const double *r = x + 3 * lattice_node(L, X, Y, Z);
                fprintf(f, "%.9g %.9g %.9g\n", r[0] - X, r[1] - Y, r[2] - Z);
            }
    fprintf(f, "        </DataArray>\n      </PointData>\n      <CellData Scalars=\"force\">\n"
               "        <DataArray type=\"Float64\" Name=\"force\" format=\"ascii\">\n");
    for (size_t s = 0; s < ns; s++)
        if (keep(L, s, thr))
            fprintf(f, "%.9g\n", lattice_is_broken(L, s) ? 0.0 : lattice_spring_force(L, s));
    fprintf(f, "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"broken\" format=\"ascii\">\n");
    for (size_t s = 0; s < ns; s++)
        if (keep(L, s, thr))
            fprintf(f, "%d\n", lattice_is_broken(L, s));
    fprintf(f, "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"direction\" format=\"ascii\">\n");
    for (size_t s = 0; s < ns; s++)
        if (keep(L, s, thr))
            fprintf(f, "%d\n", (int)(s / n));
    fprintf(f, "        </DataArray>\n      </CellData>\n      <Points>\n"
               "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%.12g %.12g %.12g\n", x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    fprintf(f, "        </DataArray>\n      </Points>\n      <Cells>\n"
               "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (size_t s = 0; s < ns; s++)
        if (keep(L, s, thr)) {
            int X, Y, Z, d;
            lattice_spring_ends(L, s, &X, &Y, &Z, &d);
            size_t i = s % n, j = lattice_node(L, X + LAT_DIR[d][0], Y + LAT_DIR[d][1], Z + LAT_DIR[d][2]);
            fprintf(f, "%zu %zu\n", i, j);
        }
    fprintf(f, "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (size_t c = 1; c <= ncell; c++)
        fprintf(f, "%zu\n", 2 * c);
    fprintf(f, "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (size_t c = 0; c < ncell; c++)
        fputs("3\n", f); /* VTK_LINE */
    fprintf(f, "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    int bad = ferror(f);
    if (fclose(f) || bad)
        return df_error_set(e, DF_EIO, "error writing VTK file '%s' (disk full?)", path);
    return DF_OK;
}
