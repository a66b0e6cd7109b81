# cmake -P script: build one firmware for one AVR part and check its size.
# Inputs: AVR_GCC AVR_SIZE SRC MCU ELF FLASH SRAM. Fails (non-zero exit) with a
# message naming what is missing or too big.
foreach(v AVR_GCC AVR_SIZE SRC MCU ELF FLASH SRAM)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "" OR "${${v}}" MATCHES "NOTFOUND$")
    message(FATAL_ERROR "avr_build: ${v} is not set (install Debian gcc-avr, binutils-avr, avr-libc)")
  endif()
endforeach()
get_filename_component(_dir ${ELF} DIRECTORY)
file(MAKE_DIRECTORY ${_dir})
# -Os as avr-gcc firmware is normally built; F_CPU is the board's 16 MHz resonator.
# legacy_bit_names.h gives avr-libc >= 2.2's ATmega168PA header the DDD2 / PD2 / DDB4
# names the thesis's sources use, so the sources stay as printed.
execute_process(COMMAND ${AVR_GCC} -mmcu=${MCU} -DF_CPU=16000000UL -Os -std=gnu99
                        -include ${CMAKE_CURRENT_LIST_DIR}/hal/avr/legacy_bit_names.h
                        -Wall -Wextra -o ${ELF} ${SRC}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-gcc failed for ${MCU} (${SRC}):\n${out}${err}")
endif()
if(NOT "${err}" STREQUAL "")
  message(STATUS "avr-gcc warnings:\n${err}")
endif()
execute_process(COMMAND ${AVR_SIZE} -A ${ELF} RESULT_VARIABLE rc OUTPUT_VARIABLE sz ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-size failed: ${err}")
endif()
set(text 0)
set(data 0)
set(bss 0)
foreach(sec text data bss)
  if(sz MATCHES "\\.${sec}[ \t]+([0-9]+)")
    set(${sec} ${CMAKE_MATCH_1})
  endif()
endforeach()
math(EXPR flash_used "${text} + ${data}")
math(EXPR ram_used "${data} + ${bss}")
message(STATUS "${MCU} ${SRC}: flash ${flash_used}/${FLASH} bytes, static RAM ${ram_used}/${SRAM} bytes")
if(flash_used EQUAL 0)
  message(FATAL_ERROR "avr-size reports an empty .text for ${ELF}")
endif()
if(flash_used GREATER FLASH OR ram_used GREATER SRAM)
  message(FATAL_ERROR "${ELF} does not fit ${MCU}")
endif()
