# Unit tests of the uplink commands (issue 4 item 5): frame and ack codecs,
# the command/parameter tables, the authenticator and the sequence store.
# Included from tests/unit/CMakeLists.txt after swarmsat_unit_test() is defined.
swarmsat_unit_test(test_command_frame LIBS swarmsat_firmware)
# The simulator's NOR array gives the power-cut injection.
swarmsat_unit_test(test_command_auth LIBS swarmsat_firmware swarmsat_sim)

# The golden tags are also re-derived with OpenSSL's HMAC when it is present.
find_package(OpenSSL)
if(OpenSSL_FOUND)
  target_link_libraries(test_command_frame PRIVATE OpenSSL::Crypto)
  target_compile_definitions(test_command_frame PRIVATE SWARMSAT_HAVE_OPENSSL=1)
else()
  target_compile_definitions(test_command_frame PRIVATE SWARMSAT_HAVE_OPENSSL=0)
endif()
