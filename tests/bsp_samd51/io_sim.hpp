// Host-side stand-ins for the SAMD51 hardware the bus and pin drivers talk
// to. Registers are plain RAM, so a write-only strobe (DIRSET, OUTCLR...)
// just stays in its register; PortSim::step() plays the PORT by applying the
// strobes to DIR/OUT and computing IN, the way the silicon would. Tests call
// step() from the drivers' PollHook and DelayUs, which run inside every wait.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "bsp_samd51/drivers/io_hooks.hpp"
#include "bsp_samd51/drivers/port_gpio.hpp"
#include "bsp_samd51/regs/mmio.hpp"
#include "bsp_samd51/regs/port.hpp"
#include "bsp_samd51/regs/sercom.hpp"

namespace swarmsat::bsp::test {

// A value the hardware puts into a register for the driver to read (a plain
// assignment through a RAM block that static analysers would call unread).
template <typename Reg, typename Value>
void hw_set(Reg& reg, Value value) {
  reg = value;
}

// Zeroed register memory for a block type (a volatile struct cannot be
// value-initialised through `{}` in every case).
template <typename Block>
struct RegBlock {
  RegBlock() { std::memset(static_cast<void*>(&storage), 0, sizeof(storage)); }
  Block& get() { return storage; }
  Block storage;
};

// A device that holds an open-drain line (SDA) low until it has seen a number
// of clock pulses on another line (SCL): a slave stuck mid-byte.
struct StuckSlave {
  PinId line{};
  PinId clock{};
  int release_after = -1;  // SCL low pulses until it lets go; -1 never
  bool active = false;
};

class PortSim {
 public:
  regs::Port& port() { return block_.get(); }

  // Level seen on a pin nobody drives (pull-up = 1, a device output, ...).
  void set_input(PinId p, bool level) {
    if (level) {
      inputs_[p.group] |= 1u << p.pin;
    } else {
      inputs_[p.group] &= ~(1u << p.pin);
    }
    compute_in();
  }
  void stick(StuckSlave s) {
    stuck_ = s;
    stuck_.active = true;
    compute_in();
  }
  // SDA rising while SCL is high, seen between two steps.
  void watch_stop(PinId sda, PinId scl) {
    stop_sda_ = sda;
    stop_scl_ = scl;
    watching_stop_ = true;
  }

  void step() {
    regs::Port& p = port();
    for (uint32_t g = 0; g < regs::kPortGroups; ++g) {
      regs::PortGroup& r = p.GROUP[g];
      const uint32_t old_driven_low = r.DIR & ~r.OUT;
      r.DIR = (r.DIR | r.DIRSET) & ~r.DIRCLR;
      r.DIR = r.DIR ^ r.DIRTGL;
      r.OUT = (r.OUT | r.OUTSET) & ~r.OUTCLR;
      r.OUT = r.OUT ^ r.OUTTGL;
      r.DIRSET = 0;
      r.DIRCLR = 0;
      r.DIRTGL = 0;
      r.OUTSET = 0;
      r.OUTCLR = 0;
      r.OUTTGL = 0;
      const uint32_t newly_low = (r.DIR & ~r.OUT) & ~old_driven_low;
      for (uint32_t pin = 0; pin < 32; ++pin) {
        if ((newly_low & (1u << pin)) != 0) ++low_pulses_[g][pin];
      }
    }
    const bool sda_before = watching_stop_ && level(stop_sda_);
    compute_in();
    if (watching_stop_ && !sda_before && level(stop_sda_) && level(stop_scl_)) ++stops_;
  }

  bool level(PinId p) { return (port().GROUP[p.group].IN & (1u << p.pin)) != 0; }
  bool driven_low(PinId p) {
    const regs::PortGroup& r = port().GROUP[p.group];
    return (r.DIR & (1u << p.pin)) != 0 && (r.OUT & (1u << p.pin)) == 0;
  }
  uint32_t low_pulses(PinId p) const { return low_pulses_[p.group][p.pin]; }
  uint32_t stops() const { return stops_; }

 private:
  void compute_in() {
    regs::Port& p = port();
    for (uint32_t g = 0; g < regs::kPortGroups; ++g) {
      regs::PortGroup& r = p.GROUP[g];
      uint32_t in = (r.DIR & r.OUT) | (~r.DIR & inputs_[g]);
      if (stuck_.active && stuck_.line.group == g) {
        const bool holding = stuck_.release_after < 0 ||
                             low_pulses_[stuck_.clock.group][stuck_.clock.pin] <
                                 static_cast<uint32_t>(stuck_.release_after);
        if (holding) in &= ~(1u << stuck_.line.pin);
      }
      r.IN = in;
    }
  }

  RegBlock<regs::Port> block_;
  uint32_t inputs_[regs::kPortGroups] = {};
  uint32_t low_pulses_[regs::kPortGroups][32] = {};
  StuckSlave stuck_{};
  PinId stop_sda_{};
  PinId stop_scl_{};
  bool watching_stop_ = false;
  uint32_t stops_ = 0;
};

// Counts the time a driver asked to wait, steps the PORT, and fails the test
// (instead of hanging) if a driver's delays run past `cap_us`.
class DelaySim {
 public:
  explicit DelaySim(PortSim* port = nullptr, uint64_t cap_us = 100000000) : port_(port), cap_us_(cap_us) {}
  DelayUs hook() { return DelayUs{&DelaySim::call, this}; }
  uint64_t total_us() const { return total_us_; }
  uint32_t calls() const { return calls_; }
  void (*on_delay)(void* ctx, uint32_t call) = nullptr;
  void* on_delay_ctx = nullptr;

 private:
  static void call(void* ctx, uint32_t us) {
    auto* self = static_cast<DelaySim*>(ctx);
    self->total_us_ += us;
    ++self->calls_;
    if (self->port_ != nullptr) self->port_->step();
    if (self->on_delay != nullptr) self->on_delay(self->on_delay_ctx, self->calls_);
    if (self->total_us_ > self->cap_us_) {
      ADD_FAILURE() << "driver delayed past the test's cap: unbounded wait?";
      self->cap_us_ = ~uint64_t{0};  // report once
    }
  }
  PortSim* port_;
  uint64_t cap_us_;
  uint64_t total_us_ = 0;
  uint32_t calls_ = 0;
};

// A PollHook that only counts (and steps the PORT): for waits whose flag the
// test never raises. Past `cap` polls it reports the wait as unbounded.
class PollCounter {
 public:
  explicit PollCounter(PortSim* port = nullptr, uint64_t cap = 50000000) : port_(port), cap_(cap) {}
  PollHook hook() { return PollHook{&PollCounter::call, this}; }
  uint64_t polls() const { return polls_; }
  void reset() { polls_ = 0; }

 private:
  static void call(void* ctx) {
    auto* self = static_cast<PollCounter*>(ctx);
    ++self->polls_;
    if (self->port_ != nullptr) self->port_->step();
    if (self->polls_ == self->cap_) ADD_FAILURE() << "wait polled past the test's cap: unbounded?";
  }
  PortSim* port_;
  uint64_t cap_;
  uint64_t polls_ = 0;
};

// A SERCOM USART's side of a character, for the RXC/ERROR and DRE handlers
// (SercomUsart::on_rx_interrupt / on_tx_interrupt, or a board's vector body
// around them), which the test calls as the NVIC would.
//
// usart_receive: one received character as the hardware presents it (DATA,
// STATUS for that character, RXC and, with an error, ERROR), then the
// handler; afterwards RXC is gone (reading DATA clears it) and STATUS clear.
template <typename Handler>
void usart_receive(regs::SercomUsart& r, uint8_t byte, uint16_t status, Handler&& on_rx) {
  r.DATA = byte;
  r.STATUS = status;
  r.INTFLAG = static_cast<uint8_t>(regs::usart::kIntRxc | (status != 0 ? regs::usart::kIntError : 0));
  on_rx();
  r.INTFLAG = 0;
  r.STATUS = 0;
}

// usart_transmit: DRE set, the handler run until it switches DRE off (at most
// `limit` times); the characters it wrote to DATA, in order.
template <typename Handler>
std::vector<uint8_t> usart_transmit(regs::SercomUsart& r, Handler&& on_dre, int limit = 4096) {
  std::vector<uint8_t> sent;
  r.INTENCLR = 0;
  r.INTFLAG = regs::usart::kIntDre;
  for (int i = 0; i < limit && r.INTENCLR == 0; ++i) {
    r.DATA = 0xFFFF;  // no character: the handler left DATA alone
    on_dre();
    if (r.DATA != 0xFFFF) sent.push_back(static_cast<uint8_t>(r.DATA));
  }
  return sent;
}

}  // namespace swarmsat::bsp::test
