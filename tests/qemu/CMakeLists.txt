# qemu tests (being written)
