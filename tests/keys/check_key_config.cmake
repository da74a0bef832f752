# Configure-time checks of cmake/command_key.cmake (DESIGN.md §7), run by
# ctest as `command_key_config`:
#   cmake -DROOT=<source tree> -DWORK=<scratch dir> -P check_key_config.cmake
# Each case configures a tiny project (no compiler) that only includes
# cmake/command_key.cmake, and checks that it succeeds or fails with the
# expected message, and what it generated.
cmake_minimum_required(VERSION 3.25)
foreach(v ROOT WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check_key_config: -D${v}= is required")
  endif()
endforeach()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/project")
file(WRITE "${WORK}/project/CMakeLists.txt" "cmake_minimum_required(VERSION 3.25)
project(keycheck NONE)
include(\"${ROOT}/cmake/command_key.cmake\")
")

set(failures 0)
set(n 0)
# check(<name> <target> <expect ok|fail> <regex for output or generated file> [-D...])
function(check name target expect pattern)
  math(EXPR i "${n} + 1")
  set(n ${i} PARENT_SCOPE)
  set(bin "${WORK}/b${i}")
  execute_process(
    COMMAND "${CMAKE_COMMAND}" -S "${WORK}/project" -B "${bin}" -DSWARMSAT_TARGET=${target} ${ARGN}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(all "${out}${err}")
  set(bad "")
  if(expect STREQUAL "ok" AND NOT rc EQUAL 0)
    set(bad "configure failed")
  elseif(expect STREQUAL "fail" AND rc EQUAL 0)
    set(bad "configure succeeded")
  endif()
  set(gen "${bin}/generated/command_key.cpp")
  if(expect STREQUAL "ok" AND NOT bad)
    if(NOT EXISTS "${gen}")
      set(bad "no ${gen}")
    else()
      file(READ "${gen}" text)
      string(APPEND all "${text}")
    endif()
  endif()
  string(REGEX REPLACE "[ \t\r\n]+" " " flat "${all}")  # CMake wraps its messages
  if(NOT bad AND NOT flat MATCHES "${pattern}")
    set(bad "output does not match '${pattern}'")
  endif()
  if(bad)
    message("FAIL ${name}: ${bad}\n${all}")
    math(EXPR f "${failures} + 1")
    set(failures ${f} PARENT_SCOPE)
  else()
    message("ok   ${name}")
  endif()
endfunction()

# Key files must live outside the source tree, and the build tree often is
# inside it: they go to a fresh directory under the system's temp dir.
set(tmp "$ENV{TMPDIR}")
if(tmp STREQUAL "")
  set(tmp "/tmp")
endif()
string(RANDOM LENGTH 12 tag)
set(k "${tmp}/swarmsat-keycheck-${tag}")
file(MAKE_DIRECTORY "${k}")
file(WRITE "${k}/real.key" "# swarm A, made with od -An -tx1 -N32 /dev/urandom\n"
           " 0f 1e 2d 3c 4b 5a 69 78 87 96 a5 b4 c3 d2 e1 F0   # inline comment\n"
           "\t00112233445566778899AABBCCDDEEFF\n")
file(READ "${ROOT}/tests/keys/test-command.key" test_key_text)
file(WRITE "${k}/copy-of-test.key" "${test_key_text}")
file(WRITE "${k}/not-hex.key" "0011223344556677889900112233445z\n")
file(WRITE "${k}/odd.key" "00112233445566778899001122334455f\n")
file(WRITE "${k}/short.key" "000102030405060708090a0b0c0d0e\n")  # 15 bytes
string(REPEAT "ab" 65 long_hex)
file(WRITE "${k}/long.key" "${long_hex}\n")  # 65 bytes
file(WRITE "${k}/min.key" "000102030405060708090a0b0c0d0e0f\n")  # 16 bytes
string(REPEAT "cd" 64 max_hex)
file(WRITE "${k}/max.key" "${max_hex}\n")  # 64 bytes
file(CREATE_LINK "${ROOT}/README.md" "${k}/into-the-tree.key" SYMBOLIC)

check("host defaults to the test key" host ok "Command key: the test key.*return true;")
check("qemu defaults to the test key" qemu-an386 ok "return true;")
check("flight refuses to build without a key" samd51 fail "needs a ground-command key")
check("flight with ALLOW_TEST_KEY warns loudly" samd51 ok
      "FLIGHT IMAGE BUILT WITH THE PUBLIC TEST COMMAND KEY.*return true;" -DSWARMSAT_ALLOW_TEST_KEY=ON)
check("a real key outside the tree" samd51 ok
      "kKey\\[\\] = {0x0f, 0x1e, 0x2d, 0x3c, 0x4b, 0x5a, 0x69, 0x78, 0x87, 0x96, 0xa5, 0xb4, 0xc3, 0xd2, 0xe1, 0xf0, 0x00, 0x11, [^}]*0xee, 0xff}.*return false;"
      -DSWARMSAT_COMMAND_KEY_FILE=${k}/real.key)
check("the test key's bytes under another name still count as the test key" host ok "return true;"
      -DSWARMSAT_COMMAND_KEY_FILE=${k}/copy-of-test.key)
check("flight refuses the test key's bytes without ALLOW_TEST_KEY" samd51 fail "holds the public test key"
      -DSWARMSAT_COMMAND_KEY_FILE=${k}/copy-of-test.key)
check("the test key file itself is allowed inside the tree" host ok "return true;"
      -DSWARMSAT_COMMAND_KEY_FILE=${ROOT}/tests/keys/test-command.key)
check("a key inside the source tree is refused" host fail "is inside the source tree"
      -DSWARMSAT_COMMAND_KEY_FILE=${k}/into-the-tree.key)
check("a relative path is refused" host fail "must be an absolute path"
      -DSWARMSAT_COMMAND_KEY_FILE:STRING=keys/real.key)
check("a missing file" host fail "is not a readable file" -DSWARMSAT_COMMAND_KEY_FILE=${k}/none.key)
check("not hex" host fail "something other than hex" -DSWARMSAT_COMMAND_KEY_FILE=${k}/not-hex.key)
check("odd number of digits" host fail "odd number of hex digits" -DSWARMSAT_COMMAND_KEY_FILE=${k}/odd.key)
check("15 bytes is too short" host fail "decodes to 15 bytes" -DSWARMSAT_COMMAND_KEY_FILE=${k}/short.key)
check("65 bytes is too long" host fail "decodes to 65 bytes" -DSWARMSAT_COMMAND_KEY_FILE=${k}/long.key)
check("16 bytes is enough" host ok "return false;" -DSWARMSAT_COMMAND_KEY_FILE=${k}/min.key)
check("64 bytes is the most" host ok "return false;" -DSWARMSAT_COMMAND_KEY_FILE=${k}/max.key)

file(REMOVE_RECURSE "${k}")
if(failures GREATER 0)
  message(FATAL_ERROR "check_key_config: ${failures} of ${n} cases failed")
endif()
message("check_key_config: all ${n} cases passed")
