# pretouch firmware: the thesis's AVR and PicoBlaze programs, the host register shim,
# the host and simavr harnesses, the PicoBlaze simulator and the co-simulation.
# Works as add_subdirectory(firmware) of the top level and standalone (the firmware
# alone, no tests): cmake -S firmware -B build/fw && cmake --build build/fw -j2
# Its tests live in tests/firmware, which the top level adds when it builds tests; this
# file takes nothing from tests/.
cmake_minimum_required(VERSION 3.18)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(pretouch_firmware LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

set(PRETOUCH_FW_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(PRETOUCH_FW_WARN -Wall -Wextra -Wpedantic -Wshadow)

# ---- the thesis firmware compiled for the PC against the register shim ----------
# The sources are compiled unchanged; only names are mapped on the command line so
# both boards (and the harness's own main) can live in one program.
add_library(pretouch_fw_seashell_host OBJECT avr/seashell/seashell.c)
target_compile_definitions(pretouch_fw_seashell_host PRIVATE F_CPU=16000000UL
  main=seashell_main HAL_FW_PREFIX=seashell SPI_SlaveReceive=seashell_SPI_SlaveReceive)
add_library(pretouch_fw_optical_host OBJECT avr/optical/optical.c)
target_compile_definitions(pretouch_fw_optical_host PRIVATE F_CPU=16000000UL
  main=optical_main HAL_FW_PREFIX=optical SPI_SlaveReceive=optical_SPI_SlaveReceive
  ch=optical_ch idx=optical_idx idx_to_ch=optical_idx_to_ch)
foreach(t pretouch_fw_seashell_host pretouch_fw_optical_host)
  target_include_directories(${t} PRIVATE ${PRETOUCH_FW_DIR}/hal/host)
  # -fexceptions: the model may throw (a hung busy-wait) through the firmware's frames.
  target_compile_options(${t} PRIVATE -std=gnu99 -fexceptions -Wall -Wextra)
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

add_library(pretouch_avr_host STATIC
  harness/host/avr_board.cpp
  harness/host/scripted_master.cpp
  $<TARGET_OBJECTS:pretouch_fw_seashell_host>
  $<TARGET_OBJECTS:pretouch_fw_optical_host>)
target_include_directories(pretouch_avr_host PUBLIC ${PRETOUCH_FW_DIR}/harness/host)
target_compile_options(pretouch_avr_host PRIVATE ${PRETOUCH_FW_WARN})
set_target_properties(pretouch_avr_host PROPERTIES POSITION_INDEPENDENT_CODE ON)

include(${CMAKE_CURRENT_SOURCE_DIR}/avr.cmake)

# ---- simavr: the chip's ELF run instruction by instruction (Debian libsimavr-dev) --
# Found directly rather than through simavr.pc, whose Requires.private on libelf.pc
# fails on machines without libelf-dev although libsimavr.so links fine without it.
find_path(PRETOUCH_SIMAVR_INCLUDE sim_avr.h PATH_SUFFIXES simavr)
find_library(PRETOUCH_SIMAVR_LIB NAMES simavr)
set(SIMAVR_FOUND OFF)
if(PRETOUCH_SIMAVR_INCLUDE AND PRETOUCH_SIMAVR_LIB)
  set(SIMAVR_FOUND ON)
endif()
if(SIMAVR_FOUND)
  add_library(pretouch_avr_simavr STATIC harness/simavr/simavr_board.cpp)
  target_include_directories(pretouch_avr_simavr PUBLIC ${PRETOUCH_FW_DIR}/harness/simavr)
  target_include_directories(pretouch_avr_simavr SYSTEM PRIVATE ${PRETOUCH_SIMAVR_INCLUDE})
  target_link_libraries(pretouch_avr_simavr PUBLIC pretouch_avr_host ${PRETOUCH_SIMAVR_LIB})
  target_compile_options(pretouch_avr_simavr PRIVATE ${PRETOUCH_FW_WARN})
  set_target_properties(pretouch_avr_simavr PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/picoblaze.cmake)

# What tests/firmware (a sibling directory of the top level) needs to know of this build.
if(NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  foreach(v PRETOUCH_FW_DIR PRETOUCH_FW_WARN PRETOUCH_AVR_GCC PRETOUCH_AVR_SIZE PRETOUCH_AVR_OUT
            PRETOUCH_AVR_FIRMWARES PRETOUCH_AVR_MCUS)
    set(${v} "${${v}}" PARENT_SCOPE)
  endforeach()
  foreach(mcu ${PRETOUCH_AVR_MCUS})
    set(PRETOUCH_AVR_FLASH_${mcu} ${PRETOUCH_AVR_FLASH_${mcu}} PARENT_SCOPE)
    set(PRETOUCH_AVR_SRAM_${mcu} ${PRETOUCH_AVR_SRAM_${mcu}} PARENT_SCOPE)
  endforeach()
endif()
