/*****
Firmware for the PR2 optical sensor receiver board
The onboard ADC is used to sample the amplified photodiode signal
Serve as SPI Slave to send sampled data to SPI Master (PicoBlaze)
microcontroller: Atmel AVR ATMega168(PA)/328(P)
@Liang-Ting Jiang 01-16-2014
*****/
/* pretouch transcription note: the thesis's appendix A.7, verbatim (indentation
 * restored). Nothing is added or changed. */
#include <avr/io.h>
#include <avr/interrupt.h>
#include <util/delay.h>

volatile char ch;
volatile char idx;
int idx_to_ch[] = {2,1,4,3};

char SPI_SlaveReceive(void) {
    // Wait for reception complete (until SPIF is set)
    while(!(SPSR & (1<<SPIF)));
    return SPDR;          //return the value received from Master
}

int main (void) {
    /***** SWITCH SELECT OUTPUT PINS *****/
    DDRD |= (1<<DDD4) | (1<<DDD5) | (1<<DDD6) | (1<<DDD7);
    /***** EXTERNAL INTERRUPT *****/
    DDRD &= ~(1<<DDD2);    //setup External interrupt 0 as Input (PD2)
    PORTD |= (1<<PD2);    //set PD2(INT0) to high (impedance)
    EIMSK |= (1<<INT0);   //enable INT0
    EICRA |= (1<<ISC01);  //trigger INT0 on falling edge
    /***** ADC *****/
    //using ADC0 -- No MUX values change required (default)
    //ADC prescaler=128 -- ADC clock rate = 62.5KHz @ 8MHz clock rate
    ADCSRA |= (1<<ADPS2) | (1<<ADPS1) | (1<<ADPS0);
    ADMUX |= (1<<REFS0); //set ADC reference to AVCC
    ADMUX |= (1<<ADLAR); //left adjust results to allow 8 bit reading
    ADCSRA |= (1<<ADEN); //enable ADC
    ADCSRA |= (1<<ADIE); //enable ADC Interrupt
    sei(); //enable Global Interrupts
    /***** SPI *****/
    DDRB = (1<<DDB4); //MISO output
    SPCR = (1<<SPE); //enable SPI
    /***** INITIAL VALUES *****/
    ch = 1;
    idx = 2;
    /***** MAIN LOOP *****/
    for (;;) {} //loop forever
}

ISR(INT0_vect) {
    // This vector is triggered when PicoBlaze sends a ChipSel signal
    // Before ADC, we send a signal to select the desired channel
    // The desired channel (ch) order: 1-2-3-4 (PD7->PD6->PD5->PD4)
    // The idx value receive the from SPI master: 4-3-2-1
    // However, new idx values are received during SPI after ADC
    // Therefore, ch should lag behind the idx by 1
    // ch : 1 2 3 4 1 2 3 4 --> ch : 1 2 3 4 1 2 3 4
    // idx: 4 3 2 1 4 3 2 1 --> idx: 4 3 2 1 4 3 2 1
    ch = idx_to_ch[idx-1]; //the desired channel to sample
    PORTD |= _BV(8-ch); //send HIGH to select the switch channel
    _delay_us(1); //wait for switching
    ADCSRA |= (1 << ADSC); //single ADC conversion
    _delay_us(3); //wait a bit for ADC to finish
    PORTD &= ~_BV(8-ch); //de-select current channel
    idx = SPI_SlaveReceive(); //wait for SPI and get the new idx
}

ISR(ADC_vect) {
    SPDR = ADCH; //move the left-adjusted sampled value to SPI buffer
}
