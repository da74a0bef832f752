# Unit tests of the simulator's high-fidelity truth orbits (issue 6, item 2;
# docs/truth-orbits.md). Included from tests/unit/CMakeLists.txt after
# swarmsat_unit_test() is defined.
swarmsat_unit_test(test_truth_orbit LIBS swarmsat_sim)
