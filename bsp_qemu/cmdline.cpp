#include "bsp_qemu/cmdline.hpp"

namespace swarmsat::bsp_qemu {
namespace {

bool blank(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

char* skip_blanks(char* p) {
  while (*p && blank(*p)) ++p;
  return p;
}

char* skip_word(char* p) {
  while (*p && !blank(*p)) ++p;
  return p;
}

}  // namespace

Command parse_cmdline(char* line) {
  Command cmd;
  if (!line) return cmd;
  char* p = skip_word(skip_blanks(line));  // the kernel path
  char* mode = skip_blanks(p);
  if (!*mode) return cmd;
  char* end = skip_word(mode);
  char* args = skip_blanks(end);
  *end = 0;  // after skip_blanks, which must still see the blank
  cmd.mode = mode;
  char* last = args;
  for (char* q = args; *q; ++q)
    if (!blank(*q)) last = q + 1;
  *last = 0;
  cmd.args = args;
  return cmd;
}

bool equal(const char* a, const char* b) {
  while (*a && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

}  // namespace swarmsat::bsp_qemu
