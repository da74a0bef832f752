# Tests of the ground tool (ground/): the library's functions called
# directly, the station protocol against a fake simulator, the binary run as
# an operator would, and the Kaitai description of the beacon checked
# against the code's field table.
set(SWARMSAT_GROUND_TEST_DEFS SWARMSAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SWARMSAT_GROUND_BIN="$<TARGET_FILE:swarmsat-ground>")

add_executable(test_ground
  test_ground_decode.cpp
  test_ground_sign.cpp
  test_ground_script.cpp
  test_ground_station.cpp
  test_ground_cli.cpp
  test_ground_downlink.cpp
  test_ground_gps.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/support/invariant.cpp)
target_include_directories(test_ground PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_ground PRIVATE swarmsat_ground_lib GTest::gtest_main)
target_compile_definitions(test_ground PRIVATE ${SWARMSAT_GROUND_TEST_DEFS})
add_dependencies(test_ground swarmsat-ground)  # the CLI tests run the binary
gtest_discover_tests(test_ground TEST_PREFIX "ground." DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS unit TIMEOUT 60)

add_executable(test_ground_ksy test_ground_ksy.cpp ${PROJECT_SOURCE_DIR}/tests/unit/support/invariant.cpp)
target_include_directories(test_ground_ksy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_ground_ksy PRIVATE swarmsat_firmware GTest::gtest_main)
target_compile_definitions(test_ground_ksy PRIVATE SWARMSAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_ground_ksy TEST_PREFIX "ground." DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS unit TIMEOUT 60)
