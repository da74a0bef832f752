# Unit tests of the SX1280 S-band radio (issue 7, items 1 and 2): the
# simulator's SPI-command model on its own, and the real SX1280 driver
# against two model instances. Included from tests/unit/CMakeLists.txt after
# swarmsat_unit_test() is defined.
swarmsat_unit_test(test_sx1280_model LIBS swarmsat_sim)
swarmsat_unit_test(test_sx1280_driver LIBS swarmsat_firmware swarmsat_sim)
# The S-band channel and ranging in the simulator's RF world (issue 7, item 2).
swarmsat_unit_test(test_sim_sband LIBS swarmsat_sim)
swarmsat_unit_test(test_sim_sband_e2e LIBS swarmsat_firmware swarmsat_sim swarmsat_node)
# SpiDevice::transfer_when over the wire (spi_xfer_when) against the SX1280 model's BUSY.
swarmsat_unit_test(test_sim_spi_when LIBS swarmsat_firmware swarmsat_sim swarmsat_node)
swarmsat_unit_test(test_sim_spi_batch LIBS swarmsat_firmware swarmsat_sim swarmsat_node)
