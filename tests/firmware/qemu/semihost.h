/* SPDX-License-Identifier: MIT */
/* semihost.h: the firmware test's output and exit through ARM semihosting (startup.c). */
#ifndef EMGSS_TEST_SEMIHOST_H
#define EMGSS_TEST_SEMIHOST_H
#include <stddef.h>

/** Writes the NUL-terminated string s to QEMU's stdout (SYS_WRITE0). */
void semi_puts(const char *s);
/** Ends the emulation with status (0 = success). Never returns. */
void semi_exit(int status);
/** Bytes of stack touched (from its top) since reset or the last stack_refill (high-water
 *  mark of the fill pattern). */
size_t stack_used_bytes(void);
/** Fills the free stack below the caller's frame (less 256 B) with the pattern again; returns
 *  the bytes in use at the call (from the top). The 256 B under the caller are not measured:
 *  call it from a frame whose callees are measured, i.e. just before them. */
size_t stack_refill(void);

#endif
