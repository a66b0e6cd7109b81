# The chip build. avr-gcc is called by ctest (tests firmware.avr_build.*), not at
# configure or build time, so a missing or broken AVR toolchain fails `make test`
# with a message instead of failing the whole configure. The host targets never see
# an AVR flag.
find_program(PRETOUCH_AVR_GCC avr-gcc)
find_program(PRETOUCH_AVR_SIZE avr-size)
set(PRETOUCH_AVR_OUT ${CMAKE_CURRENT_BINARY_DIR}/avr)
set(PRETOUCH_AVR_FIRMWARES seashell optical)
set(PRETOUCH_AVR_MCUS atmega168pa atmega328p)
# Flash and SRAM of each part (datasheet): the size check fails when a build overflows.
set(PRETOUCH_AVR_FLASH_atmega168pa 16384)
set(PRETOUCH_AVR_SRAM_atmega168pa 1024)
set(PRETOUCH_AVR_FLASH_atmega328p 32768)
set(PRETOUCH_AVR_SRAM_atmega328p 2048)
# Manual target: cmake --build <dir> --target avr_firmware
set(_avr_outputs)
foreach(fw ${PRETOUCH_AVR_FIRMWARES})
  foreach(mcu ${PRETOUCH_AVR_MCUS})
    set(_elf ${PRETOUCH_AVR_OUT}/${fw}_${mcu}.elf)
    list(APPEND _avr_outputs ${_elf})
    add_custom_command(OUTPUT ${_elf}
      COMMAND ${CMAKE_COMMAND} -DAVR_GCC=${PRETOUCH_AVR_GCC} -DAVR_SIZE=${PRETOUCH_AVR_SIZE}
              -DSRC=${PRETOUCH_FW_DIR}/avr/${fw}/${fw}.c -DMCU=${mcu} -DELF=${_elf}
              -DFLASH=${PRETOUCH_AVR_FLASH_${mcu}} -DSRAM=${PRETOUCH_AVR_SRAM_${mcu}}
              -P ${PRETOUCH_FW_DIR}/avr_build.cmake
      DEPENDS ${PRETOUCH_FW_DIR}/avr/${fw}/${fw}.c ${PRETOUCH_FW_DIR}/avr_build.cmake
              ${PRETOUCH_FW_DIR}/hal/avr/legacy_bit_names.h
      COMMENT "avr-gcc ${fw} for ${mcu}")
  endforeach()
endforeach()
add_custom_target(avr_firmware DEPENDS ${_avr_outputs})
