/* Legacy bit names for the ATmega168PA on avr-libc >= 2.2.

   avr-libc 2.0 (Debian 12) defines both DDRB4 and the older DDB4 (and PORTD2 / PD2) in
   <avr/iom168pa.h>; avr-libc 2.2 (Debian 13) keeps only the DDRxn / PORTxn forms there,
   while its ATmega328P header still has both. The thesis's firmware uses DDD2, PD2 and DDB4,
   so the AVR build force-includes this header (avr-gcc -include) to keep the sources
   unchanged: each old name is defined from the new one only where it is missing. */
#ifndef PRETOUCH_AVR_LEGACY_BIT_NAMES_H
#define PRETOUCH_AVR_LEGACY_BIT_NAMES_H
#include <avr/io.h>

#if defined(DDRB0) && !defined(DDB0)
#define DDB0 DDRB0
#endif
#if defined(PORTB0) && !defined(PB0)
#define PB0 PORTB0
#endif
#if defined(DDRB1) && !defined(DDB1)
#define DDB1 DDRB1
#endif
#if defined(PORTB1) && !defined(PB1)
#define PB1 PORTB1
#endif
#if defined(DDRB2) && !defined(DDB2)
#define DDB2 DDRB2
#endif
#if defined(PORTB2) && !defined(PB2)
#define PB2 PORTB2
#endif
#if defined(DDRB3) && !defined(DDB3)
#define DDB3 DDRB3
#endif
#if defined(PORTB3) && !defined(PB3)
#define PB3 PORTB3
#endif
#if defined(DDRB4) && !defined(DDB4)
#define DDB4 DDRB4
#endif
#if defined(PORTB4) && !defined(PB4)
#define PB4 PORTB4
#endif
#if defined(DDRB5) && !defined(DDB5)
#define DDB5 DDRB5
#endif
#if defined(PORTB5) && !defined(PB5)
#define PB5 PORTB5
#endif
#if defined(DDRB6) && !defined(DDB6)
#define DDB6 DDRB6
#endif
#if defined(PORTB6) && !defined(PB6)
#define PB6 PORTB6
#endif
#if defined(DDRB7) && !defined(DDB7)
#define DDB7 DDRB7
#endif
#if defined(PORTB7) && !defined(PB7)
#define PB7 PORTB7
#endif
#if defined(DDRC0) && !defined(DDC0)
#define DDC0 DDRC0
#endif
#if defined(PORTC0) && !defined(PC0)
#define PC0 PORTC0
#endif
#if defined(DDRC1) && !defined(DDC1)
#define DDC1 DDRC1
#endif
#if defined(PORTC1) && !defined(PC1)
#define PC1 PORTC1
#endif
#if defined(DDRC2) && !defined(DDC2)
#define DDC2 DDRC2
#endif
#if defined(PORTC2) && !defined(PC2)
#define PC2 PORTC2
#endif
#if defined(DDRC3) && !defined(DDC3)
#define DDC3 DDRC3
#endif
#if defined(PORTC3) && !defined(PC3)
#define PC3 PORTC3
#endif
#if defined(DDRC4) && !defined(DDC4)
#define DDC4 DDRC4
#endif
#if defined(PORTC4) && !defined(PC4)
#define PC4 PORTC4
#endif
#if defined(DDRC5) && !defined(DDC5)
#define DDC5 DDRC5
#endif
#if defined(PORTC5) && !defined(PC5)
#define PC5 PORTC5
#endif
#if defined(DDRC6) && !defined(DDC6)
#define DDC6 DDRC6
#endif
#if defined(PORTC6) && !defined(PC6)
#define PC6 PORTC6
#endif
#if defined(DDRC7) && !defined(DDC7)
#define DDC7 DDRC7
#endif
#if defined(PORTC7) && !defined(PC7)
#define PC7 PORTC7
#endif
#if defined(DDRD0) && !defined(DDD0)
#define DDD0 DDRD0
#endif
#if defined(PORTD0) && !defined(PD0)
#define PD0 PORTD0
#endif
#if defined(DDRD1) && !defined(DDD1)
#define DDD1 DDRD1
#endif
#if defined(PORTD1) && !defined(PD1)
#define PD1 PORTD1
#endif
#if defined(DDRD2) && !defined(DDD2)
#define DDD2 DDRD2
#endif
#if defined(PORTD2) && !defined(PD2)
#define PD2 PORTD2
#endif
#if defined(DDRD3) && !defined(DDD3)
#define DDD3 DDRD3
#endif
#if defined(PORTD3) && !defined(PD3)
#define PD3 PORTD3
#endif
#if defined(DDRD4) && !defined(DDD4)
#define DDD4 DDRD4
#endif
#if defined(PORTD4) && !defined(PD4)
#define PD4 PORTD4
#endif
#if defined(DDRD5) && !defined(DDD5)
#define DDD5 DDRD5
#endif
#if defined(PORTD5) && !defined(PD5)
#define PD5 PORTD5
#endif
#if defined(DDRD6) && !defined(DDD6)
#define DDD6 DDRD6
#endif
#if defined(PORTD6) && !defined(PD6)
#define PD6 PORTD6
#endif
#if defined(DDRD7) && !defined(DDD7)
#define DDD7 DDRD7
#endif
#if defined(PORTD7) && !defined(PD7)
#define PD7 PORTD7
#endif
#endif /* PRETOUCH_AVR_LEGACY_BIT_NAMES_H */
