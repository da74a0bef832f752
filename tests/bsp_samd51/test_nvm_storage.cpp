// NvmStorage against a RAM NVMCTRL block, a RAM "flash" array and a RAM
// page-buffer window. The model executes each command it finds in CTRLB
// from the poll hook (PBC fills the buffer with 0xFF; WP/WQW AND the buffer
// into the flash, as NOR programming does; EB erases a block), stays busy
// for a few polls, then raises DONE and any injected error flag.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "bsp_samd51/drivers/nvm_storage.hpp"
#include "firmware/app/boot_record.hpp"
#include "firmware/app/sequence_store.hpp"

namespace swarmsat::bsp {
namespace {

using regs::nvm::Cmd;

constexpr uint32_t kBase = 0x0007C000;  // the boot-record blocks on the J19A
constexpr uint32_t kCommandStoreBase = 0x00078000;  // the two blocks below them
constexpr uint32_t kSize = 16384;

struct Command {
  Cmd cmd;
  uint32_t offset;
  uint16_t ctrla;  // CTRLA while it ran
  bool operator==(const Command& o) const { return cmd == o.cmd && offset == o.offset; }
};

struct NvmModel {
  regs::Nvmctrl nvm{};
  regs::Cmcc cmcc{};
  alignas(4) uint8_t flash[kSize];
  uint32_t window[kSize / 4];
  std::vector<Command> log;
  uint32_t busy_polls = 3;
  uint16_t inject_flags = 0;  // raised by the next program or erase command
  bool never_done = false;
  bool silent_fail = false;   // commands report DONE but change nothing
  bool bad_key = false;
  uint32_t polls = 0;
  uint32_t busy_ = 0;
  uint16_t pending_flags_ = 0;
  uint32_t base = kBase;  // NVMCTRL.ADDR of flash[0]

  NvmModel() {
    std::memset(flash, 0xFF, sizeof(flash));
    std::memset(window, 0xFF, sizeof(window));
    nvm.STATUS = regs::nvm::kStatusReady;
    nvm.CTRLA = 0x0500;  // RWS 5 from the clock bring-up
    cmcc.CTRL = 1;
    cmcc.SR = 1;
  }

  PollHook hook() {
    return PollHook{[](void* c) { static_cast<NvmModel*>(c)->on_poll(); }, this};
  }
  NvmRegion region() {
    return NvmRegion{flash, window, base, kSize};
  }

  void on_poll() {
    ++polls;
    cmcc.SR = cmcc.CTRL & 1u;
    if (nvm.CTRLB != 0) {
      execute(nvm.CTRLB, nvm.ADDR);
      nvm.CTRLB = 0;
      nvm.STATUS = 0;
      nvm.INTFLAG = 0;
      busy_ = busy_polls;
    }
    if (busy_ > 0 && --busy_ == 0 && !never_done) {
      nvm.STATUS = regs::nvm::kStatusReady;
      nvm.INTFLAG = static_cast<uint16_t>(regs::nvm::kIntDone | pending_flags_);
      pending_flags_ = 0;
    }
  }

  void execute(uint16_t ctrlb, uint32_t addr) {
    if ((ctrlb & 0xFF00) != 0xA500) bad_key = true;
    const Cmd cmd = static_cast<Cmd>(ctrlb & 0x7F);
    const uint32_t off = addr - base;
    log.push_back({cmd, off, nvm.CTRLA});
    if (cmd != Cmd::page_buffer_clear) {
      pending_flags_ = inject_flags;
      inject_flags = 0;
    }
    if (silent_fail && cmd != Cmd::page_buffer_clear) return;
    const auto* buf = reinterpret_cast<const uint8_t*>(window);
    switch (cmd) {
      case Cmd::page_buffer_clear: std::memset(window, 0xFF, sizeof(window)); break;
      case Cmd::write_page: {
        const uint32_t page = off & ~511u;
        for (uint32_t i = page; i < page + 512; ++i) flash[i] &= buf[i];
        break;
      }
      case Cmd::write_quad_word:
        for (uint32_t i = off; i < off + 16; ++i) flash[i] &= buf[i];
        break;
      case Cmd::erase_block: std::memset(flash + (off & ~8191u), 0xFF, 8192); break;
      default: break;
    }
  }
};

struct NvmFixture : ::testing::Test {
  NvmModel m;
  NvmStorage nvm{m.nvm, &m.cmcc, m.region(), m.hook()};
};

TEST_F(NvmFixture, GeometryIsTwoBlocksOf512BytePages) {
  const hal::StorageGeometry g = nvm.geometry();
  EXPECT_EQ(g.size, 16384u);
  EXPECT_EQ(g.page_size, 512u);
  EXPECT_EQ(g.erase_size, 8192u);
}

TEST_F(NvmFixture, SmallProgramClearsThePageBufferAndWritesEachQuadWord) {
  uint8_t rec[20];
  for (int i = 0; i < 20; ++i) rec[i] = static_cast<uint8_t>(0x10 + i);
  ASSERT_EQ(nvm.program(0, rec, sizeof(rec)), hal::Status::ok);
  const std::vector<Command> expected = {{Cmd::page_buffer_clear, 0, 0},
                                         {Cmd::write_quad_word, 0, 0},
                                         {Cmd::page_buffer_clear, 16, 0},
                                         {Cmd::write_quad_word, 16, 0}};
  EXPECT_EQ(m.log, expected);
  EXPECT_FALSE(m.bad_key);
  EXPECT_EQ(std::memcmp(m.flash, rec, sizeof(rec)), 0);
  for (uint32_t i = 20; i < kSize; ++i) ASSERT_EQ(m.flash[i], 0xFF) << i;
  // ADDR carries the absolute flash address.
  EXPECT_EQ(m.nvm.ADDR, kBase + 16);
}

TEST_F(NvmFixture, WritesRunInManualModeWithTheLineCachesOffThenRestore) {
  uint8_t b[4] = {1, 2, 3, 4};
  ASSERT_EQ(nvm.program(100, b, 4), hal::Status::ok);
  for (const Command& c : m.log) {
    EXPECT_EQ(c.ctrla & 0x0030, 0) << "WMODE must be manual";
    EXPECT_EQ(c.ctrla & 0xC000, 0xC000) << "CACHEDIS0/1 during the write";
    EXPECT_EQ(c.ctrla & 0x0F00, 0x0500) << "wait states untouched";
  }
  EXPECT_EQ(m.nvm.CTRLA, 0x0500);
  // The CMCC was invalidated (INVALL with the cache off) and is on again.
  EXPECT_EQ(m.cmcc.MAINT0, 1u);
  EXPECT_EQ(m.cmcc.CTRL, 1u);
}

TEST_F(NvmFixture, WholeErasedPageIsOneWritePage) {
  uint8_t page[512];
  for (int i = 0; i < 512; ++i) page[i] = static_cast<uint8_t>(i * 7);
  ASSERT_EQ(nvm.program(1024, page, sizeof(page)), hal::Status::ok);
  const std::vector<Command> expected = {{Cmd::page_buffer_clear, 1024, 0}, {Cmd::write_page, 1024, 0}};
  EXPECT_EQ(m.log, expected);
  EXPECT_EQ(std::memcmp(m.flash + 1024, page, sizeof(page)), 0);
}

TEST_F(NvmFixture, PageBufferIsLoadedWithLittleEndianWords) {
  const uint8_t b[16] = {0x01, 0x02, 0x03, 0x04, 0xA0, 0xB0, 0xC0, 0xD0,
                         0xFF, 0x00, 0xFF, 0x00, 0x11, 0x22, 0x33, 0x44};
  ASSERT_EQ(nvm.program(32, b, 16), hal::Status::ok);
  EXPECT_EQ(m.window[8], 0x04030201u);
  EXPECT_EQ(m.window[9], 0xD0C0B0A0u);
  EXPECT_EQ(m.window[11], 0x44332211u);
}

TEST_F(NvmFixture, EraseIsOneEraseBlockAtTheBlockAddress) {
  m.flash[8192 + 5] = 0x00;
  ASSERT_EQ(nvm.erase(8192), hal::Status::ok);
  ASSERT_EQ(m.log.size(), 1u);
  EXPECT_EQ(m.log[0].cmd, Cmd::erase_block);
  EXPECT_EQ(m.nvm.ADDR, kBase + 8192);
  EXPECT_EQ(m.flash[8192 + 5], 0xFF);
}

TEST_F(NvmFixture, ProgramThatWouldSetABitIsRefusedAndChangesNothing) {
  uint8_t zero = 0x00;
  ASSERT_EQ(nvm.program(5, &zero, 1), hal::Status::ok);
  m.log.clear();
  uint8_t one = 0x01;
  EXPECT_EQ(nvm.program(5, &one, 1), hal::Status::not_erased);
  EXPECT_TRUE(m.log.empty());
  EXPECT_EQ(m.flash[5], 0x00);
}

TEST_F(NvmFixture, WrittenQuadWordIsNeverProgrammedAgain) {
  const uint8_t a[4] = {0x12, 0x34, 0x56, 0x78};
  ASSERT_EQ(nvm.program(0, a, 4), hal::Status::ok);
  m.log.clear();
  // Byte 4 is still 0xFF, but its quad-word already holds data and ECC.
  const uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(4, &b, 1), hal::Status::not_erased);
  EXPECT_TRUE(m.log.empty());
  // The same bytes again change nothing: accepted without a command.
  EXPECT_EQ(nvm.program(0, a, 4), hal::Status::ok);
  EXPECT_TRUE(m.log.empty());
  // The next quad-word is erased: fine.
  EXPECT_EQ(nvm.program(16, &b, 1), hal::Status::ok);
  EXPECT_EQ(m.flash[16], 0x00);
}

TEST_F(NvmFixture, BadArgumentsAreRefused) {
  uint8_t buf[8] = {};
  EXPECT_EQ(nvm.program(510, buf, 4), hal::Status::invalid_argument);  // crosses a page
  EXPECT_EQ(nvm.program(kSize - 2, buf, 4), hal::Status::invalid_argument);
  EXPECT_EQ(nvm.program(0, nullptr, 4), hal::Status::invalid_argument);
  EXPECT_EQ(nvm.program(0, buf, 0), hal::Status::ok);
  EXPECT_EQ(nvm.read(kSize - 4, buf, 8), hal::Status::invalid_argument);
  EXPECT_EQ(nvm.read(0, nullptr, 1), hal::Status::invalid_argument);
  EXPECT_EQ(nvm.erase(4096), hal::Status::invalid_argument);   // not block-aligned
  EXPECT_EQ(nvm.erase(kSize), hal::Status::invalid_argument);  // past the end
  EXPECT_TRUE(m.log.empty());
}

TEST_F(NvmFixture, ReadIsAPlainMemoryRead) {
  m.flash[300] = 0xAB;
  m.flash[301] = 0xCD;
  uint8_t out[2] = {};
  ASSERT_EQ(nvm.read(300, out, 2), hal::Status::ok);
  EXPECT_EQ(out[0], 0xAB);
  EXPECT_EQ(out[1], 0xCD);
  EXPECT_TRUE(m.log.empty());
}

TEST(NvmStorageFlags, ErrorFlagsMapToStatus) {
  using namespace regs::nvm;
  EXPECT_EQ(NvmStorage::status_from_flags(kIntDone), hal::Status::ok);
  EXPECT_EQ(NvmStorage::status_from_flags(kIntDone | kIntAddre), hal::Status::invalid_argument);
  EXPECT_EQ(NvmStorage::status_from_flags(kIntLocke), hal::Status::not_supported);
  EXPECT_EQ(NvmStorage::status_from_flags(kIntProge), hal::Status::io_error);
  EXPECT_EQ(NvmStorage::status_from_flags(kIntNvme), hal::Status::io_error);
  EXPECT_EQ(NvmStorage::status_from_flags(kIntDone | kIntEccse), hal::Status::ok);
}

TEST_F(NvmFixture, ProgrammingErrorIsReportedAndCounted) {
  m.inject_flags = regs::nvm::kIntProge;
  uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(0, &b, 1), hal::Status::io_error);
  EXPECT_EQ(nvm.stats().program_errors, 1u);
  EXPECT_EQ(m.nvm.CTRLA, 0x0500);  // restored on the error path too
}

TEST_F(NvmFixture, LockedRegionIsReportedAndCounted) {
  m.inject_flags = regs::nvm::kIntLocke;
  EXPECT_EQ(nvm.erase(0), hal::Status::not_supported);
  EXPECT_EQ(nvm.stats().lock_errors, 1u);
}

TEST_F(NvmFixture, AddressAndNvmErrorsAreReported) {
  m.inject_flags = regs::nvm::kIntAddre;
  uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(0, &b, 1), hal::Status::invalid_argument);
  m.inject_flags = regs::nvm::kIntNvme;
  EXPECT_EQ(nvm.erase(8192), hal::Status::io_error);
  EXPECT_EQ(nvm.stats().address_errors, 1u);
  EXPECT_EQ(nvm.stats().nvm_errors, 1u);
}

TEST_F(NvmFixture, CommandThatNeverFinishesTimesOutWithinItsBound) {
  m.never_done = true;
  uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(0, &b, 1), hal::Status::timeout);
  // One poll to see READY, then the page-buffer clear's whole bound.
  EXPECT_LE(m.polls, NvmStorage::kShortPolls + 2);
  EXPECT_EQ(nvm.stats().timeouts, 1u);
  EXPECT_EQ(m.nvm.CTRLA, 0x0500);
}

TEST_F(NvmFixture, EraseThatNeverFinishesTimesOutWithinItsBound) {
  m.never_done = true;
  EXPECT_EQ(nvm.erase(0), hal::Status::timeout);
  EXPECT_LE(m.polls, NvmStorage::kErasePolls + 2);
}

TEST_F(NvmFixture, BusyControllerIsWaitedForBoundedly) {
  m.nvm.STATUS = 0;  // busy with something else, forever
  uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(0, &b, 1), hal::Status::timeout);
  EXPECT_TRUE(m.log.empty());
  EXPECT_LE(m.polls, NvmStorage::kShortPolls + 1);  // + the cache invalidation's one
}

TEST_F(NvmFixture, ReadBackCatchesAWriteThatDidNotTake) {
  m.silent_fail = true;
  uint8_t b = 0x00;
  EXPECT_EQ(nvm.program(0, &b, 1), hal::Status::io_error);
  m.flash[9000] = 0x00;
  EXPECT_EQ(nvm.erase(8192), hal::Status::io_error);
  EXPECT_EQ(nvm.stats().verify_failures, 2u);
}

TEST(NvmStorageRegion, InvalidRegionRefusesEverything) {
  NvmModel m;
  NvmStorage bad(m.nvm, nullptr, NvmRegion{m.flash, m.window, kBase, 1000}, m.hook());
  uint8_t b = 0;
  EXPECT_EQ(bad.geometry().size, 0u);
  EXPECT_EQ(bad.read(0, &b, 1), hal::Status::invalid_argument);
  EXPECT_EQ(bad.program(0, &b, 1), hal::Status::invalid_argument);
  EXPECT_EQ(bad.erase(0), hal::Status::invalid_argument);
  NvmStorage unaligned(m.nvm, nullptr, NvmRegion{m.flash, m.window, kBase + 512, kSize}, m.hook());
  EXPECT_EQ(unaligned.erase(0), hal::Status::invalid_argument);
}

TEST(NvmStorageRegion, SmartEepromFusesMakeTheLastBlocksOffLimits) {
  NvmModel m;
  m.nvm.SEESTAT = 1u << 8;  // SBLK = 1: one block per SmartEEPROM sector
  NvmStorage nvm(m.nvm, nullptr, m.region(), m.hook());
  EXPECT_EQ(nvm.geometry().size, 0u);
  EXPECT_EQ(nvm.erase(0), hal::Status::invalid_argument);
  EXPECT_TRUE(m.log.empty());
}

TEST_F(NvmFixture, BootRecordStoreSavesAndLoadsThroughIt) {
  app::BootRecordStore store(nvm, 0);
  EXPECT_FALSE(store.load().ok());  // erased flash: a first boot
  app::BootRecord r;
  r.boot_count = 7;
  r.reset_cause = hal::ResetCause::watchdog;
  ASSERT_EQ(store.save(r), hal::Status::ok);
  r.boot_count = 8;
  ASSERT_EQ(store.save(r), hal::Status::ok);  // the other block

  app::BootRecordStore again(nvm, 0);
  const auto loaded = again.load();
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded.value().boot_count, 8u);
  EXPECT_EQ(loaded.value().reset_cause, hal::ResetCause::watchdog);
}

// The flight board's second NvmStorage: the command sequence store on the two
// blocks below the boot record (linker/samd51j19a.ld), handed to the App as
// command_store with base 0.
TEST(NvmCommandStore, SequenceStorePersistsThroughItOnItsOwnBlocks) {
  NvmModel m;
  m.base = kCommandStoreBase;
  NvmStorage nvm(m.nvm, &m.cmcc, m.region(), m.hook());
  ASSERT_EQ(nvm.geometry().size, 2 * NvmStorage::kEraseSize);  // what the board checks

  app::SequenceStore store(nvm, 0);
  EXPECT_EQ(store.load(), hal::Status::no_device);  // erased: a first boot, ready at 0
  ASSERT_TRUE(store.ready());
  ASSERT_EQ(store.persist(5), hal::Status::ok);
  ASSERT_EQ(store.persist(9), hal::Status::ok);
  EXPECT_EQ(store.persist(9), hal::Status::invalid_argument);  // a replay never goes back in

  app::SequenceStore after_reset(nvm, 0);
  ASSERT_EQ(after_reset.load(), hal::Status::ok);
  EXPECT_EQ(after_reset.last_accepted(), 9u);

  // Every command addressed the command store's blocks, never the boot record's.
  ASSERT_FALSE(m.log.empty());
  for (const Command& c : m.log) {
    EXPECT_LT(c.offset, 2 * NvmStorage::kEraseSize);
    EXPECT_LT(kCommandStoreBase + c.offset, kBase);
  }
  EXPECT_FALSE(m.bad_key);
}

}  // namespace
}  // namespace swarmsat::bsp
