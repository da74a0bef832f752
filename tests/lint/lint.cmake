# Static checks of a source folder for the Cortex-M4F target: clang-tidy with
# the project's .clang-tidy and cppcheck. Fails on any finding.
#   cmake -DSRC=<root> -DDIR=bsp_samd51 -DCLANG_TIDY=... -DCPPCHECK=... -DCXX=arm-none-eabi-g++ -P lint.cmake
set(cpu -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16)
# The cross compiler's own include directories, so clang parses the same headers.
execute_process(COMMAND ${CXX} ${cpu} -E -x c++ -v /dev/null
                OUTPUT_QUIET ERROR_VARIABLE verbose RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cannot ask ${CXX} for its include directories")
endif()
string(REGEX MATCH "search starts here:\n(.*)End of search list" _ "${verbose}")
string(REGEX REPLACE "\n +" ";" dirs "${CMAKE_MATCH_1}")
set(sys "")
foreach(d IN LISTS dirs)
  string(STRIP "${d}" d)
  if(d)
    list(APPEND sys -isystem ${d})
  endif()
endforeach()
file(GLOB_RECURSE files ${SRC}/${DIR}/*.cpp)
set(args --target=arm-none-eabi ${cpu} -std=c++20 -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC
         -DEIGEN_NO_IO -I${SRC} ${sys} -isystem /usr/include/eigen3)
execute_process(COMMAND ${CLANG_TIDY} --quiet ${files} -- ${args}
                WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE tidy ERROR_VARIABLE tidy_err)
string(REGEX MATCHALL "[^\n]*(warning|error): [^\n]*" tidy_findings "${tidy}\n${tidy_err}")
execute_process(COMMAND ${CPPCHECK} --quiet --enable=warning,style,performance,portability
                        --std=c++20 --inline-suppr --suppress=missingIncludeSystem -I ${SRC} ${DIR}/
                WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE cc ERROR_VARIABLE cc_err)
string(REGEX MATCHALL "[^\n]*: (error|warning|style|performance|portability): [^\n]*" cc_all
       "${cc}\n${cc_err}")
# Only what is in the folder counts: headers it includes from elsewhere
# (firmware/) are linted by their own owners.
set(cc_findings "")
foreach(f IN LISTS cc_all)
  if(f MATCHES "^(${SRC}/)?${DIR}/")
    list(APPEND cc_findings "${f}")
  endif()
endforeach()
list(LENGTH files nfiles)
list(LENGTH tidy_findings nt)
list(LENGTH cc_findings nc)
message("${DIR}: ${nfiles} files, clang-tidy ${nt} findings, cppcheck ${nc} findings")
if(nt GREATER 0 OR nc GREATER 0)
  string(REPLACE ";" "\n" all "${tidy_findings};${cc_findings}")
  message(FATAL_ERROR "${all}")
endif()
