# Lint of the board code (issue 3 acceptance: nothing reported on bsp_samd51/).
find_program(SWARMSAT_CLANG_TIDY clang-tidy)
find_program(SWARMSAT_CPPCHECK cppcheck)
find_program(SWARMSAT_ARM_CXX arm-none-eabi-g++)
if(SWARMSAT_CLANG_TIDY AND SWARMSAT_CPPCHECK AND SWARMSAT_ARM_CXX)
  add_test(NAME lint_bsp_samd51 COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
    -DDIR=bsp_samd51 -DCLANG_TIDY=${SWARMSAT_CLANG_TIDY} -DCPPCHECK=${SWARMSAT_CPPCHECK}
    -DCXX=${SWARMSAT_ARM_CXX} -P ${CMAKE_CURRENT_SOURCE_DIR}/lint.cmake)
  set_tests_properties(lint_bsp_samd51 PROPERTIES LABELS lint TIMEOUT 300)
else()
  message(STATUS "lint: clang-tidy, cppcheck or arm-none-eabi-g++ missing; no lint test")
endif()
