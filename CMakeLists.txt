cmake_minimum_required(VERSION 3.25)
project(swarmsat VERSION 0.1.0 LANGUAGES C CXX ASM)

# One tree, three targets (DESIGN.md §1). The host build is the default; the
# two ARM targets are configured with cmake/arm-none-eabi.cmake.
set(SWARMSAT_TARGET "host" CACHE STRING "host | samd51 | qemu-an386")
set_property(CACHE SWARMSAT_TARGET PROPERTY STRINGS host samd51 qemu-an386)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE PATHS /usr/share/eigen3/cmake NO_CMAKE_FIND_ROOT_PATH)

include(cmake/warnings.cmake)

# --- target-independent libraries -----------------------------------------
add_library(swarmsat_hal_wire STATIC hal/wire/codec.cpp hal/wire/link.cpp hal/wire/wire_hal.cpp)
target_include_directories(swarmsat_hal_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
swarmsat_freestanding(swarmsat_hal_wire)

include(cmake/command_key.cmake)  # SWARMSAT_COMMAND_KEY_SOURCE (DESIGN.md §7)
file(GLOB_RECURSE SWARMSAT_FIRMWARE_SOURCES CONFIGURE_DEPENDS firmware/*.cpp)
add_library(swarmsat_firmware STATIC ${SWARMSAT_FIRMWARE_SOURCES} ${SWARMSAT_COMMAND_KEY_SOURCE})
target_include_directories(swarmsat_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(swarmsat_firmware PUBLIC Eigen3::Eigen)
swarmsat_freestanding(swarmsat_firmware)

if(SWARMSAT_TARGET STREQUAL "host")
  enable_testing()
  add_subdirectory(port_host)
  add_subdirectory(ground)
  add_subdirectory(tests)
  add_subdirectory(bench)
elseif(SWARMSAT_TARGET STREQUAL "qemu-an386")
  add_subdirectory(bsp_qemu)
elseif(SWARMSAT_TARGET STREQUAL "samd51")
  add_subdirectory(bsp_samd51)
else()
  message(FATAL_ERROR "unknown SWARMSAT_TARGET '${SWARMSAT_TARGET}'")
endif()
