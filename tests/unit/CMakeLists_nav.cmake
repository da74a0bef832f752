# Unit tests of the on-board navigation (issue 6 item 4, firmware/nav): the
# force model's pieces, time and frames, and the orbit EKF (float against its
# double oracle) on same-model truth. Included from tests/unit/CMakeLists.txt.
swarmsat_unit_test(test_orbit_ekf LIBS swarmsat_firmware)
# The simulator's GPS receiver model (issue 6 item 3).
swarmsat_unit_test(test_gps_model LIBS swarmsat_sim)
# The orbit EKF against the simulator's high-fidelity truth (issue 6 acceptance).
swarmsat_unit_test(test_nav_truth LIBS swarmsat_firmware swarmsat_sim)
# The nav task with the GPS model's byte stream (issue 6 item 5).
swarmsat_unit_test(test_nav_task LIBS swarmsat_firmware swarmsat_sim)
# The SX1280 range calibration (issue 7 item 5).
swarmsat_unit_test(test_range_calibration LIBS swarmsat_firmware)
# Relative navigation from ranges to teammates (issue 7 item 7).
swarmsat_unit_test(test_range_nav LIBS swarmsat_firmware)
# Team knowledge: the state-sharing rule (issue 7 item 6), against the high-fidelity truth.
swarmsat_unit_test(test_team_knowledge LIBS swarmsat_firmware swarmsat_sim)
