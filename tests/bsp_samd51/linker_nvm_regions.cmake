# The NVM regions of linker/samd51j19a.ld: where the command sequence store
# and the boot record land (two 8 KiB blocks each, at 0x78000 and 0x7C000,
# below which the code region ends), and that the script's link-time checks
# fail the link when the layout is broken: each mutation of a copy of the
# script must fail with its ASSERT's message.
#   cmake -DCC=arm-none-eabi-gcc -DNM=arm-none-eabi-nm -DLD_SCRIPT=... -DPROBE=linker_probe.c
#         -DWORK=<dir> -P linker_nvm_regions.cmake
set(cpu -mcpu=cortex-m4 -mthumb)
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CC} ${cpu} -c ${PROBE} -o ${WORK}/probe.o RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cannot compile the probe: ${err}")
endif()
file(READ ${LD_SCRIPT} script)

# link(<name> <script text> <extra flags> -> out_rc out_err)
function(link name text flags)
  file(WRITE ${WORK}/${name}.ld "${text}")
  execute_process(COMMAND ${CC} ${cpu} -nostdlib -nostartfiles -T ${WORK}/${name}.ld ${flags}
                          ${WORK}/probe.o -o ${WORK}/${name}.elf
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(link_rc ${rc} PARENT_SCOPE)
  set(link_err "${out}${err}" PARENT_SCOPE)
endfunction()

function(symbol elf name out)
  execute_process(COMMAND ${NM} ${elf} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT syms MATCHES "([0-9a-f]+) [A-Za-z] ${name}\n")
    message(FATAL_ERROR "${name} missing from ${elf}")
  endif()
  set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
endfunction()

set(failures "")

# The script as it is: links at 0 and behind the 16 KiB bootloader.
foreach(origin 0x0 0x4000)
  link(as_is_${origin} "${script}" "-Wl,--defsym=__flash_origin=${origin}")
  if(NOT link_rc EQUAL 0)
    list(APPEND failures "the unchanged script fails to link at ${origin}: ${link_err}")
    continue()
  endif()
  foreach(pair "__nvm_command_store_start=00078000" "__nvm_command_store_end=0007c000"
               "__nvm_boot_record_start=0007c000" "__nvm_boot_record_end=00080000")
    string(REPLACE "=" ";" kv ${pair})
    list(GET kv 0 sym)
    list(GET kv 1 want)
    symbol(${WORK}/as_is_${origin}.elf ${sym} got)
    if(NOT got STREQUAL want)
      list(APPEND failures "${sym} = 0x${got}, expected 0x${want}")
    endif()
  endforeach()
endforeach()

# mutate(<name> <text to replace> <replacement> <flags> <message the link must print>)
function(mutate name from to flags expect)
  string(FIND "${script}" "${from}" at)
  if(at EQUAL -1)
    set(failures "${failures};mutation ${name}: '${from}' is no longer in the script" PARENT_SCOPE)
    return()
  endif()
  string(REPLACE "${from}" "${to}" text "${script}")
  link(${name} "${text}" "${flags}")
  if(link_rc EQUAL 0)
    set(failures "${failures};mutation ${name}: the link succeeded" PARENT_SCOPE)
  elseif(NOT link_err MATCHES "${expect}")
    set(failures "${failures};mutation ${name}: failed without '${expect}': ${link_err}" PARENT_SCOPE)
  else()
    message(STATUS "${name}: refused with '${expect}'")
  endif()
endfunction()

set(cmdseq "CMDSEQ (r)   : ORIGIN = __flash_end - __nvm_reserved_size,")
set(flash "FLASH (rx)   : ORIGIN = __flash_origin, LENGTH = __flash_end - __nvm_reserved_size - __flash_origin")
set(flash_all "FLASH (rx)   : ORIGIN = __flash_origin, LENGTH = __flash_end - __flash_origin")
mutate(one_block "__nvm_command_store_size = 2 * __nvm_block_size;"
       "__nvm_command_store_size = 1 * __nvm_block_size;" "" "command store must be two NVM erase blocks")
mutate(three_blocks "__nvm_command_store_size = 2 * __nvm_block_size;"
       "__nvm_command_store_size = 3 * __nvm_block_size;" "" "command store must be two NVM erase blocks")
mutate(misaligned "${cmdseq}" "CMDSEQ (r)   : ORIGIN = __flash_end - __nvm_reserved_size + 0x200," ""
       "command store not on an NVM block")
mutate(over_boot_record "${cmdseq}" "CMDSEQ (r)   : ORIGIN = __flash_end - __nvm_reserved_size + 0x2000," ""
       "command store overlaps the boot record")
mutate(in_bank_a "${cmdseq}" "CMDSEQ (r)   : ORIGIN = 0x3C000," "" "NVM records must sit in flash bank B")
# Code running into the store: a code region that no longer stops below it,
# and an image placed to end inside the store's blocks.
mutate(code_over_store "${flash}" "${flash_all}" "-Wl,--defsym=__flash_origin=0x7BC00"
       "code overlaps the command store blocks")

list(REMOVE_ITEM failures "")
if(failures)
  string(REPLACE ";" "\n" all "${failures}")
  message(FATAL_ERROR "${all}")
endif()
message(STATUS "linker/samd51j19a.ld: command store 0x78000-0x7BFFF, boot record 0x7C000-0x7FFFF, checks fire")
