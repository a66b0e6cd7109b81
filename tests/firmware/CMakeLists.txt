# Firmware tests, included from firmware/CMakeLists.txt (not from tests/CMakeLists.txt).
# Test names start with "firmware." so the integrator can select them: ctest -R '^firmware\.'
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  add_test(NAME firmware.gtest_missing COMMAND ${CMAKE_COMMAND} -E echo "GoogleTest not found: install libgtest-dev")
  set_tests_properties(firmware.gtest_missing PROPERTIES WILL_FAIL ON)
  return()
endif()
include(GoogleTest)

add_executable(test_fw_avr_host ${PRETOUCH_FW_TEST_DIR}/test_avr_host.cpp)
target_link_libraries(test_fw_avr_host PRIVATE pretouch_avr_host GTest::gtest_main)
target_include_directories(test_fw_avr_host PRIVATE ${PRETOUCH_FW_TEST_DIR})
target_compile_options(test_fw_avr_host PRIVATE ${PRETOUCH_FW_WARN})
gtest_discover_tests(test_fw_avr_host TEST_PREFIX firmware.host. DISCOVERY_MODE PRE_TEST)

# The chip build: one test per firmware and part (avr-gcc + avr-size check).
foreach(fw ${PRETOUCH_AVR_FIRMWARES})
  foreach(mcu ${PRETOUCH_AVR_MCUS})
    add_test(NAME firmware.avr_build.${fw}.${mcu}
      COMMAND ${CMAKE_COMMAND} -DAVR_GCC=${PRETOUCH_AVR_GCC} -DAVR_SIZE=${PRETOUCH_AVR_SIZE}
              -DSRC=${PRETOUCH_FW_DIR}/avr/${fw}/${fw}.c -DMCU=${mcu}
              -DELF=${PRETOUCH_AVR_OUT}/${fw}_${mcu}.elf
              -DFLASH=${PRETOUCH_AVR_FLASH_${mcu}} -DSRAM=${PRETOUCH_AVR_SRAM_${mcu}}
              -P ${PRETOUCH_FW_DIR}/avr_build.cmake)
    set_tests_properties(firmware.avr_build.${fw}.${mcu} PROPERTIES FIXTURES_SETUP avr_elf_${fw}_${mcu})
  endforeach()
endforeach()

# simavr: the same ELF files the avr_build tests produce, compared with the host model.
if(TARGET pretouch_avr_simavr)
  add_executable(test_fw_simavr ${PRETOUCH_FW_TEST_DIR}/test_simavr.cpp)
  target_link_libraries(test_fw_simavr PRIVATE pretouch_avr_simavr GTest::gtest_main)
  target_include_directories(test_fw_simavr PRIVATE ${PRETOUCH_FW_TEST_DIR})
  target_compile_definitions(test_fw_simavr PRIVATE PRETOUCH_AVR_OUT_DIR="${PRETOUCH_AVR_OUT}")
  target_compile_options(test_fw_simavr PRIVATE ${PRETOUCH_FW_WARN})
  set(_fx)
  foreach(fw ${PRETOUCH_AVR_FIRMWARES})
    foreach(mcu ${PRETOUCH_AVR_MCUS})
      list(APPEND _fx avr_elf_${fw}_${mcu})
    endforeach()
  endforeach()
  gtest_discover_tests(test_fw_simavr TEST_PREFIX firmware.simavr. DISCOVERY_MODE PRE_TEST
    PROPERTIES FIXTURES_REQUIRED "${_fx}")
else()
  add_test(NAME firmware.simavr.missing COMMAND ${CMAKE_COMMAND} -E echo "simavr not found: install libsimavr-dev (pkg-config simavr)")
  set_tests_properties(firmware.simavr.missing PROPERTIES WILL_FAIL ON)
endif()
