/* SPDX-License-Identifier: MIT */
/* fuzz_common.h: shared helpers of the fuzz targets: a byte consumer, temp files, generated
 * big inputs, and the replay main ctest uses when the target is built without libFuzzer. */
#ifndef EMGSS_FUZZ_COMMON_H
#define EMGSS_FUZZ_COMMON_H

#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A failed property: print and abort, so libFuzzer (and ctest) see a crash with the input. */
#define FZ_CHECK(cond)                                                                          \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond);   \
            abort();                                                                            \
        }                                                                                       \
    } while (0)

/* ---- byte consumer (a C cousin of LLVM's FuzzedDataProvider) ---- */
typedef struct fz_bytes {
    const uint8_t *p;
    size_t n;
} fz_bytes;

static inline uint8_t fz_u8(fz_bytes *b)
{
    if (!b->n) return 0;
    b->n--;
    return *b->p++;
}
static inline uint16_t fz_u16(fz_bytes *b)
{
    uint16_t lo = fz_u8(b);
    return (uint16_t)(lo | (uint16_t)(fz_u8(b) << 8));
}
static inline uint32_t fz_u32(fz_bytes *b)
{
    uint32_t lo = fz_u16(b);
    return lo | ((uint32_t)fz_u16(b) << 16);
}
static inline uint64_t fz_u64(fz_bytes *b)
{
    uint64_t lo = fz_u32(b);
    return lo | ((uint64_t)fz_u32(b) << 32);
}
/* A double: mostly a value in [lo, hi]; sometimes a special value (0, +-1, NaN, +-inf, a huge
 * or tiny number, the raw bits of the next 8 bytes) so every range check gets exercised. */
static inline double fz_real(fz_bytes *b, double lo, double hi)
{
    uint8_t sel = fz_u8(b);
    if (sel < 200) return lo + (hi - lo) * (double)fz_u16(b) / 65535.0;
    switch (sel) {
    case 200: return 0.0;
    case 201: return -0.0;
    case 202: return 1.0;
    case 203: return -1.0;
    case 204: return (double)NAN;
    case 205: return (double)INFINITY;
    case 206: return -(double)INFINITY;
    case 207: return 1e300;
    case 208: return -1e300;
    case 209: return 1e-300;
    case 210: return 4.9e-324;
    case 211: return lo;
    case 212: return hi;
    case 213: return lo - 1e-9 * (fabs(lo) + 1.0);
    case 214: return hi + 1e-9 * (fabs(hi) + 1.0);
    case 215: return 3.4e38;
    default: {
        uint64_t u = fz_u64(b);
        double d;
        memcpy(&d, &u, sizeof d);
        return d;
    }
    }
}
/* A finite input sample in [-a, a]. */
static inline double fz_sample(fz_bytes *b, double a)
{
    return a * ((double)fz_u16(b) / 32767.5 - 1.0);
}

/* ---- temporary files: the readers take a path ---- */
static inline const char *fz_tmpdir(void)
{
    struct stat st;
    if (stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) && access("/dev/shm", W_OK) == 0) return "/dev/shm";
    const char *t = getenv("TMPDIR");
    return (t && *t) ? t : "/tmp";
}
/* Writes data to a per-process file named ...NAME (e.g. "in.csv"); returns its path. */
static inline const char *fz_write_tmp(const char *name, const uint8_t *data, size_t size)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/emgss-fuzz-%ld-%s", fz_tmpdir(), (long)getpid(), name);
    FILE *f = fopen(path, "wb");
    FZ_CHECK(f != NULL);
    if (size) FZ_CHECK(fwrite(data, 1, size, f) == size);
    FZ_CHECK(fclose(f) == 0);
    return path;
}

/* ---- generated big inputs (too big to commit): 1 MB lines, 10^6 columns, ... ---- */
typedef struct fz_gen {
    char *p;
    size_t n, cap;
} fz_gen;
static inline void fz_gen_put(fz_gen *g, const char *s, size_t n)
{
    if (n == 0) return; /* memcpy to a NULL buffer, even of 0 bytes, is undefined */
    if (g->n + n > g->cap) {
        g->cap = (g->n + n) * 2 + 64;
        g->p = realloc(g->p, g->cap);
        FZ_CHECK(g->p != NULL);
    }
    memcpy(g->p + g->n, s, n);
    g->n += n;
}
static inline void fz_gen_str(fz_gen *g, const char *s) { fz_gen_put(g, s, strlen(s)); }
static inline void fz_gen_rep(fz_gen *g, const char *s, size_t times)
{
    for (size_t i = 0; i < times; i++) fz_gen_str(g, s);
}
static inline void fz_run_gen(const char *what, fz_gen *g)
{
    fprintf(stderr, "generated: %s (%zu bytes)\n", what, g->n);
    LLVMFuzzerTestOneInput((const uint8_t *)g->p, g->n);
    free(g->p);
    memset(g, 0, sizeof *g);
}
/* The big generated inputs every target replays (they are valid or broken for every format). */
static inline void fz_generated(const char *header)
{
    fz_gen g = {0};
    /* a 1 MB data line: one number with 1 MB of digits, then a normal row */
    fz_gen_str(&g, header);
    fz_gen_str(&g, "1.");
    fz_gen_rep(&g, "0123456789", 100000);
    fz_gen_str(&g, "\n1\n");
    fz_run_gen("1 MB number", &g);
    /* a 1 MB comment line before the data */
    fz_gen_str(&g, "#");
    fz_gen_rep(&g, "abcdefghij", 100000);
    fz_gen_str(&g, "\n");
    fz_gen_str(&g, header);
    fz_gen_str(&g, "0,1\n1,2\n");
    fz_run_gen("1 MB comment", &g);
    /* 10^6 columns, two rows, comma then tab then blanks */
    const char *seps[] = {",", "\t", " "};
    for (size_t s = 0; s < 3; s++) {
        fz_gen_str(&g, header);
        for (int r = 0; r < 2; r++) {
            fz_gen_rep(&g, r ? "2" : "1", 1);
            for (size_t c = 1; c < 1000000; c++) {
                fz_gen_str(&g, seps[s]);
                fz_gen_str(&g, "7");
            }
            fz_gen_str(&g, "\n");
        }
        fz_run_gen("10^6 columns", &g);
    }
    /* a 10^6-column header line (names) then one narrow row: names must not be taken */
    fz_gen_str(&g, header);
    fz_gen_rep(&g, "n,", 1000000);
    fz_gen_str(&g, "\n1,2\n");
    fz_run_gen("10^6 header fields", &g);
    /* 10^5 rows */
    fz_gen_str(&g, header);
    fz_gen_rep(&g, "0.5,1e-3,-2\r\n", 100000);
    fz_run_gen("10^5 CRLF rows", &g);
    /* 1 MB of binary junk */
    fz_gen_str(&g, header);
    {
        uint64_t s = 88172645463325252ull;
        char buf[4096];
        for (int k = 0; k < 256; k++) {
            for (size_t i = 0; i < sizeof buf; i++) {
                s ^= s << 13, s ^= s >> 7, s ^= s << 17;
                buf[i] = (char)(s & 0xFF);
            }
            fz_gen_put(&g, buf, sizeof buf);
        }
    }
    fz_run_gen("1 MB random bytes", &g);
}

#ifndef EMGSS_LIBFUZZER
/* Replay main: every argument is a file or a folder of files (each run as one input);
 * `--generated` also runs the big generated inputs (FZ_GEN_HEADER, defined by the target). */
#ifndef FZ_GEN_HEADER
#define FZ_GEN_HEADER ""
#endif
#ifdef FZ_EXTRA_MAIN
static int fz_extra_main(int argc, char **argv);
#endif
static inline int fz_run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        return 1;
    }
    size_t cap = 4096, n = 0;
    uint8_t *buf = malloc(cap);
    FZ_CHECK(buf != NULL);
    size_t got;
    while ((got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            cap *= 2;
            buf = realloc(buf, cap);
            FZ_CHECK(buf != NULL);
        }
    }
    fclose(f);
    /* a copy of exactly n bytes, so ASan sees reads past the input */
    uint8_t *exact = malloc(n ? n : 1);
    FZ_CHECK(exact != NULL);
    memcpy(exact, buf, n);
    free(buf);
    LLVMFuzzerTestOneInput(exact, n);
    free(exact);
    return 0;
}
static int fz_cmp(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }
int main(int argc, char **argv)
{
#ifdef FZ_EXTRA_MAIN
    if (argc > 1 && argv[1][0] == '-' && argv[1][1] == '-' && strcmp(argv[1], "--generated") != 0)
        return fz_extra_main(argc, argv);
#endif
    size_t n_inputs = 0;
    int bad = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--generated") == 0) {
            fz_generated(FZ_GEN_HEADER);
            continue;
        }
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "cannot stat %s\n", argv[i]);
            bad = 1;
            continue;
        }
        if (!S_ISDIR(st.st_mode)) {
            bad |= fz_run_file(argv[i]);
            n_inputs++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        if (!d) { bad = 1; continue; }
        char **names = NULL;
        size_t nn = 0;
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (e->d_name[0] == '.') continue;
            names = realloc(names, (nn + 1) * sizeof *names);
            FZ_CHECK(names != NULL);
            names[nn++] = strdup(e->d_name);
        }
        closedir(d);
        qsort(names, nn, sizeof *names, fz_cmp);
        for (size_t k = 0; k < nn; k++) {
            char p[4096];
            snprintf(p, sizeof p, "%s/%s", argv[i], names[k]);
            bad |= fz_run_file(p);
            n_inputs++;
            free(names[k]);
        }
        free(names);
    }
    fprintf(stderr, "replayed %zu inputs\n", n_inputs);
    return bad;
}
#endif

#endif
