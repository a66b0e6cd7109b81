/*
 * Host register shim for the ATmega168(PA)/328(P): the C interface between the
 * firmware (compiled unchanged on the PC) and the C++ board model in
 * firmware/harness/host.
 *
 * Every register name expands to (*hal_reg_access(addr)), so each read or write of
 * a register is a call into the board model. That is what lets the model
 *   - time-stamp register writes (it detects a write at the next access, by
 *     comparing the register file with a shadow copy),
 *   - drive the firmware's busy-waits: reading SPSR while SPIF is clear runs the
 *     simulated SPI master until it has clocked a byte into this slave,
 *   - keep sei()/cli() in SREG's I bit, where the interrupt dispatcher looks.
 * Addresses are the data-space (memory-mapped) addresses of the datasheet.
 */
#ifndef PRETOUCH_HAL_HOST_H
#define PRETOUCH_HAL_HOST_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Returns the register's byte in the current board's register file. Never NULL:
 * with no board bound it aborts with a message (firmware run outside a harness). */
volatile uint8_t *hal_reg_access(uint16_t addr);
/* Busy-wait of the given length in microseconds of simulated CPU time. */
void hal_delay_us(double us);
/* Global interrupt enable/disable: sets/clears SREG bit 7 through the model. */
void hal_sei(void);
void hal_cli(void);

#ifdef __cplusplus
}
#endif

#define HAL_REG8(addr) (*hal_reg_access(addr))

/* ISR(vector) defines a plain callable function. HAL_FW_PREFIX (set per firmware on
 * the compiler command line) keeps the two boards' handlers apart when both are
 * linked into one host program: ISR(INT0_vect) in the seashell build becomes
 * void seashell_INT0_vect(void). */
#ifndef HAL_FW_PREFIX
#define HAL_FW_PREFIX fw
#endif
#define HAL_CAT2_(a, b) a##_##b
#define HAL_CAT2(a, b) HAL_CAT2_(a, b)
#define HAL_ISR_NAME(vector) HAL_CAT2(HAL_FW_PREFIX, vector)

#endif
