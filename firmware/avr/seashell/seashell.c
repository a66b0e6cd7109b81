/*****
Firmware for the PR2 seashell effect pretouch sensor board
The onboard ADC is used to sample the amplified sound signal
Serve as SPI Slave to send sampled data to SPI Master (PicoBlaze)
microcontroller: Atmel AVR ATMega168(PA)/328(P)
@Liang-Ting Jiang 01-16-2014
*****/
/* pretouch transcription note: lines up to "SPCR = (1<<SPE);" are the thesis's
 * appendix A.3 verbatim. The printed listing stops there. Every line after it
 * carries the tag RECONSTRUCTED: the main loop, the INT0 handler that starts one
 * conversion and the ADC handler that hands ADCH to SPDR, written from the thesis's
 * description (section 3.3.3, Fig. 3.5) and the optical listing's pattern (A.7). */
#include <avr/io.h>
#include <avr/interrupt.h>

char SPI_SlaveReceive(void) {
    // Wait for reception complete (until SPIF is set)
    while(!(SPSR & (1<<SPIF)));
    return SPDR;          //return the value received from Master
}

int main (void) {
    /***** EXTERNAL INTERRUPT *****/
    DDRD &= ~(1<<DDD2);    //setup External interrupt 0 as Input (PD2)
    PORTD |= (1<<PD2);    //set PD2(INT0) to high (impedance)
    EIMSK |= (1<<INT0);   //enable INT0
    EICRA |= (1<<ISC01);  //trigger INT0 on falling edge
    /***** ADC *****/
    //using ADC0 -- No MUX values change required (default)
    //ADC prescaler=4 -- ADC clock rate = 4MHz @ 16MHz clock rate
    ADCSRA |= (1<<ADPS1);
    ADMUX  |= (1<<REFS0);  //set ADC reference to AVCC
    ADMUX  |= (1<<ADLAR);  //left adjust results to allow 8 bit reading
    ADCSRA |= (1<<ADEN);   //enable ADC
    ADCSRA |= (1<<ADIE);   //enable ADC Interrupt
    sei();                 //enable Global Interrupts
    /***** SPI *****/
    DDRB = (1<<DDB4);     //MISO output
    SPCR = (1<<SPE);      //enable SPI
    /***** MAIN LOOP *****/              /* RECONSTRUCTED (as A.7) */
    for (;;) {} //loop forever           /* RECONSTRUCTED (as A.7) */
}                                        /* RECONSTRUCTED */

ISR(INT0_vect) {                         /* RECONSTRUCTED */
    // This vector is triggered when PicoBlaze asserts this board's nChipSel:
    // start one conversion; the byte goes out in the SPI transfer that follows.
    ADCSRA |= (1 << ADSC); //single ADC conversion   /* RECONSTRUCTED (A.7 line) */
}                                        /* RECONSTRUCTED */

ISR(ADC_vect) {                          /* RECONSTRUCTED */
    SPDR = ADCH; //move the left-adjusted sampled value to SPI buffer  /* RECONSTRUCTED (A.7 line) */
}                                        /* RECONSTRUCTED */
