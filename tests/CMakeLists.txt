find_package(GTest 1.12 REQUIRED CONFIG)
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(bsp_samd51)
add_subdirectory(qemu)  # defines SWARMSAT_AN386_ELF when the cross toolchain is there
add_subdirectory(sim)
add_subdirectory(lint)
add_subdirectory(ground)
