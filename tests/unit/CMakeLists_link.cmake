# Unit tests of the UHF ground link's pure pieces (issue 4): SHA-256,
# HMAC-SHA-256 and the V-R3x beacon codec. Included from
# tests/unit/CMakeLists.txt after swarmsat_unit_test() is defined.

swarmsat_unit_test(test_sha256 LIBS swarmsat_firmware)
swarmsat_unit_test(test_hmac LIBS swarmsat_firmware)
swarmsat_unit_test(test_beacon LIBS swarmsat_firmware)
# The beacon test checks docs/formats/beacon.md against the code's field table.
target_compile_definitions(test_beacon PRIVATE
                           SWARMSAT_BEACON_DOC="${PROJECT_SOURCE_DIR}/docs/formats/beacon.md")

# On the host, SHA-256 and HMAC are compared against OpenSSL (libssl-dev).
# Without it those comparisons are skipped with a message, not failed.
find_package(OpenSSL)
if(OpenSSL_FOUND)
  foreach(t test_sha256 test_hmac)
    target_link_libraries(${t} PRIVATE OpenSSL::Crypto)
    target_compile_definitions(${t} PRIVATE SWARMSAT_HAVE_OPENSSL=1)
  endforeach()
else()
  message(STATUS "OpenSSL not found: the SHA-256/HMAC comparisons against OpenSSL will be "
                 "skipped (apt-get install libssl-dev)")
  foreach(t test_sha256 test_hmac)
    target_compile_definitions(${t} PRIVATE SWARMSAT_HAVE_OPENSSL=0)
  endforeach()
endif()
