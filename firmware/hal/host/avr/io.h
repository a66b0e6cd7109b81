/*
 * Host stand-in for avr-libc's <avr/io.h>, ATmega168/168PA/328P subset used by the
 * pretouch firmware. Register names and addresses are the datasheet's (data-space
 * addresses, i.e. I/O address + 0x20 for the low I/O registers); bit positions are
 * those of avr-libc's iom168.h / iomx8.h so the firmware's (1<<BIT) expressions mean
 * exactly what they mean on the chip.
 */
#ifndef PRETOUCH_HAL_HOST_AVR_IO_H
#define PRETOUCH_HAL_HOST_AVR_IO_H

#include "../hal_host.h"

#ifndef _BV
#define _BV(bit) (1 << (bit))
#endif

/* Port B */
#define PINB   HAL_REG8(0x23)
#define DDRB   HAL_REG8(0x24)
#define PORTB  HAL_REG8(0x25)
/* Port C */
#define PINC   HAL_REG8(0x26)
#define DDRC   HAL_REG8(0x27)
#define PORTC  HAL_REG8(0x28)
/* Port D */
#define PIND   HAL_REG8(0x29)
#define DDRD   HAL_REG8(0x2A)
#define PORTD  HAL_REG8(0x2B)
/* External interrupts */
#define EIFR   HAL_REG8(0x3C)
#define EIMSK  HAL_REG8(0x3D)
#define EICRA  HAL_REG8(0x69)
/* SPI */
#define SPCR   HAL_REG8(0x4C)
#define SPSR   HAL_REG8(0x4D)
#define SPDR   HAL_REG8(0x4E)
/* Status register */
#define SREG   HAL_REG8(0x5F)
/* ADC */
#define ADCL   HAL_REG8(0x78)
#define ADCH   HAL_REG8(0x79)
#define ADCSRA HAL_REG8(0x7A)
#define ADCSRB HAL_REG8(0x7B)
#define ADMUX  HAL_REG8(0x7C)
#define DIDR0  HAL_REG8(0x7E)

/* PORTB / DDRB / PINB bits */
#define PB0 0
#define PB1 1
#define PB2 2
#define PB3 3
#define PB4 4
#define PB5 5
#define PB6 6
#define PB7 7
#define DDB0 0
#define DDB1 1
#define DDB2 2
#define DDB3 3
#define DDB4 4
#define DDB5 5
#define DDB6 6
#define DDB7 7
/* PORTD / DDRD bits */
#define PD0 0
#define PD1 1
#define PD2 2
#define PD3 3
#define PD4 4
#define PD5 5
#define PD6 6
#define PD7 7
#define DDD0 0
#define DDD1 1
#define DDD2 2
#define DDD3 3
#define DDD4 4
#define DDD5 5
#define DDD6 6
#define DDD7 7
/* EIMSK, EIFR, EICRA */
#define INT0 0
#define INT1 1
#define INTF0 0
#define INTF1 1
#define ISC00 0
#define ISC01 1
#define ISC10 2
#define ISC11 3
/* SPCR */
#define SPR0 0
#define SPR1 1
#define CPHA 2
#define CPOL 3
#define MSTR 4
#define DORD 5
#define SPE  6
#define SPIE 7
/* SPSR */
#define SPI2X 0
#define WCOL  6
#define SPIF  7
/* SREG */
#define SREG_C 0
#define SREG_Z 1
#define SREG_I 7
/* ADCSRA */
#define ADPS0 0
#define ADPS1 1
#define ADPS2 2
#define ADIE  3
#define ADIF  4
#define ADATE 5
#define ADSC  6
#define ADEN  7
/* ADMUX */
#define MUX0  0
#define MUX1  1
#define MUX2  2
#define MUX3  3
#define ADLAR 5
#define REFS0 6
#define REFS1 7

/* Vector numbers of the ATmega168 table (datasheet table 11-1, minus reset). */
#define INT0_vect_num 1
#define ADC_vect_num 21

#endif
