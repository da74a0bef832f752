# Unit tests of I2C fault isolation (issue 5 item 6, docs/i2c-fault-isolation.md):
# the device guard against a scripted bus, the simulator's I2C bus model with
# a device holding SDA low and the backend's recovery, and the dosimeter task
# through the App on that bus model. Included from tests/unit/CMakeLists.txt
# after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_i2c_guard LIBS swarmsat_firmware)
swarmsat_unit_test(test_i2c_bus_model LIBS swarmsat_sim)
swarmsat_unit_test(test_dosimeter_i2c LIBS swarmsat_firmware swarmsat_sim)
