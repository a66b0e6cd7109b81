// Host model of one ATmega168PA sensor board running firmware compiled for the PC
// against the register shim in firmware/hal/host.
//
// The model is event-driven: the firmware's main() runs once to configure the
// registers and ends in its idle loop (both thesis listings end in for(;;){}); from
// then on the board reacts to pin edges and SPI transfers that a master (a scripted
// test master or the PicoBlaze simulator) delivers with time stamps, and to its own
// ADC completions. Interrupt handlers are called the way the chip takes them: only
// with SREG.I set, never nested (the hardware clears I on entry), INT0 before ADC.
//
// Time: seconds, double. Inside a handler the board's clock runs ahead of the
// master's: _delay_us() and each register access advance it, so register writes
// carry the time at which the chip would make them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "slave_board.hpp"

namespace pretouch::firmware {

/// Entry points of one firmware build (see firmware/CMakeLists.txt: main and the
/// handlers are renamed per firmware so both boards link into one program).
struct FirmwareEntry {
  std::string name;            ///< "seashell" or "optical"
  int (*main)(void) = nullptr;  ///< firmware main(); never returns
  void (*int0)(void) = nullptr; ///< ISR(INT0_vect)
  void (*adc)(void) = nullptr;  ///< ISR(ADC_vect)
};

FirmwareEntry seashell_firmware();
FirmwareEntry optical_firmware();
/// Looks a firmware up by name; throws std::invalid_argument naming `name`.
FirmwareEntry firmware_by_name(const std::string& name);

/// Timing assumptions of the host model (the simavr run is cycle-exact instead).
struct AvrTiming {
  double f_cpu_hz = 16e6;         ///< docs/reference.md section 5: ATmega168PA at 16 MHz
  double isr_entry_cycles = 20;   ///< 4 response + 3 jmp + ~13 prologue (avr-gcc -Os)
  double isr_exit_cycles = 16;    ///< epilogue pops + reti
  double access_cycles = 2;       ///< one lds/sts per register access
  double vref_volts = 5.0;        ///< AVCC
};

/// One pin change of PORTD, recorded for the select-pin tests and the report.
struct PinEvent {
  double t;
  uint8_t portd;
};

/// Statistics the report reads.
struct AvrStats {
  uint64_t int0_taken = 0;
  uint64_t int0_lost = 0;       ///< falling edge while INTF0 was already pending
  uint64_t adc_conversions = 0;
  uint64_t adc_started_busy = 0; ///< ADSC written while a conversion ran (ignored by the chip)
  uint64_t spi_transfers = 0;
  uint64_t spi_wcol = 0;         ///< SPDR written while a byte was being shifted: write lost
  uint64_t spi_stale = 0;        ///< transfers that shifted out no byte written since the last one
  double max_isr_s = 0.0;        ///< longest handler, seconds
};

class AvrBoard : public SlaveBoard {
 public:
  /// `analog` gives the ADC0 pin voltage (V) at time t (s); it is read at the
  /// sample-and-hold instant, 1.5 ADC clocks after the conversion starts (13.5 for
  /// the first conversion after ADEN), as in the datasheet's figure 23-5.
  AvrBoard(FirmwareEntry fw, std::function<double(double)> analog, AvrTiming timing = {});
  ~AvrBoard() override;
  AvrBoard(const AvrBoard&) = delete;
  AvrBoard& operator=(const AvrBoard&) = delete;

  /// The master's "advance the world one step" callback, called while the firmware
  /// busy-waits on SPIF. Must return false when it cannot make progress (then the
  /// board throws: the firmware would hang on the chip too).
  void set_pump(std::function<bool()> pump) override { pump_ = std::move(pump); }

  /// Runs main() from reset at time t until it sits in its idle loop.
  void power_on(double t = 0.0);

  /// The chip-select line (nChipSel): drives PD2/INT0 and PB2/SS together (the
  /// wiring this model assumes, see firmware/README.md).
  void set_chip_select(bool level, double t) override;
  /// Master starts a byte at t; returns the byte the slave shifts out on MISO.
  uint8_t spi_begin(double t) override;
  /// Master finished the byte at t; `mosi` is what it sent.
  void spi_end(uint8_t mosi, double t) override;
  /// Processes the board's own events (ADC completion, pending interrupts) up to t.
  void advance_to(double t) override;

  double now() const { return now_; }
  uint8_t reg(uint16_t addr) const { return regs_[addr]; }
  const std::vector<PinEvent>& portd_log() const { return portd_log_; }
  const AvrStats& stats() const { return stats_; }
  std::string board_name() const override { return fw_.name; }
  bool in_isr() const { return in_isr_; }

  // Called through the C shim (hal_host.h) for the board that is currently running.
  volatile uint8_t* access(uint16_t addr);
  void delay_us(double us);
  void set_interrupts(bool on);

 private:
  struct PendingWrite {
    double t;
    uint8_t v;
  };
  void bind();
  void sync();
  void on_write(uint16_t addr, uint8_t old_v, uint8_t new_v);
  void process_events(double t);
  void dispatch(double t);
  void run_isr(void (*handler)(void), double t);
  void start_conversion(double t);
  void complete_conversion();
  void apply_spdr_writes_until(double t, bool during_transfer);

  FirmwareEntry fw_;
  std::function<double(double)> analog_;
  AvrTiming tm_;
  std::function<bool()> pump_;
  uint8_t regs_[256] = {};
  uint8_t shadow_[256] = {};
  double now_ = 0.0;
  bool in_isr_ = false;
  bool spif_armed_ = false;   // SPSR read with SPIF set: the next SPDR access clears SPIF
  // ADC
  bool converting_ = false;
  bool first_conversion_ = true;
  double adc_done_t_ = 0.0;
  double adc_sh_t_ = 0.0;
  uint16_t adc_result_ = 0;
  double adc_enable_t_ = 0.0;
  // SPI slave
  uint8_t shift_ = 0;         // the shift register: what goes out on MISO next
  bool shift_fresh_ = false;  // written by the firmware since the last transfer
  bool transferring_ = false;
  double xfer_begin_t_ = 0.0;
  std::vector<PendingWrite> spdr_writes_;
  bool cs_level_ = true;
  bool selected_ = false;
  double spif_t_ = 0.0;
  double int0_pending_t_ = 0.0;
  std::vector<PinEvent> portd_log_;
  AvrStats stats_;
  AvrBoard* prev_bound_ = nullptr;
};

}  // namespace pretouch::firmware
