/* SPDX-License-Identifier: MIT */
/* test_io_uci.c: every real UCI lower-limb recording in ../shared reads as it is (skips when absent). */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/io.h"
#include "xt.h"

XT_MAIN_DEFS

#define UCI EMGSS_SHARED_DIR "/data/uci-lower-limb"

/* The four muscles in the files' two spellings (short codes or Spanish names). */
static int muscle_ok(const char *name, int k)
{
    static const char *const code[4] = {"RF", "BF", "VM", "ST"};
    static const char *const word[4] = {"Recto Femoral", "Biceps Femoral", "Vasto Medial", "Semitendinoso"};
    return strcmp(name, code[k]) == 0 || strstr(name, word[k]) != NULL;
}

static int cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

int main(void)
{
    DIR *d = opendir(UCI);
    struct dirent *de;
    char *files[64];
    size_t n_files = 0;
    const size_t emg[4] = {0, 1, 2, 3};
    if (!d) {
        printf("SKIP: %s not found\n", UCI);
        return 77;
    }
    while ((de = readdir(d)) != NULL && n_files < 64) {
        size_t n = strlen(de->d_name);
        if (n > 4 && strcmp(de->d_name + n - 4, ".txt") == 0) files[n_files++] = strdup(de->d_name);
    }
    closedir(d);
    qsort(files, n_files, sizeof *files, cmp);
    XT_CHECK(n_files >= 10);
    for (size_t f = 0; f < n_files; f++) {
        char path[512], msg[2048];
        emgss_io_reader r;
        emgss_io_err e;
        const double *row;
        emgss_status st;
        size_t nonfinite = 0;
        snprintf(path, sizeof path, "%s/%s", UCI, files[f]);
        st = emgss_io_reader_open(&r, path, NULL, &e);
        if (st == EMGSS_OK) {
            XT_EQ_INT(r.n_cols, 5);
            XT_EQ_INT(r.delim, '\t');
            XT_REQUIRE(emgss_io_reader_require(&r, emg, 4) == EMGSS_OK);
            for (int k = 0; k < 4 && r.n_cols == 5; k++)
                XT_CHECK_MSG(muscle_ok(r.names[k], k), "%s: column %d named '%s'", files[f], k + 1, r.names[k]);
            while ((st = emgss_io_reader_next(&r, &row, &e)) == EMGSS_OK && row)
                for (size_t j = 0; j < r.n_cols; j++) nonfinite += !isfinite(row[j]);
        }
        if (st != EMGSS_OK) {
            emgss_io_err_format(&e, msg, sizeof msg);
            XT_CHECK_MSG(0, "%s", msg);
        } else {
            for (int k = 0; k < 4; k++)
                XT_CHECK_MSG(r.declared_count[k] == (long)r.n_rows, "%s: %zu rows, header says %ld",
                             files[f], r.n_rows, r.declared_count[k]);
            XT_EQ_INT(nonfinite, 0);
            XT_CHECK(r.n_tail_held <= 1);
            printf("%-12s %6zu rows, names %s/%s/%s/%s/%s, tail: %zu held, %zu dropped\n", files[f],
                   r.n_rows, r.names[0], r.names[1], r.names[2], r.names[3], r.names[4],
                   r.n_tail_held, r.n_tail_dropped);
        }
        emgss_io_reader_close(&r);
        free(files[f]);
    }
    return XT_DONE();
}
