/* SPDX-License-Identifier: MIT */
/* test_status.c: every status code has a distinct, non-empty name. */
#include <string.h>
#include "emgss/types.h"
#include "xt.h"
XT_MAIN_DEFS

int main(void)
{
    const emgss_status all[] = {EMGSS_OK, EMGSS_WREDUCED, EMGSS_EINVAL, EMGSS_ESIZE, EMGSS_ENUMERIC,
                                EMGSS_EUNSTABLE, EMGSS_EMODEL, EMGSS_EIO, EMGSS_EPARSE};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(all); i++) {
        const char *s = emgss_status_str(all[i]);
        XT_REQUIRE(s != NULL);
        XT_CHECK(strlen(s) > 0);
        for (size_t j = 0; j < i; j++) XT_CHECK(strcmp(s, emgss_status_str(all[j])) != 0);
    }
    XT_CHECK(strcmp(emgss_status_str((emgss_status)1234), "unknown status") == 0);
    return XT_DONE();
}
