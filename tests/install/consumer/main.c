/* SPDX-License-Identifier: MIT */
/* An installed-package consumer: prints the library's version and a status name. */
#include <stdio.h>
#include <emgss/emgss.h>

int main(void)
{
    printf("emgss %s (%s): %s\n", EMGSS_VERSION, EMGSS_REAL_IS_FLOAT ? "float" : "double",
           emgss_status_str(EMGSS_OK));
    return 0;
}
