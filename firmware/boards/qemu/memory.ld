/* ARM MPS2 AN385 as QEMU models it: 4 MB of code memory at 0, 4 MB of SRAM at 0x20000000.
 * RAM is capped at 64 kB so that a build which would not fit a real part fails here too. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
INCLUDE boards/common/sections.ld
