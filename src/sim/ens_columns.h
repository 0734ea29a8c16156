/* ens_columns.h — column statistics of an ensemble against depth, particle size and
 * drying-front speed (ens_columns.c; docs/polygons.md, docs/columns/). */
#ifndef DF_ENS_COLUMNS_H
#define DF_ENS_COLUMNS_H

#include <stddef.h>

#include "core/error.h"
#include "sim/ensemble.h"

/* DIR/ensemble_columns.tsv from every member's polygons.tsv and front.tsv: per sweep
 * value and plane Z, mean and standard error over the members (DF_EINPUT if a member
 * lacks them, or its planes differ from the first seed's). use (NULL: all members):
 * use[i] = 0 leaves member i out (not finished); a sweep value without a member
 * gets no rows, and the header says how many members were used. note (may be NULL):
 * one more # line, the options the members' tables were made with. */
int ens_columns_write(const char *dir, const ens_spec *sp, const unsigned char *use, const char *note, df_error *e);

/* The first time t_pass at which the front z_front(t) (rows t, zf) reaches depth z > 0,
 * linear between rows, and its speed v there (the slope between those two rows); both
 * NaN if it never does, or z <= 0. */
void ens_columns_front_passage(const double *t, const double *zf, size_t n, double z, double *t_pass, double *v);

#endif
