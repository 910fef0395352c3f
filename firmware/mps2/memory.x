/* QEMU mps2-an386 (Cortex-M4 with FPU): 4 MiB SSRAM1 holds the code at 0, 4 MiB SSRAM2/3
   at 0x2000_0000 is data. Real boards differ: change these two lines for yours. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
