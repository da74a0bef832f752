// The simulator's I2C bus (port_host/sim/devices/i2c_bus_model): devices by
// address, a device that holds SDA low failing every address on the bus as
// bus_error, the backend's recovery (up to nine SCL pulses, then a STOP)
// freeing a releasable fault and not a latched one, a second device on the
// same bus working again after the recovery, and the node registry's route
// through the bus (the simulator's i2c_xfer path).
#include <gtest/gtest.h>

#include <memory>

#include "port_host/sim/devices/device_model.hpp"
#include "port_host/sim/devices/dosimeter_model.hpp"
#include "port_host/sim/devices/i2c_bus_model.hpp"

namespace {

using hal::Status;
using swarmsat::sim::DosimeterModel;
using swarmsat::sim::I2cBusModel;
using swarmsat::sim::I2cModel;
using swarmsat::sim::SdaFault;

// A one-register device: a write sets it, a read returns it.
class RegisterDevice final : public I2cModel {
 public:
  Status transfer(uint64_t, const uint8_t* w, size_t wlen, uint8_t* r, size_t rlen) override {
    ++transactions;
    if (wlen > 0) value = w[wlen - 1];
    for (size_t i = 0; i < rlen; ++i) r[i] = value;
    return Status::ok;
  }
  uint8_t value = 0x5A;
  int transactions = 0;
};

constexpr uint8_t kImu = 0x68;  // a second device on the dosimeter's bus
constexpr uint8_t kNobody = 0x11;

struct Bus {
  Bus() {
    bus.attach(DosimeterModel::kAddress, dosimeter);
    bus.attach(kImu, imu);
  }
  // RREG 0 of the ADS122C04: its configuration register.
  Status read_dosimeter() {
    const uint8_t rreg0 = 0x20;
    uint8_t v = 0xFF;
    return bus.transfer(0, DosimeterModel::kAddress, &rreg0, 1, &v, 1);
  }
  Status read_imu(uint8_t* out = nullptr) {
    const uint8_t reg = 0x00;
    uint8_t v = 0;
    const Status s = bus.transfer(0, kImu, &reg, 1, &v, 1);
    if (out) *out = v;
    return s;
  }
  DosimeterModel dosimeter{3};
  RegisterDevice imu;
  I2cBusModel bus;
};

TEST(I2cBusModel, RoutesByAddressAndNacksAnEmptyOne) {
  Bus b;
  EXPECT_EQ(b.read_dosimeter(), Status::ok);
  uint8_t v = 0;
  EXPECT_EQ(b.read_imu(&v), Status::ok);
  EXPECT_EQ(v, 0x00);  // the register write of the read's address phase
  EXPECT_EQ(b.bus.transfer(0, kNobody, nullptr, 0, nullptr, 0), Status::nack);
  EXPECT_EQ(b.bus.stats().transactions, 3u);
  EXPECT_EQ(b.bus.stats().nacks, 1u);
  EXPECT_EQ(b.bus.stats().recovery_attempts, 0u);
  EXPECT_EQ(b.bus.device(kImu), &b.imu);
  EXPECT_EQ(b.bus.device(kNobody), nullptr);
}

TEST(I2cBusModel, ALatchedSdaFailsEveryAddressAndNoRecoveryFreesIt) {
  Bus b;
  b.bus.hold_sda_low(SdaFault::latched);
  EXPECT_TRUE(b.bus.sda_low());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b.read_dosimeter(), Status::bus_error);
    EXPECT_EQ(b.read_imu(), Status::bus_error);
    EXPECT_EQ(b.bus.transfer(0, kNobody, nullptr, 0, nullptr, 0),
              Status::bus_error);  // not even a nack
  }
  EXPECT_EQ(b.imu.transactions, 0);  // nothing reached a device
  EXPECT_EQ(b.dosimeter.transactions(), 0u);
  const auto& st = b.bus.stats();
  EXPECT_EQ(st.stuck, 9u);
  EXPECT_EQ(st.recovery_attempts, 9u);  // one per transaction that found the bus stuck
  EXPECT_EQ(st.recoveries, 0u);
  EXPECT_EQ(st.recovery_pulses, 9u * I2cBusModel::kRecoveryPulses);  // nine each, bounded
  EXPECT_FALSE(b.bus.recover());
  // Only cycling the culprit's power lets go.
  b.bus.clear_sda_fault();
  EXPECT_EQ(b.read_dosimeter(), Status::ok);
  EXPECT_EQ(b.read_imu(), Status::ok);
}

TEST(I2cBusModel, AReleasableFaultIsFreedByTheRecoveryAndTheOtherDeviceWorksAgain) {
  Bus b;
  b.bus.hold_sda_low(SdaFault::releasable, 3);  // a slave stopped three bits before its byte's end
  // The transaction that finds the bus stuck fails, for whichever device ...
  EXPECT_EQ(b.read_dosimeter(), Status::bus_error);
  // ... but its recovery clocked the byte out and made a STOP.
  EXPECT_FALSE(b.bus.sda_low());
  const auto& st = b.bus.stats();
  EXPECT_EQ(st.recovery_attempts, 1u);
  EXPECT_EQ(st.recoveries, 1u);
  EXPECT_EQ(st.recovery_pulses, 3u);  // clocking stops as soon as SDA reads high
  // The second device on the bus answers at once, then the first.
  uint8_t v = 0xFF;
  EXPECT_EQ(b.read_imu(&v), Status::ok);
  EXPECT_EQ(v, 0x00);
  EXPECT_EQ(b.read_dosimeter(), Status::ok);
  EXPECT_EQ(st.stuck, 1u);
}

TEST(I2cBusModel, AReleasableFaultLongerThanNinePulsesNeedsTwoRecoveries) {
  Bus b;
  b.bus.hold_sda_low(SdaFault::releasable, 12);
  EXPECT_EQ(b.read_imu(), Status::bus_error);
  EXPECT_TRUE(b.bus.sda_low());  // nine pulses were not enough
  EXPECT_EQ(b.read_imu(), Status::bus_error);
  EXPECT_FALSE(b.bus.sda_low());
  EXPECT_EQ(b.bus.stats().recovery_pulses, 12u);
  EXPECT_EQ(b.bus.stats().recoveries, 1u);
  EXPECT_EQ(b.read_imu(), Status::ok);
}

TEST(I2cBusModel, ARecoveryOfAFreeBusIsJustAStop) {
  I2cBusModel bus;
  EXPECT_TRUE(bus.recover());
  EXPECT_EQ(bus.stats().recovery_pulses, 0u);
  EXPECT_EQ(bus.stats().recoveries, 1u);
}

TEST(I2cBusModel, TheNodeRegistryRoutesThroughTheBus) {
  swarmsat::sim::DeviceRegistry devices;
  auto imu = std::make_unique<RegisterDevice>();
  RegisterDevice* imu_ptr = imu.get();
  devices.attach_i2c(0, kImu, std::move(imu));
  EXPECT_EQ(devices.i2c(0, kImu), imu_ptr);
  EXPECT_EQ(devices.i2c(0, kNobody), nullptr);
  EXPECT_EQ(devices.i2c(1, kImu), nullptr);
  EXPECT_EQ(devices.i2c_bus(1), nullptr);
  ASSERT_NE(devices.i2c_bus(0), nullptr);
  uint8_t v = 0;
  EXPECT_EQ(devices.i2c_transfer(0, kImu, 0, nullptr, 0, &v, 1), Status::ok);
  EXPECT_EQ(devices.i2c_transfer(1, kImu, 0, nullptr, 0, &v, 1), Status::nack);  // an empty bus
  devices.i2c_bus(0)->hold_sda_low(SdaFault::latched);
  EXPECT_EQ(devices.i2c_transfer(0, kImu, 0, nullptr, 0, &v, 1), Status::bus_error);
  EXPECT_EQ(devices.i2c_transfer(0, kNobody, 0, nullptr, 0, &v, 1), Status::bus_error);
  EXPECT_EQ(devices.i2c_bus(0)->stats().recovery_attempts, 2u);
}

}  // namespace
