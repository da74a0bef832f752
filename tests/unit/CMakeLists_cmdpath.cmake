# Unit tests of the wired ground-command path (issue 4 item 5): the telemetry
# snapshot codec, the command handler and, with the real SX1276 driver on the
# simulator's SX1276 model, the beacon task answering inside its window.
# Included from tests/unit/CMakeLists.txt after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_telemetry_snapshot LIBS swarmsat_firmware)
# The snapshot test checks docs/formats/commands.md against the code's field table.
target_compile_definitions(test_telemetry_snapshot PRIVATE
                           SWARMSAT_COMMANDS_DOC="${PROJECT_SOURCE_DIR}/docs/formats/commands.md")
swarmsat_unit_test(test_command_handler LIBS swarmsat_firmware swarmsat_sim)
# cmake/command_key.cmake at configure time: defaults per target, the flight
# build's refusal, the source-tree check and every malformed key file.
add_test(NAME command_key_config
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/command_key_config -P
                 ${PROJECT_SOURCE_DIR}/tests/keys/check_key_config.cmake)
set_tests_properties(command_key_config PROPERTIES LABELS unit TIMEOUT 120)
# The bulk downlink (issue 5 item 5): the air frames' codecs and golden
# vectors, and the downlink task on the SX1276 and SPI NOR models.
swarmsat_unit_test(test_downlink_frame LIBS swarmsat_firmware)
swarmsat_unit_test(test_downlink_task LIBS swarmsat_firmware swarmsat_sim)
