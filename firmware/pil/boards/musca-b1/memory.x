/* Arm Musca-B1 (QEMU musca-b1), secure aliases: the Cortex-M33 boots from the QSPI flash at
   0x1000_0000 (32 MiB); 512 KiB of SRAM at 0x1A40_0000 (behind its MPC, secure at reset). */
MEMORY
{
  FLASH : ORIGIN = 0x10000000, LENGTH = 2M
  RAM   : ORIGIN = 0x1A400000, LENGTH = 512K
}
