// A sensor board as simavr runs it: the avr-gcc ELF executed instruction by
// instruction on simavr's ATmega core (cycle-exact at 16 MHz), with the harness
// driving nChipSel (PD2/INT0 and PB2/SS), feeding ADC0 and acting as SPI master.
//
// simavr 1.6's SPI model is byte-level and, in slave mode, never clears SPIF nor
// models the shift register, so this harness installs the datasheet's behaviour on
// SPDR/SPSR itself: a write loads the shift register (or collides, WCOL, during a
// byte), a read returns the last byte received, and reading SPSR with SPIF set then
// accessing SPDR clears SPIF and WCOL. Everything else is simavr's.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avr_board.hpp"
#include "slave_board.hpp"

namespace pretouch::firmware {

class SimavrBoard : public SlaveBoard {
 public:
  /// Throws std::invalid_argument naming `elf_path` or `mcu` when they do not load.
  SimavrBoard(const std::string& elf_path, const std::string& mcu, std::string name,
              std::function<double(double)> analog, double f_cpu_hz = 16e6);
  ~SimavrBoard() override;
  SimavrBoard(const SimavrBoard&) = delete;
  SimavrBoard& operator=(const SimavrBoard&) = delete;

  void set_chip_select(bool level, double t) override;
  uint8_t spi_begin(double t) override;
  void spi_end(uint8_t mosi, double t) override;
  void advance_to(double t) override;
  std::string board_name() const override { return name_; }

  double now() const;
  uint8_t reg(uint16_t addr) const;
  const std::vector<PinEvent>& portd_log() const { return portd_log_; }
  const AvrStats& stats() const { return stats_; }

  struct Impl;  // simavr callbacks need access

 private:
  std::unique_ptr<Impl> impl_;
  std::string name_;
  std::vector<PinEvent> portd_log_;
  AvrStats stats_;
};

}  // namespace pretouch::firmware
