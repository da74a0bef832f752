# Unit tests of the S-band task (issue 7 items 3-6): two and three tasks,
# each with the real SX1280 driver over its own simulator model, linked by
# an in-test channel. Included from tests/unit/CMakeLists.txt after
# swarmsat_unit_test() is defined.
swarmsat_unit_test(test_sband_task LIBS swarmsat_firmware swarmsat_sim)
