# Wraps a flat binary into UF2 (Microsoft's USB flashing format) for boards
# with a UF2 bootloader, using only the cross toolchain: CMake cannot write
# binary files, so the blocks are spelled as assembler directives around
# .incbin and objcopy turns them into bytes. Then the result is checked.
#   cmake -DBIN=x.bin -DOUT=x.uf2 -DBASE=0x4000 -DCC=arm-none-eabi-gcc
#         -DOBJCOPY=arm-none-eabi-objcopy [-DFAMILY=0x55114460] -P uf2.cmake
# Block layout (512 B): magic0, magic1, flags (0x2000: family id present),
# target address, payload size (256), block number, block count, family id,
# 476 data bytes (256 used), magic end.
if(NOT DEFINED FAMILY)
  set(FAMILY 0x55114460)  # SAMD51, from the UF2 family list
endif()
file(SIZE ${BIN} size)
if(size EQUAL 0)
  message(FATAL_ERROR "uf2: ${BIN} is empty")
endif()
math(EXPR blocks "(${size} + 255) / 256")
math(EXPR last "${blocks} - 1")
set(asm "  .section .uf2,\"a\"\n")
foreach(i RANGE ${last})
  math(EXPR off "${i} * 256")
  math(EXPR addr "${BASE} + ${off}" OUTPUT_FORMAT HEXADECIMAL)
  math(EXPR len "${size} - ${off}")
  if(len GREATER 256)
    set(len 256)
  endif()
  math(EXPR pad "476 - ${len}")
  string(APPEND asm "  .word 0x0A324655, 0x9E5D5157, 0x00002000, ${addr}, 256, ${i}, ${blocks}, ${FAMILY}\n"
                    "  .incbin \"${BIN}\", ${off}, ${len}\n"
                    "  .fill ${pad}, 1, 0\n"
                    "  .word 0x0AB16F30\n")
endforeach()
file(WRITE ${OUT}.S "${asm}")
execute_process(COMMAND ${CC} -c ${OUT}.S -o ${OUT}.o RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "uf2: assembling ${OUT}.S failed")
endif()
execute_process(COMMAND ${OBJCOPY} -O binary -j .uf2 ${OUT}.o ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "uf2: objcopy failed")
endif()
file(REMOVE ${OUT}.S ${OUT}.o)

# Check: size, every block's header, and every payload against the binary.
file(SIZE ${OUT} usize)
math(EXPR want "${blocks} * 512")
if(NOT usize EQUAL want)
  message(FATAL_ERROR "uf2: ${OUT} is ${usize} bytes, expected ${want}")
endif()
file(READ ${OUT} uhex HEX)
file(READ ${BIN} bhex HEX)
function(le32 hex pos outvar)  # little-endian u32 at byte pos of a hex string
  math(EXPR p "${pos} * 2")
  string(SUBSTRING "${hex}" ${p} 8 w)
  string(SUBSTRING "${w}" 6 2 b3)
  string(SUBSTRING "${w}" 4 2 b2)
  string(SUBSTRING "${w}" 2 2 b1)
  string(SUBSTRING "${w}" 0 2 b0)
  set(${outvar} "0x${b3}${b2}${b1}${b0}" PARENT_SCOPE)
endfunction()
foreach(i RANGE ${last})
  math(EXPR b "${i} * 512")
  le32("${uhex}" ${b} m0)
  math(EXPR p "${b} + 508")
  le32("${uhex}" ${p} m2)
  math(EXPR p "${b} + 12")
  le32("${uhex}" ${p} a)
  math(EXPR p "${b} + 28")
  le32("${uhex}" ${p} fam)
  math(EXPR want_a "${BASE} + ${i} * 256")
  if(NOT m0 STREQUAL "0x0a324655" OR NOT m2 STREQUAL "0x0ab16f30" OR NOT a EQUAL want_a
     OR NOT fam EQUAL FAMILY)
    message(FATAL_ERROR "uf2: block ${i} header is wrong (${m0} ${a} ${fam} ${m2})")
  endif()
  math(EXPR off "${i} * 256")
  math(EXPR len "${size} - ${off}")
  if(len GREATER 256)
    set(len 256)
  endif()
  math(EXPR hb "(${b} + 32) * 2")
  math(EXPR ho "${off} * 2")
  math(EXPR hl "${len} * 2")
  string(SUBSTRING "${uhex}" ${hb} ${hl} got)
  string(SUBSTRING "${bhex}" ${ho} ${hl} exp)
  if(NOT got STREQUAL exp)
    message(FATAL_ERROR "uf2: block ${i} payload differs from ${BIN}")
  endif()
endforeach()
message(STATUS "uf2: ${OUT}: ${blocks} blocks at ${BASE}, family ${FAMILY}, checked")
