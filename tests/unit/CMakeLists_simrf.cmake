# Unit tests of the simulator's RF channel and orbits (issue 4, items 2 and
# 3). Included from tests/unit/CMakeLists.txt after swarmsat_unit_test() is
# defined.
swarmsat_unit_test(test_rf_channel LIBS swarmsat_sim)
swarmsat_unit_test(test_orbit LIBS swarmsat_sim)
swarmsat_unit_test(test_rf_world LIBS swarmsat_sim)
