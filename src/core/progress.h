/* progress.h — one self-overwriting progress line on stderr with ETA:
 * simulated time, a caller-supplied counter (e.g. breaks), elapsed and ETA. */
#ifndef DF_PROGRESS_H
#define DF_PROGRESS_H

typedef struct progress {
    double t0_wall;     /* wall clock at start [s] */
    double last_print;  /* wall clock of the last print [s] */
    double frac0;       /* fraction done at start (resume) */
    int enabled;        /* only when stderr is a terminal or DRYFRAC_PROGRESS=1 */
} progress;

void progress_start(progress *pg, double frac_done);
/* frac in [0,1]; prints at most every 0.5 s. label e.g. "t=12.3 h breaks=456". */
void progress_update(progress *pg, double frac, const char *label);
void progress_finish(progress *pg, const char *label);

/* Monotonic wall clock in seconds. */
double progress_now(void);

#endif
