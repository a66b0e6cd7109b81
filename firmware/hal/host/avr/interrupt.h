/*
 * Host stand-in for <avr/interrupt.h>: ISR() defines a callable handler (the board
 * model calls it when the interrupt would be taken), sei()/cli() go through the
 * model so the I bit in SREG is tracked.
 */
#ifndef PRETOUCH_HAL_HOST_AVR_INTERRUPT_H
#define PRETOUCH_HAL_HOST_AVR_INTERRUPT_H

#include "../hal_host.h"

/* The vector names stay bare tokens: HAL_ISR_NAME pastes the firmware prefix. */
#define ISR(vector, ...) void HAL_ISR_NAME(vector)(void); void HAL_ISR_NAME(vector)(void)
#define sei() hal_sei()
#define cli() hal_cli()

#endif
