/* cli.c — shared option parsing for all commands: -c/-s/-o/--force/--sweep/...,
 * usage text and the one-line error reporter. */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void cli_usage(FILE *f)
{
    fprintf(f,
            "dryfrac %s — drying-induced columnar fracture in granule-water mixtures\n"
            "(Nishimoto, Mizuguchi & Kitsunezaki: Campbell water model + 3D spring network)\n\n"
            "usage:\n"
            "  dryfrac water    [-c FILE] [-s SECTION.KEY=VALUE]... -o DIR [--sweep KEY=V1,V2,...] [--force]\n"
            "  dryfrac relax    [-c FILE] [-s KEY=VALUE]... --theta FILE -o DIR [--force]\n"
            "  dryfrac run      [-c FILE] [-s KEY=VALUE]... -o DIR [--sweep KEY=V1,...] [--force]\n"
            "  dryfrac resume   DIR [--until H] [--relax fast|exact|certified] [--jobs N]\n"
            "  dryfrac figures  DIR\n"
            "  dryfrac polygons DIR [--t-h T] [--z LIST] [-o OUT] [--min-nodes M] [--half-thickness H]\n"
            "                   [--close-gaps G] [--finished]\n"
            "                   (cross-section cells and crack networks; DIR an ensemble: every member,\n"
            "                   then its column statistics; dryfrac polygons --help)\n"
            "  dryfrac ensemble [-c FILE] [-s KEY=VALUE]... --seeds 1-7 [--sweep KEY=V1,...] [--jobs N] -o DIR\n"
            "                   (under mpirun: one member per rank, dynamic assignment)\n"
            "  dryfrac compare  DIR_A DIR_B [--alpha-zmin CM] [--alpha-zmax CM] [--min-nodes M]\n"
            "                   (two ensembles of finished runs, metric by metric: TSV on stdout;\n"
            "                   dryfrac compare --help for the metrics)\n"
            "  dryfrac --help | --version\n\n"
            "options:\n"
            "  -c FILE        INI config file ([section] / key = value; keys below)\n"
            "  -s S.K=V       override one key (repeatable; applied after -c files)\n"
            "  -o DIR         output directory (refused if it holds results, unless --force)\n"
            "  --force        replace the results in DIR\n"
            "  --sweep K=V,.. one sub-directory DIR/K=V per value\n"
            "  --theta FILE   relax: theta_L per layer, TSV with header 'Z theta_L'\n"
            "  --seeds A-B    ensemble: seeds A..B (or a comma list)\n"
            "  --jobs N       ensemble (and resume of an ensemble) without MPI: N members at a time\n"
            "  --until H      resume: continue only to simulated time H [h], then checkpoint and exit 0\n"
            "                 (the run stays resumable; for batch slots and benchmarks)\n"
            "  --relax MODE   resume: continue in another elastic.relax mode (otherwise refused); params.ini\n"
            "                 records it; the run is then no longer the same as an uninterrupted one\n\n"
            "keys (default, meaning; units as in the paper's Table I):\n",
            DF_VERSION);
    params_print_help(f);
    fprintf(f, "\nexit status: 0 success, 1 compare: the ensembles differ, 2 bad input (nothing written),\n"
               "3 I/O error, 4 numerical failure, 5 out of memory, 6 interrupted (checkpoint written; continue with\n"
               "dryfrac resume DIR)\n");
}

int cli_report(const df_error *e)
{
    fprintf(stderr, "dryfrac: error: %s\n", e->msg);
    return e->code ? e->code : 1;
}

static int parse_sweep(const char *arg, cli_opts *o, df_error *e)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || (size_t)(eq - arg) >= sizeof o->sweep_key || !strchr(arg, '.'))
        return df_error_set(e, DF_EINPUT, "--sweep '%s': expected section.key=V1,V2,...", arg);
    memcpy(o->sweep_key, arg, (size_t)(eq - arg));
    o->sweep_key[eq - arg] = '\0';
    char buf[4096];
    if (strlen(eq + 1) >= sizeof buf)
        return df_error_set(e, DF_EINPUT, "--sweep: value list too long");
    strcpy(buf, eq + 1);
    o->n_sweep = 0;
    /* split on ',' keeping empty fields (strtok would skip them), so "1,,2" and "1," are errors */
    for (char *tok = buf;;) {
        char *comma = strchr(tok, ',');
        if (comma)
            *comma = '\0';
        if (!*tok)
            return df_error_set(e, DF_EINPUT, "--sweep '%s': empty value in the list", arg);
        if (o->n_sweep >= CLI_MAX_SWEEP || strlen(tok) >= sizeof o->sweep_values[0])
            return df_error_set(e, DF_EINPUT, "--sweep: at most %d values of at most 63 characters", CLI_MAX_SWEEP);
        for (int j = 0; j < o->n_sweep; j++)
            if (!strcmp(o->sweep_values[j], tok))
                return df_error_set(e, DF_EINPUT, "--sweep '%s': value '%s' given twice", arg, tok);
        strcpy(o->sweep_values[o->n_sweep++], tok);
        if (!comma)
            break;
        tok = comma + 1;
    }
    /* every value must be a valid setting of the key */
    for (int i = 0; i < o->n_sweep; i++) {
        df_params probe = o->params;
        char assign[256];
        df_error sub;
        df_error_clear(&sub);
        snprintf(assign, sizeof assign, "%s=%s", o->sweep_key, o->sweep_values[i]);
        int rc = params_set(&probe, assign, &sub);
        if (!rc)
            rc = params_validate(&probe, &sub);
        if (rc)
            return df_error_set(e, rc, "--sweep value %d: %s", i + 1, sub.msg);
    }
    return DF_OK;
}

/* The "section.key" part of an override "section.key=value", blanks trimmed. */
static void cli_override_key(const char *assignment, char *buf, size_t n)
{
    const char *eq = strchr(assignment, '=');
    size_t len = eq ? (size_t)(eq - assignment) : strlen(assignment);
    while (len && (assignment[0] == ' ' || assignment[0] == '\t')) {
        assignment++;
        len--;
    }
    while (len && (assignment[len - 1] == ' ' || assignment[len - 1] == '\t'))
        len--;
    snprintf(buf, n, "%.*s", (int)len, assignment);
}

void cli_sweep_dirname(const cli_opts *o, int i, char *buf, size_t n)
{
    snprintf(buf, n, "%s=%s", o->sweep_key, o->sweep_values[i]);
}

int cli_parse(int argc, char **argv, const char *cmd, unsigned flags, cli_opts *o, df_error *e)
{
    memset(o, 0, sizeof *o);
    o->until_h = INFINITY;
    o->relax = -1;
    params_default(&o->params);
    const char *sweep_arg = NULL;
    /* pass 1: config files, in order */
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            cli_usage(stdout);
            return 1;
        }
        int takes_value = !strcmp(a, "-c") || !strcmp(a, "-s") || !strcmp(a, "-o") || !strcmp(a, "--sweep") ||
                          !strcmp(a, "--theta") || !strcmp(a, "--seeds") || !strcmp(a, "--jobs") ||
                          !strcmp(a, "--until") || !strcmp(a, "--relax");
        if (takes_value && i + 1 >= argc)
            return df_error_set(e, DF_EINPUT, "%s %s: missing value after %s", cmd, a, a);
        if (!strcmp(a, "-c") && (flags & CLI_CONFIG)) {
            int rc = params_load_file(&o->params, argv[++i], e);
            if (rc)
                return rc;
        } else if (takes_value) {
            i++;
        }
    }
    /* pass 2: everything else, overrides in order; one key may be overridden once */
    const char *overrides[256];
    int n_overrides = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int rc = DF_OK;
        if (!strcmp(a, "-c") && (flags & CLI_CONFIG))
            i++;
        else if (!strcmp(a, "-s") && (flags & CLI_CONFIG)) {
            const char *as = argv[++i];
            char key[256], prev[256];
            cli_override_key(as, key, sizeof key);
            for (int j = 0; j < n_overrides; j++) {
                cli_override_key(overrides[j], prev, sizeof prev);
                if (!strcmp(key, prev))
                    return df_error_set(e, DF_EINPUT, "-s %s: key %s given twice (also -s %s)", as, key, overrides[j]);
            }
            if (n_overrides >= (int)(sizeof overrides / sizeof overrides[0]))
                return df_error_set(e, DF_EINPUT, "%s: at most 256 -s overrides", cmd);
            overrides[n_overrides++] = as;
            rc = params_set(&o->params, as, e);
        } else if (!strcmp(a, "-o") && (flags & CLI_OUT))
            o->out_dir = argv[++i];
        else if (!strcmp(a, "--force") && (flags & CLI_OUT))
            o->force = 1;
        else if (!strcmp(a, "--sweep") && (flags & CLI_SWEEP))
            sweep_arg = argv[++i];
        else if (!strcmp(a, "--theta") && (flags & CLI_THETA))
            o->theta_file = argv[++i];
        else if (!strcmp(a, "--seeds") && (flags & CLI_SEEDS))
            o->seeds = argv[++i];
        else if (!strcmp(a, "--jobs") && (flags & CLI_JOBS)) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            if (*end || v < 1 || v > 1024)
                return df_error_set(e, DF_EINPUT, "--jobs '%s': must be an integer in [1, 1024]", argv[i]);
            o->jobs = (int)v;
        } else if (!strcmp(a, "--until") && (flags & CLI_UNTIL)) {
            char *end;
            double v = strtod(argv[++i], &end);
            if (*end || end == argv[i] || !(v >= 0) || !isfinite(v))
                return df_error_set(e, DF_EINPUT, "--until '%s': must be a time in hours >= 0", argv[i]);
            o->until_h = v;
        } else if (!strcmp(a, "--relax") && (flags & CLI_RELAX)) {
            /* the key table of params.c parses the mode names: one list of them */
            const char *m = argv[++i];
            char as[128];
            df_params tmp;
            df_error sub;
            params_default(&tmp);
            if (snprintf(as, sizeof as, "elastic.relax=%s", m) >= (int)sizeof as || params_set(&tmp, as, &sub))
                return df_error_set(e, DF_EINPUT, "--relax '%s': must be fast, exact or certified", m);
            o->relax = (int)tmp.elastic.relax;
        } else if (a[0] != '-' && (flags & CLI_POS) && !o->positional)
            o->positional = a;
        else if (a[0] == '-')
            return df_error_set(e, DF_EINPUT, "%s: unknown option '%s' (see dryfrac --help)", cmd, a);
        else
            return df_error_set(e, DF_EINPUT, "%s: unexpected argument '%s' (see dryfrac --help)", cmd, a);
        if (rc)
            return rc;
    }
    int rc = params_validate(&o->params, e);
    if (rc)
        return rc;
    if (sweep_arg && (rc = parse_sweep(sweep_arg, o, e)))
        return rc;
    if ((flags & CLI_OUT) && !o->out_dir)
        return df_error_set(e, DF_EINPUT, "%s: missing -o DIR", cmd);
    if ((flags & CLI_THETA) && !o->theta_file)
        return df_error_set(e, DF_EINPUT, "%s: missing --theta FILE", cmd);
    if ((flags & CLI_POS) && !o->positional)
        return df_error_set(e, DF_EINPUT, "%s: missing DIR", cmd);
    return DF_OK;
}
