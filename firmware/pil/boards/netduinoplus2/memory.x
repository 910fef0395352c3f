/* STM32F405RG (QEMU netduinoplus2): 1 MiB flash at 0x0800_0000 (aliased at 0, where the
   Cortex-M4 boots), 128 KiB SRAM at 0x2000_0000. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
