# Unit tests of the power task, the low-power policy and the TID dosimeter
# (issue 5 items 2 and 3): the policy on its own, the power task through the
# App on fake ADCs (with the SX1276 model for the beacon), the ADS122C04
# driver against the simulator's dosimeter model, the dosimeter task and its
# 'R' summary, the model and its radiation environment. Included from
# tests/unit/CMakeLists.txt after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_power_policy LIBS swarmsat_firmware)
swarmsat_unit_test(test_power_task LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_dosimeter LIBS swarmsat_firmware swarmsat_sim)
swarmsat_unit_test(test_dosimeter_model LIBS swarmsat_sim)
