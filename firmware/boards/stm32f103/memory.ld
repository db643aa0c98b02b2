/* STM32F103RB (medium density, LQFP64): 128 kB flash, 20 kB SRAM (RM0008 §3.3). */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 128K
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 20K
}
INCLUDE boards/common/sections.ld
