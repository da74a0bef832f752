# The ground-command key (DESIGN.md §7): provisioned at build time from a file
# outside the repository, never committed. Included from the root
# CMakeLists.txt; sets SWARMSAT_COMMAND_KEY_SOURCE, the generated
# ${CMAKE_BINARY_DIR}/generated/command_key.cpp that defines
# swarmsat::app::command_key() and command_key_is_test_key()
# (firmware/app/command_key.hpp).
#
#   -DSWARMSAT_COMMAND_KEY_FILE=/abs/path/swarm.key
#       a text file holding the key as hex digits, 16..64 bytes once decoded;
#       whitespace is ignored, and so is everything from a '#' to the end of
#       its line. Checked here, at configure time. A path inside the source
#       tree is refused (it would end up committed), except the test key.
#   -DSWARMSAT_ALLOW_TEST_KEY=ON
#       lets a samd51 flight build fall back to the test key (CI has no real
#       key: the Makefile's `flight` target passes it). Host and QEMU builds
#       fall back to the test key without it.
#
# Operator's procedure: docs/formats/commands.md ("Keys"), docs/flashing.md.

set(SWARMSAT_COMMAND_KEY_FILE "" CACHE FILEPATH
    "hex key file for ground-command authentication (outside the repository)")
option(SWARMSAT_ALLOW_TEST_KEY "samd51: build with the public test key when no key file is given" OFF)

get_filename_component(_swk_root "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(_swk_test_file "${_swk_root}/tests/keys/test-command.key")

# Reads a key file into lower-case hex in `out`, or stops the configure with
# the reason.
function(_swarmsat_read_key_hex out file)
  if(NOT EXISTS "${file}" OR IS_DIRECTORY "${file}")
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE: '${file}' is not a readable file")
  endif()
  file(READ "${file}" text)
  string(REGEX REPLACE "#[^\n]*" "" text "${text}")  # comments
  string(REGEX REPLACE "[ \t\r\n]+" "" text "${text}")  # whitespace
  if(NOT text MATCHES "^[0-9a-fA-F]*$")
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE: '${file}' holds something other than hex "
                        "digits, whitespace and '#' comments")
  endif()
  string(LENGTH "${text}" n)
  math(EXPR odd "${n} % 2")
  math(EXPR bytes "${n} / 2")
  if(odd)
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE: '${file}' has an odd number of hex digits (${n})")
  endif()
  if(bytes LESS 16 OR bytes GREATER 64)
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE: '${file}' decodes to ${bytes} bytes; a key "
                        "must be 16..64 bytes (32 random bytes recommended)")
  endif()
  string(TOLOWER "${text}" text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

if(SWARMSAT_COMMAND_KEY_FILE STREQUAL "")
  if(SWARMSAT_TARGET STREQUAL "samd51")
    if(NOT SWARMSAT_ALLOW_TEST_KEY)
      message(FATAL_ERROR
        "The samd51 flight image needs a ground-command key: configure with "
        "-DSWARMSAT_COMMAND_KEY_FILE=/absolute/path/to/key (a hex file kept outside the "
        "repository; see docs/formats/commands.md, \"Keys\"), or with "
        "-DSWARMSAT_ALLOW_TEST_KEY=ON for an image that must never fly.")
    endif()
    message(WARNING
      "\n*** FLIGHT IMAGE BUILT WITH THE PUBLIC TEST COMMAND KEY ***\n"
      "Anyone can command this image. SWARMSAT_ALLOW_TEST_KEY=ON is for CI and the bench only;\n"
      "a satellite flies with -DSWARMSAT_COMMAND_KEY_FILE=<real key>. It prints 'KEY test' at boot.\n")
  else()
    message(STATUS "Command key: the test key (tests/keys/test-command.key); "
                   "-DSWARMSAT_COMMAND_KEY_FILE=<file> for a real one")
  endif()
  set(_swk_file "${_swk_test_file}")
else()
  if(NOT IS_ABSOLUTE "${SWARMSAT_COMMAND_KEY_FILE}")
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE must be an absolute path "
                        "(got '${SWARMSAT_COMMAND_KEY_FILE}')")
  endif()
  file(REAL_PATH "${SWARMSAT_COMMAND_KEY_FILE}" _swk_file)
  file(REAL_PATH "${_swk_root}" _swk_root_real)
  file(REAL_PATH "${_swk_test_file}" _swk_test_real)
  cmake_path(IS_PREFIX _swk_root_real "${_swk_file}" NORMALIZE _swk_inside)
  if(_swk_inside AND NOT _swk_file STREQUAL _swk_test_real)
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE '${_swk_file}' is inside the source tree "
                        "'${_swk_root_real}': keep keys outside the repository (DESIGN.md §7)")
  endif()
  message(STATUS "Command key: from SWARMSAT_COMMAND_KEY_FILE")
endif()

_swarmsat_read_key_hex(_swk_hex "${_swk_file}")
_swarmsat_read_key_hex(_swk_test_hex "${_swk_test_file}")
if(_swk_hex STREQUAL _swk_test_hex)
  set(_swk_is_test true)
  if(SWARMSAT_TARGET STREQUAL "samd51" AND NOT SWARMSAT_ALLOW_TEST_KEY)
    message(FATAL_ERROR "SWARMSAT_COMMAND_KEY_FILE holds the public test key; a samd51 flight "
                        "image takes it only with -DSWARMSAT_ALLOW_TEST_KEY=ON")
  endif()
else()
  set(_swk_is_test false)
endif()
# A new key (or an edit of the file) re-runs the configure step.
set_property(DIRECTORY "${CMAKE_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_swk_file}")

string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1, " _swk_bytes "${_swk_hex}")
string(REGEX REPLACE ", $" "" _swk_bytes "${_swk_bytes}")
set(_swk_text "// Generated by cmake/command_key.cmake at configure time. Holds the command
// key: never commit, never copy out of the build directory.
#include \"firmware/app/command_key.hpp\"

#include <cstdint>

namespace swarmsat::app {
namespace {
constexpr uint8_t kKey[] = {${_swk_bytes}};
}  // namespace

comms::KeyRef command_key() { return {kKey, sizeof(kKey)}; }
bool command_key_is_test_key() { return ${_swk_is_test}; }

}  // namespace swarmsat::app
")

set(SWARMSAT_COMMAND_KEY_SOURCE "${CMAKE_BINARY_DIR}/generated/command_key.cpp")
# Rewritten only when it changes (no rebuild on every configure), and
# readable by its owner only.
set(_swk_old "")
if(EXISTS "${SWARMSAT_COMMAND_KEY_SOURCE}")
  file(READ "${SWARMSAT_COMMAND_KEY_SOURCE}" _swk_old)
endif()
if(NOT _swk_old STREQUAL _swk_text)
  file(WRITE "${SWARMSAT_COMMAND_KEY_SOURCE}" "${_swk_text}")
endif()
file(CHMOD "${SWARMSAT_COMMAND_KEY_SOURCE}" PERMISSIONS OWNER_READ OWNER_WRITE)

unset(_swk_old)
unset(_swk_text)
unset(_swk_hex)
unset(_swk_test_hex)
unset(_swk_bytes)
