// The semihosting command line is "<kernel path> MODE ARGS" (QEMU prepends
// the -kernel path to the -append text). Split in place, no copies.
#pragma once

namespace swarmsat::bsp_qemu {

struct Command {
  const char* mode = "";  // first word after the kernel path; "" if none
  const char* args = "";  // the rest, without surrounding blanks; "" if none
};

// Writes NULs into `line`; the result points into it. A kernel path with
// blanks in it would be taken apart: keep the ELF's path free of them.
Command parse_cmdline(char* line);

bool equal(const char* a, const char* b);

}  // namespace swarmsat::bsp_qemu
