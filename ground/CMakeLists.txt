# swarmsat-ground: the operator's tool (decode, sign, station). Host code:
# exceptions and the standard library are fine here; the codecs come from
# swarmsat_firmware, so the tool and the satellite cannot disagree.
find_package(nlohmann_json 3.10 REQUIRED)

# Everything but main(), so that tests/ground calls the functions directly.
add_library(swarmsat_ground_lib STATIC
  bytes.cpp
  capture.cpp
  cli.cpp
  command_spec.cpp
  decode.cpp
  downlink.cpp
  downlink_archive.cpp
  gps_replay.cpp
  key_file.cpp
  record_types.cpp
  reply.cpp
  script.cpp
  sequence_file.cpp
  sign.cpp
  station.cpp)
target_include_directories(swarmsat_ground_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarmsat_ground_lib PUBLIC swarmsat_firmware nlohmann_json::nlohmann_json)

add_executable(swarmsat-ground main.cpp)
target_link_libraries(swarmsat-ground PRIVATE swarmsat_ground_lib)
set_target_properties(swarmsat-ground PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
