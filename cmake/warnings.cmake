# Flags shared by all targets.
add_compile_options(-Wall -Wextra -Wshadow -Wno-psabi)
# __FILE__ relative to the tree: shorter invariant strings in flash, same on every machine.
add_compile_options(-fmacro-prefix-map=${CMAKE_SOURCE_DIR}/=)

# Firmware rules (DESIGN.md §3) for the code that flies: no exceptions, no
# RTTI, -O2 (Eigen at -Os runs ~3x more instructions; toolchain-facts §3).
function(swarmsat_freestanding tgt)
  target_compile_options(${tgt} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>
    $<$<NOT:$<CONFIG:Debug>>:-O2>)
  target_compile_definitions(${tgt} PUBLIC EIGEN_NO_MALLOC EIGEN_NO_IO)
endfunction()

# Host builds can run everything under AddressSanitizer and UBSan:
#   cmake --preset host -DSWARMSAT_SANITIZE=ON   (or: make test-asan)
option(SWARMSAT_SANITIZE "host build with -fsanitize=address,undefined" OFF)
if(SWARMSAT_SANITIZE AND SWARMSAT_TARGET STREQUAL "host")
  # vptr checks need RTTI, which the firmware is built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
