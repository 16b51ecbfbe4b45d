/* SPDX-License-Identifier: MIT */
/* mps2_an386.ld: memory map of QEMU's mps2-an386 (Cortex-M4F): the "flash" is ZBT SSRAM1 at
 * 0x00000000 (4 MB; the vector table sits at its start, VTOR = 0), RAM is ZBT SSRAM2/3 at
 * 0x20000000 (4 MB, 1 MB used here). Used by tools/run_qemu.sh only. */
ENTRY(Reset_Handler)
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 1M
}
_stack_top = ORIGIN(RAM) + LENGTH(RAM);
SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
    .data : {
        . = ALIGN(4);
        _data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        _data_end = .;
    } > RAM AT > FLASH
    _data_load = LOADADDR(.data);
    .bss (NOLOAD) : {
        . = ALIGN(4);
        _bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        _bss_end = .;
    } > RAM
    /* the stack grows down from _stack_top; what is left between _bss_end and it */
    _stack_limit = _bss_end;
}
