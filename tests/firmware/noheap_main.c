/* SPDX-License-Identifier: MIT */
/* noheap_main.c: runs the firmware example (docs/estimator.md, tests/firmware/example.c) with
 * malloc, calloc, realloc and free wrapped (-Wl,--wrap=...) so that any heap use from the first
 * call into emgss to the end aborts: the whole chain, init included, runs without a heap. */
#include <stdio.h>
#include <stdlib.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
void __wrap_free(void *p);

static int armed;
static void trip(const char *what)
{
    fprintf(stderr, "noheap: %s called while the estimator ran\n", what);
    abort();
}
void *__wrap_malloc(size_t n) { if (armed) trip("malloc"); return __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t m) { if (armed) trip("calloc"); return __real_calloc(n, m); }
void *__wrap_realloc(void *p, size_t n) { if (armed) trip("realloc"); return __real_realloc(p, n); }
void __wrap_free(void *p) { if (armed && p) trip("free"); __real_free(p); }

int example_main(void);

int main(void)
{
    static char out_buf[4096];
    setvbuf(stdout, out_buf, _IOFBF, sizeof out_buf); /* stdio's own buffer is not the heap */
    armed = 1;
    int rc = example_main();
    armed = 0;
    fflush(stdout);
    return rc;
}
