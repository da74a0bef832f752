# Register-level host tests of the SAMD51 drivers (bsp_samd51/drivers): each
# driver runs against a RAM register block and the test checks what it wrote.
file(GLOB SWARMSAT_BSP_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bsp_samd51/drivers/*.cpp)
file(GLOB SWARMSAT_BSP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(SWARMSAT_BSP_DRIVER_SOURCES AND SWARMSAT_BSP_TESTS)
  add_library(swarmsat_bsp_samd51_host STATIC ${SWARMSAT_BSP_DRIVER_SOURCES})
  target_include_directories(swarmsat_bsp_samd51_host PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(swarmsat_bsp_samd51_host PUBLIC swarmsat_firmware)
  add_executable(test_bsp_samd51 ${SWARMSAT_BSP_TESTS})
  target_link_libraries(test_bsp_samd51 PRIVATE swarmsat_bsp_samd51_host GTest::gtest_main)
  gtest_discover_tests(test_bsp_samd51 DISCOVERY_TIMEOUT 30 PROPERTIES LABELS bsp)
endif()
