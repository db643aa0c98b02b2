/* Sections common to both boards; each board's memory.ld defines FLASH and RAM, then includes
 * this file. The stack grows down from the top of RAM. */
ENTRY(Reset_Handler)
_estack = ORIGIN(RAM) + LENGTH(RAM);
_min_stack = 0x800; /* 2 kB: the deepest path (PARAMS decode in the main loop) uses < 1 kB */

SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    .text : { *(.text*) *(.rodata*) . = ALIGN(4); } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : { _sdata = .; *(.data*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH
    .bss (NOLOAD) : { _sbss = .; *(.bss*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
    PROVIDE(end = _ebss); /* newlib's heap starts here (only the target test uses one) */
    ASSERT(_ebss + _min_stack <= _estack, "RAM overflow: no room left for the stack")
}
