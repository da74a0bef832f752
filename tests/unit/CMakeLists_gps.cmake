# Unit tests of the GPS driver (issue 6 item 1): the SkyTraq encoders, the
# NMEA/binary stream parser and the driver's bounded ACK wait. Like the wire
# codec's test, it compiles the parser itself under the address and
# undefined-behaviour sanitizers, so a read past a frame fails the test.
# Included from tests/unit/CMakeLists.txt after swarmsat_unit_test().
set(SWARMSAT_GPS_SOURCES
  ${PROJECT_SOURCE_DIR}/firmware/drivers/gps/gps_parser.cpp
  ${PROJECT_SOURCE_DIR}/firmware/drivers/gps/gps_driver.cpp
  ${PROJECT_SOURCE_DIR}/firmware/drivers/gps/skytraq.cpp)
swarmsat_unit_test(test_gps SOURCES ${SWARMSAT_GPS_SOURCES})
target_compile_options(test_gps PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                       -fno-sanitize-recover=undefined)
target_link_options(test_gps PRIVATE -fsanitize=address,undefined)
