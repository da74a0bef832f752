# Unit tests of the SX1276 UHF radio (issue 4): LoRa time on air (firmware
# and simulator copies against the same vectors) and the real SX1276 driver
# against the simulator's register-level model. Included from
# tests/unit/CMakeLists.txt after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_lora_airtime LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_sx1276 LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_sim_radio LIBS swarmsat_firmware swarmsat_sim swarmsat_node)
