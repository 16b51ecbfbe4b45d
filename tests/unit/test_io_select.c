/* SPDX-License-Identifier: MIT */
/* test_io_select.c: column lists by index, range and name, and their errors. */
#include <string.h>
#include "emgss/io.h"
#include "xt.h"

XT_MAIN_DEFS

static const char *const uci[5] = {"RF", "BF", "VM", "ST", "Flexo-Extension"};

static void ok(const char *spec, const size_t *want, size_t n)
{
    size_t idx[16], k = 99;
    emgss_io_err e;
    emgss_status st = emgss_io_select(spec, "--emg", uci, 5, idx, 16, &k, &e);
    XT_CHECK_MSG(st == EMGSS_OK, "\"%s\": %s", spec, e.message);
    XT_EQ_INT(k, n);
    for (size_t i = 0; i < n && i < k; i++) XT_CHECK_MSG(idx[i] == want[i], "\"%s\" [%zu]", spec, i);
}

static void bad(const char *spec, const char *const *names, size_t n_cols, emgss_status want,
                size_t col, const char *sub)
{
    size_t idx[4], k = 99;
    emgss_io_err e;
    char msg[1024];
    emgss_status st = emgss_io_select(spec, "--emg", names, n_cols, idx, 4, &k, &e);
    emgss_io_err_format(&e, msg, sizeof msg);
    XT_CHECK_MSG(st == want, "\"%s\": status %d (%s)", spec, (int)st, msg);
    XT_CHECK_MSG(e.column == col, "\"%s\": column %zu want %zu", spec, e.column, col);
    XT_CHECK_MSG(strstr(msg, sub) != NULL, "\"%s\": \"%s\" lacks \"%s\"", spec, msg, sub);
    XT_EQ_INT(k, 0);
}

int main(void)
{
    const size_t a[] = {0, 1, 2, 3}, b[] = {4}, c[] = {0, 1}, d[] = {1, 3, 4, 5 - 1};
    const size_t e[] = {1, 3, 4}, f[] = {4, 0}, g[] = {2};
    ok("1-4", a, 4);
    ok("5", b, 1);
    ok("RF,BF", c, 2);
    ok("rf, bf", c, 2);
    ok("2,4-5", e, 3);
    ok(" 2 , 4 - 5 ", e, 3);
    ok("flexo-extension,1", f, 2);
    ok("Vm", g, 1);
    (void)d;
    bad("RF,XY", uci, 5, EMGSS_EINVAL, 4,
        "--emg: no column named 'XY'; columns: 1 'RF', 2 'BF', 3 'VM', 4 'ST', 5 'Flexo-Extension'");
    bad("6", uci, 5, EMGSS_EINVAL, 1, "column 6 is out of range: the file has 5 columns");
    bad("0", uci, 5, EMGSS_EINVAL, 1, "column 0 is out of range");
    bad("3-7", uci, 5, EMGSS_EINVAL, 1, "column 7 is out of range");
    bad("4-1", uci, 5, EMGSS_EINVAL, 1, "runs backwards");
    bad("1,,2", uci, 5, EMGSS_EINVAL, 3, "empty item");
    bad("", uci, 5, EMGSS_EINVAL, 1, "empty item");
    bad("1,1", uci, 5, EMGSS_EINVAL, 3, "selected twice");
    bad("1-5", uci, 5, EMGSS_ESIZE, 1, "more than 4");
    bad("RF", NULL, 3, EMGSS_EINVAL, 1, "no column named 'RF'; columns: 1, 2, 3");
    {
        size_t idx[2], k;
        XT_CHECK(emgss_io_select(NULL, NULL, uci, 5, idx, 2, &k, NULL) == EMGSS_EINVAL);
    }
    return XT_DONE();
}
