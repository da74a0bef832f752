/* A QEMU TCG plugin (plugin API v1, QEMU 7.2) that counts the guest
 * instructions executed, optionally only those whose address lies in
 * [lo, hi). Debian's QEMU is built with plugin support but ships neither
 * the contrib plugins nor qemu-plugin.h (toolchain-facts.md §5), so the few
 * API functions used are declared here by hand.
 *   qemu-system-arm ... -plugin ./libinsncount.so[,arg=lo=0x...,arg=hi=0x...][,arg=profile=FILE]
 * The total goes to $INSNCOUNT_OUT (default: stderr) at exit:
 *   insns=<count>
 * With profile=FILE the plugin also counts each guest instruction address
 * (within [lo, hi) if given) and writes FILE at exit: one line per address
 * that ran, in address order, "0x<address> <count>". A counter is made per
 * address when QEMU first translates an instruction there and is shared by
 * every later translation of it (a block re-translated, or entered in its
 * middle), so a counter's address must never move: counters live in chunks
 * that are never freed or reallocated; the hash table only points at them.
 */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t;
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 = 0 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op, void *ptr,
                                              uint64_t imm);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn, enum qemu_plugin_op op, void *ptr,
                                                uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb, void *userdata);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;

static uint64_t count;
static uint64_t lo = 0, hi = UINT64_MAX;
static int ranged;

/* Profile mode: vaddr -> counter. The mps2-an386 model has one vCPU, and
 * translation and the inline adds run on it alone, so no locking. */
struct site {
  uint64_t vaddr;
  uint64_t *counter; /* NULL: empty slot */
};
enum { kChunk = 4096 };
static const char *profile_path;
static struct site *table;
static size_t table_size, table_used; /* size: a power of two */
static uint64_t *chunk;
static size_t chunk_used = kChunk;

static size_t slot_of(uint64_t vaddr, size_t size) {
  uint64_t h = vaddr * 0x9e3779b97f4a7c15ull;
  size_t i = (size_t)(h >> 32) & (size - 1);
  while (table[i].counter && table[i].vaddr != vaddr) i = (i + 1) & (size - 1);
  return i;
}

static int grow(void) {
  const size_t old_size = table_size;
  struct site *old = table;
  table_size = old_size ? 2 * old_size : 1u << 16;
  table = calloc(table_size, sizeof *table);
  if (!table) return 0;
  for (size_t i = 0; i < old_size; ++i)
    if (old[i].counter) table[slot_of(old[i].vaddr, table_size)] = old[i];
  free(old);
  return 1;
}

/* The counter of one address, made on first sight; NULL if out of memory. */
static uint64_t *counter_for(uint64_t vaddr) {
  if (2 * (table_used + 1) > table_size && !grow()) return NULL;
  struct site *s = &table[slot_of(vaddr, table_size)];
  if (s->counter) return s->counter;
  if (chunk_used == kChunk) {
    chunk = calloc(kChunk, sizeof *chunk);
    if (!chunk) return NULL;
    chunk_used = 0;
  }
  s->vaddr = vaddr;
  s->counter = &chunk[chunk_used++];
  ++table_used;
  return s->counter;
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  if (!ranged) qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &count, n);
  if (!ranged && !profile_path) return;
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t pc = qemu_plugin_insn_vaddr(insn);
    if (pc < lo || pc >= hi) continue;
    if (ranged) qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &count, 1);
    if (profile_path) {
      uint64_t *c = counter_for(pc);
      if (c) qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, c, 1);
    }
  }
}

static int by_vaddr(const void *a, const void *b) {
  const uint64_t x = ((const struct site *)a)->vaddr, y = ((const struct site *)b)->vaddr;
  return x < y ? -1 : x > y;
}

static void write_profile(void) {
  FILE *f = fopen(profile_path, "w");
  if (!f) {
    fprintf(stderr, "insncount: cannot write %s\n", profile_path);
    return;
  }
  size_t n = 0; /* pack the used slots to the front, then sort them */
  for (size_t i = 0; i < table_size; ++i)
    if (table[i].counter) table[n++] = table[i];
  qsort(table, n, sizeof *table, by_vaddr);
  for (size_t i = 0; i < n; ++i)
    if (*table[i].counter) fprintf(f, "0x%08" PRIx64 " %" PRIu64 "\n", table[i].vaddr, *table[i].counter);
  fclose(f);
  table_used = table_size = 0; /* the table is no longer a hash table */
}

static void at_exit(qemu_plugin_id_t id, void *p) {
  (void)id;
  (void)p;
  if (profile_path && table) write_profile();
  const char *path = getenv("INSNCOUNT_OUT");
  FILE *f = path ? fopen(path, "w") : stderr;
  if (!f) return;
  fprintf(f, "insns=%" PRIu64 "\n", count);
  if (f != stderr) fclose(f);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                                               int argc, char **argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "lo=", 3) == 0) {
      lo = strtoull(argv[i] + 3, NULL, 0);
      ranged = 1;
    } else if (strncmp(argv[i], "hi=", 3) == 0) {
      hi = strtoull(argv[i] + 3, NULL, 0);
      ranged = 1;
    } else if (strncmp(argv[i], "profile=", 8) == 0 && argv[i][8] != 0) {
      profile_path = argv[i] + 8;
    }
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
