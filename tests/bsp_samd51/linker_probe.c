/* The least a link with linker/samd51j19a.ld needs (its ENTRY and the
 * ASSERT on the vector table's size): used by linker_nvm_regions.cmake to
 * check the script's NVM region layout and that its ASSERTs fire. */
void Reset_Handler(void) {
  for (;;) {
  }
}
__attribute__((section(".vectors"), used)) void (*const probe_vectors[16 + 137])(void) = {0, Reset_Handler};
