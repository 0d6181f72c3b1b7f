/* Arm MPS2 AN386 (Cortex-M4F) as QEMU models it: SSRAM1 at 0 for code, SSRAM2/3 for data. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}
INCLUDE sections.ld
