# One QEMU boot test with an exact exit code:
#   cmake -DQEMU=<qemu-system-arm> -DELF=<image> -DMODE="<mode args>" -DEXPECT=<code>
#         [-DMATCH=<regex>] [-DTIMEOUT=<seconds>] -P run_qemu.cmake
#
# Why a wrapper: ctest's PASS_REGULAR_EXPRESSION ignores the exit code, and
# the code is the result (bsp_qemu/exit_codes.hpp). A hang ends at TIMEOUT
# with "Process terminated due to timeout", which is no number, so it fails.
foreach(v QEMU ELF EXPECT)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "run_qemu.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT DEFINED TIMEOUT)
  set(TIMEOUT 60)
endif()
if(NOT EXISTS "${ELF}")
  message(FATAL_ERROR "no image at ${ELF} (was the qemu-an386 build skipped or broken?)")
endif()

set(cmd ${QEMU} -M mps2-an386 -nographic -monitor none
        -semihosting-config enable=on,target=native -kernel ${ELF})
if(NOT "${MODE}" STREQUAL "")
  list(APPEND cmd -append "${MODE}")
endif()
list(JOIN cmd " " shown)
message(STATUS "${shown}")

string(TIMESTAMP t0 "%s")
execute_process(COMMAND ${cmd}
  INPUT_FILE /dev/null
  TIMEOUT ${TIMEOUT}
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out
  ERROR_VARIABLE err)
string(TIMESTAMP t1 "%s")
math(EXPR secs "${t1} - ${t0}")
message(STATUS "exit: ${rc} (expected ${EXPECT}), ~${secs} s\n--- stdout\n${out}--- stderr\n${err}---")

if(NOT "${rc}" STREQUAL "${EXPECT}")
  message(FATAL_ERROR "QEMU exit status '${rc}', expected ${EXPECT}")
endif()
if(DEFINED MATCH AND NOT "${MATCH}" STREQUAL "" AND NOT out MATCHES "${MATCH}")
  message(FATAL_ERROR "output does not match '${MATCH}'")
endif()
