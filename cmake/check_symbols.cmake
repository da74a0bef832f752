# cmake -DNM=<arm-none-eabi-nm> -DELF=<image> -P check_symbols.cmake
#
# Fails when the image links anything that allocates, formats text or
# registers destructors: those would break the no-heap rule (DESIGN.md §3) or
# drag newlib's stdio and malloc in behind our back (an assert from a library
# pulls __assert_func -> fiprintf -> malloc -> _sbrk).
if(NOT NM OR NOT ELF)
  message(FATAL_ERROR "usage: cmake -DNM=<nm> -DELF=<elf> -P check_symbols.cmake")
endif()
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${ELF} failed: ${rc}")
endif()

set(forbidden
  malloc calloc realloc free _malloc_r _calloc_r _realloc_r _free_r
  _sbrk _sbrk_r end
  __assert_func __assert
  printf iprintf fprintf fiprintf sprintf siprintf snprintf sniprintf
  vfprintf vfiprintf _vfprintf_r _vfiprintf_r puts fputs
  atexit __cxa_atexit __aeabi_atexit __register_exitproc
  __cxa_guard_acquire _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj
  __cxa_throw __cxa_allocate_exception __cxa_begin_catch __cxa_end_catch __cxa_rethrow
  __cxa_end_cleanup __gxx_personality_v0 _Unwind_Resume)
set(found "")
foreach(sym IN LISTS forbidden)
  if(syms MATCHES "(^|\n)[0-9a-fA-F]* *[A-Za-z] ${sym}(\n|$)")
    list(APPEND found ${sym})
  endif()
endforeach()
if(found)
  message(FATAL_ERROR "${ELF} links forbidden symbols: ${found}\n"
                      "(see the linker map and its cross reference for who pulls them in)")
endif()
message(STATUS "symbol check ok: no heap, stdio, assert or atexit in ${ELF}")
