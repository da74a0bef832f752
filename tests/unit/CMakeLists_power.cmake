# Unit tests of the simulator's Sun, power model and PNG plots (issue 5,
# item 1; docs/power-model.md). Included from tests/unit/CMakeLists.txt after
# swarmsat_unit_test() is defined.
#
# These components are pure (no sockets, no nodes), so each test compiles
# the sources it tests instead of linking all of swarmsat_sim: the tests
# build and run on their own. The same files are in swarmsat_sim
# (port_host/CMakeLists.txt) for the Simulator.
find_package(nlohmann_json 3.10 REQUIRED)

set(SWARMSAT_SIM_DIR ${PROJECT_SOURCE_DIR}/port_host/sim)
set(SWARMSAT_ORBIT_SOURCES
    ${SWARMSAT_SIM_DIR}/orbit/frames.cpp
    ${SWARMSAT_SIM_DIR}/orbit/two_body_j2.cpp
    ${SWARMSAT_SIM_DIR}/orbit/sun.cpp)
set(SWARMSAT_POWER_SOURCES
    ${SWARMSAT_SIM_DIR}/power/attitude.cpp
    ${SWARMSAT_SIM_DIR}/power/solar_array.cpp
    ${SWARMSAT_SIM_DIR}/power/battery.cpp
    ${SWARMSAT_SIM_DIR}/power/loads.cpp
    ${SWARMSAT_SIM_DIR}/power/power_spec.cpp
    ${SWARMSAT_SIM_DIR}/power/power_model.cpp)
set(SWARMSAT_PLOT_SOURCES
    ${SWARMSAT_SIM_DIR}/plot/png_writer.cpp
    ${SWARMSAT_SIM_DIR}/plot/font5x7.cpp
    ${SWARMSAT_SIM_DIR}/plot/line_plot.cpp)

swarmsat_unit_test(test_sun SOURCES ${SWARMSAT_ORBIT_SOURCES})
swarmsat_unit_test(test_power SOURCES ${SWARMSAT_ORBIT_SOURCES} ${SWARMSAT_POWER_SOURCES}
                   LIBS nlohmann_json::nlohmann_json)
swarmsat_unit_test(test_plot SOURCES ${SWARMSAT_PLOT_SOURCES})
