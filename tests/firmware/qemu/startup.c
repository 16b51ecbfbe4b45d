/* SPDX-License-Identifier: MIT */
/* startup.c: reset handler, vector table and ARM semihosting output for QEMU's mps2-an386
 * (Cortex-M4F): copies .data, zeroes .bss, fills the stack with a pattern (its high-water
 * mark is reported), enables the FPU, runs main and exits QEMU with main's status. */
#include <stdint.h>
#include "semihost.h"

extern uint32_t _data_start, _data_end, _data_load, _bss_start, _bss_end, _stack_top, _stack_limit;
int main(void);

#define STACK_FILL 0xa5a5a5a5u

/* ARM semihosting: operation in r0, argument in r1, BKPT 0xAB (Thumb). */
static uint32_t semi_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semi_puts(const char *s) { (void)semi_call(0x04u, s); } /* SYS_WRITE0 */

void semi_exit(int status)
{
    /* SYS_EXIT with ADP_Stopped_ApplicationExit (0x20026) and the status (the 64-bit form
     * QEMU accepts on AArch32: a two-word block) */
    uint32_t blk[2] = {0x20026u, (uint32_t)status};
    (void)semi_call(0x20u, blk); /* SYS_EXIT_EXTENDED */
    (void)semi_call(0x18u, (const void *)(uintptr_t)(status == 0 ? 0x20026u : 0x20024u)); /* SYS_EXIT */
    for (;;) {}
}

/* Fills the free stack below the caller's frame (less 256 B of slack) with the pattern. */
__attribute__((noinline)) static void fill_below(uint32_t *sp)
{
    for (uint32_t *d = &_stack_limit; d < sp - 64; d++) *d = STACK_FILL;
}

size_t stack_used_bytes(void)
{
    const uint32_t *p = &_stack_limit;
    while (p < &_stack_top && *p == STACK_FILL) p++;
    return (size_t)((const char *)&_stack_top - (const char *)p);
}

size_t stack_refill(void)
{
    uint32_t *sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    fill_below(sp);
    return (size_t)((const char *)&_stack_top - (const char *)sp);
}

void Reset_Handler(void);
void Reset_Handler(void)
{
    uint32_t *d = &_data_start;
    const uint32_t *s = &_data_load;
    while (d < &_data_end) *d++ = *s++;
    for (d = &_bss_start; d < &_bss_end; d++) *d = 0;
    /* CPACR: full access to CP10 and CP11 (the FPU) */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
    (void)stack_refill();
    semi_exit(main());
}

static void Fault_Handler(void)
{
    semi_puts("FAULT: hard fault, memory management, bus or usage fault\n");
    semi_exit(3);
}

__attribute__((section(".vectors"), used)) static const uintptr_t vectors[16] = {
    (uintptr_t)&_stack_top, (uintptr_t)Reset_Handler, (uintptr_t)Fault_Handler, (uintptr_t)Fault_Handler,
    (uintptr_t)Fault_Handler, (uintptr_t)Fault_Handler, (uintptr_t)Fault_Handler,
};
