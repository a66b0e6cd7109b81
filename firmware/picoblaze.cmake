# PicoBlaze simulator library, CLI-free co-simulation executable.
add_library(pretouch_picoblaze STATIC picoblaze/sim/picoblaze.cpp picoblaze/sim/wg006.cpp)
target_include_directories(pretouch_picoblaze PUBLIC ${PRETOUCH_FW_DIR}/picoblaze/sim ${PRETOUCH_FW_DIR}/harness/host)
target_compile_options(pretouch_picoblaze PRIVATE ${PRETOUCH_FW_WARN})
set_target_properties(pretouch_picoblaze PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(pretouch_fw_cosim cosim/cosim.cpp)
target_link_libraries(pretouch_fw_cosim PRIVATE pretouch_picoblaze pretouch_avr_host)
target_compile_definitions(pretouch_fw_cosim PRIVATE PRETOUCH_PB_DIR="${PRETOUCH_FW_DIR}/picoblaze"
  PRETOUCH_AVR_OUT_DIR="${PRETOUCH_AVR_OUT}")
if(TARGET pretouch_avr_simavr)
  target_link_libraries(pretouch_fw_cosim PRIVATE pretouch_avr_simavr)
  target_compile_definitions(pretouch_fw_cosim PRIVATE PRETOUCH_HAVE_SIMAVR=1)
endif()
target_compile_options(pretouch_fw_cosim PRIVATE ${PRETOUCH_FW_WARN})

add_executable(pretouch_pb_dump picoblaze/sim/pb_dump.cpp)
target_link_libraries(pretouch_pb_dump PRIVATE pretouch_picoblaze)
target_compile_options(pretouch_pb_dump PRIVATE ${PRETOUCH_FW_WARN})
