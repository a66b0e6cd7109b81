# Firmware tests, added by the top-level CMakeLists.txt after firmware/ (whose targets
# and PRETOUCH_FW_* / PRETOUCH_AVR_* variables they use) when the project builds tests.
# Test names start with "firmware." so that they can be selected: ctest -R '^firmware\.'
set(PRETOUCH_FW_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})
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

# PicoBlaze simulator and WG006 models.
add_executable(test_fw_picoblaze ${PRETOUCH_FW_TEST_DIR}/test_picoblaze.cpp)
target_link_libraries(test_fw_picoblaze PRIVATE pretouch_picoblaze GTest::gtest_main)
target_compile_definitions(test_fw_picoblaze PRIVATE PRETOUCH_PB_DIR="${PRETOUCH_FW_DIR}/picoblaze")
target_compile_options(test_fw_picoblaze PRIVATE ${PRETOUCH_FW_WARN})
gtest_discover_tests(test_fw_picoblaze TEST_PREFIX firmware.picoblaze. DISCOVERY_MODE PRE_TEST)

# opbasm (PyPI) as the reference assembler: same words as ours for both listings.
# make installs it into the virtual environment, whose bin/ is not on CMake's search path:
# look beside the Python that builds us (scikit-build-core passes the venv's) and in .venv.
find_package(Python3 COMPONENTS Interpreter QUIET)
set(_opbasm_hints ${PROJECT_SOURCE_DIR}/.venv/bin)
if(Python3_EXECUTABLE)
  get_filename_component(_py_bin "${Python3_EXECUTABLE}" DIRECTORY)  # the venv's, unresolved
  list(PREPEND _opbasm_hints ${_py_bin})
endif()
find_program(PRETOUCH_OPBASM opbasm HINTS ${_opbasm_hints})
if(PRETOUCH_OPBASM AND Python3_FOUND)
  add_test(NAME firmware.opbasm_matches
    COMMAND ${Python3_EXECUTABLE} ${PRETOUCH_FW_TEST_DIR}/opbasm_check.py --opbasm ${PRETOUCH_OPBASM}
            --pbdir ${PRETOUCH_FW_DIR}/picoblaze --pbdump $<TARGET_FILE:pretouch_pb_dump>
            --work ${CMAKE_CURRENT_BINARY_DIR}/opbasm)
elseif(Python3_FOUND AND Python3_VERSION VERSION_GREATER_EQUAL 3.13)
  # opbasm's installer needs lib2to3, gone in Python 3.13: nothing to compare with there.
  message(STATUS "opbasm not found (Python ${Python3_VERSION}): firmware.opbasm_matches is left out")
else()
  # Where it can be installed, a missing reference assembler is a failure, not a silence.
  add_test(NAME firmware.opbasm_missing COMMAND ${CMAKE_COMMAND} -E echo
    "opbasm not found (looked in ${_opbasm_hints} and PATH): run make build, or firmware/picoblaze/tools/install_opbasm.sh")
  set_tests_properties(firmware.opbasm_missing PROPERTIES WILL_FAIL ON)
endif()

# Co-simulation: one simulated second each; the listing's numbers are asserted as
# what the firmware does (they are findings, see firmware/README.md).
function(pretouch_fw_cosim_test name args)
  string(REPLACE ";" "@@" expect_esc "${ARGN}")
  add_test(NAME firmware.cosim.${name}
    COMMAND ${CMAKE_COMMAND} -DCOSIM=$<TARGET_FILE:pretouch_fw_cosim> "-DARGS=${args}" "-DEXPECT=${expect_esc}"
            -P ${PRETOUCH_FW_TEST_DIR}/test_cosim.cmake)
  if(name MATCHES simavr)
    set_tests_properties(firmware.cosim.${name} PROPERTIES
      FIXTURES_REQUIRED "avr_elf_seashell_atmega168pa;avr_elf_optical_atmega168pa")
  endif()
endfunction()
pretouch_fw_cosim_test(seashell_host "--board seashell --seconds 1"
  "rate 10583\\.[0-9] Hz" "OVER BUDGET" "missed overflows 2[0-9][0-9][0-9][0-9]")
pretouch_fw_cosim_test(seashell_corrected_host "--board seashell --variant corrected --seconds 1"
  "rate 43478\\.[0-9] Hz" "missed overflows 0" "fits")
pretouch_fw_cosim_test(optical_host "--board optical --seconds 1"
  "ch1: 500 samples, rate 500\\.0 Hz" "missed overflows 0" "S/H comes AFTER")
if(TARGET pretouch_avr_simavr)
  pretouch_fw_cosim_test(seashell_simavr "--board seashell --avr simavr --seconds 1"
    "rate 10583\\.[0-9] Hz" "write collisions \\(WCOL\\) 1058[0-9]")
  pretouch_fw_cosim_test(seashell_corrected_simavr "--board seashell --variant corrected --avr simavr --seconds 1"
    "rate 43478\\.[0-9] Hz" "write collisions \\(WCOL\\) 0,")
  pretouch_fw_cosim_test(optical_simavr "--board optical --avr simavr --seconds 1"
    "rate 500\\.0 Hz" "missed overflows 0")
endif()
add_test(NAME firmware.cosim.bad_board COMMAND pretouch_fw_cosim --board sonar)
set_tests_properties(firmware.cosim.bad_board PROPERTIES PASS_REGULAR_EXPRESSION "--board: expected seashell or optical")
