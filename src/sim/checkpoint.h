/* checkpoint.h — HDF5 checkpoints of a coupled run (issue: long runs).
 * ckpt_write is called by the time loop (src/sim) every run.checkpoint_every_h
 * simulated hours, at most every run.checkpoint_wall_s wall seconds, on
 * SIGINT/SIGTERM and at the end. Written atomically (tmp + fsync + rename). */
#ifndef DF_CHECKPOINT_H
#define DF_CHECKPOINT_H

#include "core/error.h"

struct sim;

/* Write DIR/checkpoint.h5 for the run's current state (between steps). */
int ckpt_write(const struct sim *s, df_error *e);

#endif
