# The satellite as a Linux process, and the simulator that flies several.
set(SWARMSAT_BIN_DIR ${CMAKE_BINARY_DIR}/bin)

add_library(swarmsat_node STATIC node/fd_stream.cpp node/host_node.cpp)
target_link_libraries(swarmsat_node PUBLIC swarmsat_firmware swarmsat_hal_wire)

add_executable(swarmsat-node node/main.cpp)
target_link_libraries(swarmsat-node PRIVATE swarmsat_node)
set_target_properties(swarmsat-node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${SWARMSAT_BIN_DIR})

find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
add_library(swarmsat_sim STATIC
  sim/devices/nor_flash.cpp
  sim/devices/storage_device.cpp
  sim/devices/spi_nor_model.cpp
  sim/devices/sx1276_model.cpp
  sim/devices/sx1280_model.cpp
  sim/devices/dosimeter_model.cpp
  sim/devices/gps_receiver_model.cpp
  sim/devices/i2c_bus_model.cpp
  sim/rf/lora_airtime.cpp
  sim/rf/link_budget.cpp
  sim/rf/lora_phy.cpp
  sim/rf/channel.cpp
  sim/orbit/frames.cpp
  sim/orbit/two_body_j2.cpp
  sim/orbit/ground_station.cpp
  sim/orbit/ephemeris.cpp
  sim/orbit/sun.cpp
  sim/orbit/gravity_field.cpp
  sim/orbit/atmosphere.cpp
  sim/orbit/srp.cpp
  sim/orbit/moon.cpp
  sim/orbit/third_body.cpp
  sim/orbit/dop853.cpp
  sim/orbit/truth_propagator.cpp
  sim/power/attitude.cpp
  sim/power/solar_array.cpp
  sim/power/battery.cpp
  sim/power/loads.cpp
  sim/power/power_spec.cpp
  sim/power/power_model.cpp
  sim/plot/png_writer.cpp
  sim/plot/font5x7.cpp
  sim/plot/line_plot.cpp
  sim/ground_tool_link.cpp
  sim/rf_world.cpp
  sim/event_log.cpp
  sim/scenario.cpp
  sim/simulator.cpp
  sim/simulator_launch.cpp
  sim/simulator_wire.cpp
  sim/power_report.cpp
  sim/nav_report.cpp
  sim/range_report.cpp
  sim/rtn_report.cpp
  sim/swarm_report.cpp
  sim/summary.cpp)
target_include_directories(swarmsat_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(swarmsat_sim PUBLIC swarmsat_hal_wire nlohmann_json::nlohmann_json Threads::Threads)

add_executable(swarmsat-sim sim/main.cpp)
target_link_libraries(swarmsat-sim PRIVATE swarmsat_sim swarmsat_node)
set_target_properties(swarmsat-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${SWARMSAT_BIN_DIR})
