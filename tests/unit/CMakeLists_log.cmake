# Unit tests of the flight log on external SPI NOR flash (issue 5 item 4):
# the simulator's W25Q128JV-class model, the firmware driver against it, the
# record codec (golden vectors of docs/formats/log-records.md) and the log
# store, with its power-cut sweeps. Included from tests/unit/CMakeLists.txt
# after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_spi_nor_model LIBS swarmsat_sim)
swarmsat_unit_test(test_spi_nor LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_log_record LIBS swarmsat_firmware)
swarmsat_unit_test(test_log_store LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_log_power_cut LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_flight_log LIBS swarmsat_firmware swarmsat_sim)
