/*
 * Host stand-in for <util/delay.h>: the delay advances the board's simulated clock
 * (and lets due events such as an ADC completion happen) instead of spinning.
 */
#ifndef PRETOUCH_HAL_HOST_UTIL_DELAY_H
#define PRETOUCH_HAL_HOST_UTIL_DELAY_H

#include "../hal_host.h"

#ifndef F_CPU
#error "F_CPU must be defined (as for avr-libc's util/delay.h)"
#endif

static inline void _delay_us(double us) { hal_delay_us(us); }
static inline void _delay_ms(double ms) { hal_delay_us(ms * 1000.0); }

#endif
