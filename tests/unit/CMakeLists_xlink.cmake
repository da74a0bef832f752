# Unit tests of the crosslink frames (issue 7 item 3): goldens, round trips,
# every rejection reason, the replay window. Like the GPS parser's test it
# compiles the code under test itself under the address and undefined-
# behaviour sanitizers, so a read one byte past a truncated frame fails the
# test. Included from tests/unit/CMakeLists.txt after swarmsat_unit_test().
set(SWARMSAT_XLINK_SOURCES
  ${PROJECT_SOURCE_DIR}/firmware/comms/crosslink_frame.cpp
  ${PROJECT_SOURCE_DIR}/firmware/comms/frame_tag.cpp
  ${PROJECT_SOURCE_DIR}/firmware/comms/command_frame.cpp
  ${PROJECT_SOURCE_DIR}/firmware/comms/downlink_frame.cpp
  ${PROJECT_SOURCE_DIR}/firmware/core/hmac.cpp
  ${PROJECT_SOURCE_DIR}/firmware/core/sha256.cpp)
swarmsat_unit_test(test_crosslink_frame SOURCES ${SWARMSAT_XLINK_SOURCES})
target_compile_options(test_crosslink_frame PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                       -fno-sanitize-recover=undefined)
target_link_options(test_crosslink_frame PRIVATE -fsanitize=address,undefined)
# The bulk transfer's bookkeeping (sender bursts and bitmap acks, receiver
# reassembly and the link test's bytes), without a radio.
swarmsat_unit_test(test_bulk_transfer LIBS swarmsat_firmware)
