/* vtk.c — binary VTK XML UnstructuredGrid writer of the spring lattice
 * (positions, theta_L, per-spring force of eq. 3, broken flags): every array
 * raw in one <AppendedData> block, each preceded by its byte count (UInt64),
 * in the machine's byte order as the header states; indices as Int32 where they
 * fit. ParaView, VTK and meshio read it (tests/t_vtk.sh). */
#include "io/vtk.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* buffered binary output of the appended block */
typedef struct vtk_out {
    FILE *f;
    size_t n;
    unsigned char buf[1 << 16];
} vtk_out;

static void vtk_put(vtk_out *o, const void *p, size_t k)
{
    if (o->n + k > sizeof o->buf) {
        fwrite(o->buf, 1, o->n, o->f);
        o->n = 0;
    }
    memcpy(o->buf + o->n, p, k);
    o->n += k;
}

static void vtk_put_f64(vtk_out *o, double v) { vtk_put(o, &v, sizeof v); }
/* an index as Int32 where every index fits (half the bytes), else Int64 */
static void vtk_put_index(vtk_out *o, int wide, size_t v)
{
    if (wide)
        vtk_put(o, &(int64_t){(int64_t)v}, sizeof(int64_t));
    else
        vtk_put(o, &(int32_t){(int32_t)v}, sizeof(int32_t));
}
static void vtk_put_u8(vtk_out *o, unsigned v)
{
    uint8_t b = (uint8_t)v;
    vtk_put(o, &b, 1);
}

/* the byte count that opens each appended array */
static void vtk_put_size(vtk_out *o, size_t bytes) { vtk_put(o, &(uint64_t){bytes}, sizeof(uint64_t)); }

/* the arrays, in the order of the appended block: name, type, components, bytes per value, per cell? */
enum { A_THETA, A_DISP, A_FORCE, A_BROKEN, A_DIR, A_POINTS, A_CONN, A_OFF, A_TYPES, A_N };
typedef struct vtk_array {
    const char *name, *type;
    int comp, size, per_cell;
    const char *open; /* the XML that opens its group, before the group's first array */
} vtk_array;
static const vtk_array ARR[A_N] = {
    {"theta_L", "Float64", 1, 8, 0, "      <PointData Scalars=\"theta_L\">\n"},
    {"displacement", "Float64", 3, 8, 0, NULL},
    {"force", "Float64", 1, 8, 1, "      </PointData>\n      <CellData Scalars=\"force\">\n"},
    {"broken", "UInt8", 1, 1, 1, NULL},
    {"direction", "UInt8", 1, 1, 1, NULL},
    {NULL, "Float64", 3, 8, 0, "      </CellData>\n      <Points>\n"},
    {"connectivity", "Int64", 2, 8, 1, "      </Points>\n      <Cells>\n"},
    {"offsets", "Int64", 1, 8, 1, NULL},
    {"types", "UInt8", 1, 1, 1, NULL}};

static void vtk_array_tag(FILE *f, const vtk_array *arr, int a, size_t offset)
{
    fprintf(f, "        <DataArray type=\"%s\"", arr[a].type);
    if (arr[a].name)
        fprintf(f, " Name=\"%s\"", arr[a].name);
    if (arr[a].comp > 1 && a != A_CONN)
        fprintf(f, " NumberOfComponents=\"%d\"", arr[a].comp);
    fprintf(f, " format=\"appended\" offset=\"%zu\"/>\n", offset);
}

int vtk_write_lattice(const char *path, const lattice *L, const double *theta_nodes, double thr, df_error *e)
{
    const size_t n = lattice_n_nodes(L), ns = lattice_n_slots(L);
    size_t nc = 0;
    size_t *keep = malloc((ns + 1) * sizeof *keep);
    vtk_out *o = malloc(sizeof *o);
    if (!keep || !o) {
        free(keep);
        free(o);
        return df_error_set(e, DF_EMEM, "VTK '%s': out of memory", path);
    }
    /* kept cells: every broken spring, and the intact ones with |force| >= thr (thr <= 0: all) */
    for (size_t s = 0; s < ns; s++)
        if (lattice_slot_valid(L, s) &&
            (lattice_is_broken(L, s) || thr <= 0.0 || fabs(lattice_spring_force(L, s)) >= thr))
            keep[nc++] = s;
    FILE *f = fopen(path, "wb");
    if (!f) {
        free(keep);
        free(o);
        return df_error_set(e, DF_EIO, "cannot write VTK file '%s': %s", path, strerror(errno));
    }
    o->f = f;
    o->n = 0;
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    const double *x = lattice_positions_const(L);
    const double *th = lattice_theta(L);
    const uint16_t one = 1;
    int wide = n > INT32_MAX || 2 * nc > INT32_MAX;
    vtk_array arr[A_N];
    memcpy(arr, ARR, sizeof arr);
    arr[A_CONN].type = arr[A_OFF].type = wide ? "Int64" : "Int32";
    arr[A_CONN].size = arr[A_OFF].size = wide ? 8 : 4;
    size_t off[A_N], pos = 0;
    for (int a = 0; a < A_N; a++) {
        off[a] = pos;
        pos += sizeof(uint64_t) + (arr[a].per_cell ? nc : n) * (size_t)arr[a].comp * (size_t)arr[a].size;
    }
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"%s\" "
               "header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
            *(const uint8_t *)&one ? "LittleEndian" : "BigEndian");
    if (lattice_periodic(L)) {
        double per[2];
        lattice_periods(L, per);
        fprintf(f, "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"period\" NumberOfTuples=\"2\" "
                   "format=\"ascii\">%.17g %.17g</DataArray>\n    </FieldData>\n", per[0], per[1]);
    }
    fprintf(f, "    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", n, nc);
    for (int a = 0; a < A_N; a++) {
        if (arr[a].open)
            fputs(arr[a].open, f);
        vtk_array_tag(f, arr, a, off[a]);
    }
    fprintf(f, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _");
    vtk_put_size(o, n * 8);
    for (size_t i = 0; i < n; i++)
        vtk_put_f64(o, theta_nodes ? theta_nodes[i] : th[i / ((size_t)sx * sy)]);
    vtk_put_size(o, 3 * n * 8);
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                const double *r = x + 3 * lattice_node(L, X, Y, Z);
                vtk_put_f64(o, r[0] - X);
                vtk_put_f64(o, r[1] - Y);
                vtk_put_f64(o, r[2] - Z);
            }
    vtk_put_size(o, nc * 8);
    for (size_t c = 0; c < nc; c++)
        vtk_put_f64(o, lattice_is_broken(L, keep[c]) ? 0.0 : lattice_spring_force(L, keep[c]));
    for (int a = A_BROKEN; a <= A_DIR; a++) { /* the two UInt8 cell arrays */
        vtk_put_size(o, nc);
        for (size_t c = 0; c < nc; c++)
            vtk_put_u8(o, a == A_BROKEN ? (unsigned)lattice_is_broken(L, keep[c]) : (unsigned)(keep[c] / n));
    }
    vtk_put_size(o, 3 * n * 8);
    for (size_t i = 0; i < 3 * n; i++)
        vtk_put_f64(o, x[i]);
    vtk_put_size(o, 2 * nc * (size_t)arr[A_CONN].size);
    for (size_t c = 0; c < nc; c++) {
        vtk_put_index(o, wide, keep[c] % n);
        /* the far end's node (stencil.h): on periodic lattices a spring across the seam
         * joins the wrapped node, and the periods are stated in the FieldData */
        vtk_put_index(o, wide, lattice_spring_far(L, keep[c], NULL));
    }
    vtk_put_size(o, nc * (size_t)arr[A_OFF].size);
    for (size_t c = 1; c <= nc; c++)
        vtk_put_index(o, wide, 2 * c);
    vtk_put_size(o, nc);
    for (size_t c = 0; c < nc; c++)
        vtk_put_u8(o, 3); /* VTK_LINE */
    fwrite(o->buf, 1, o->n, f);
    fprintf(f, "\n  </AppendedData>\n</VTKFile>\n");
    free(keep);
    free(o);
    int bad = ferror(f);
    if (fclose(f) || bad)
        return df_error_set(e, DF_EIO, "error writing VTK file '%s' (disk full?)", path);
    return DF_OK;
}
