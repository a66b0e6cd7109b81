// The SPI-slave side of a sensor board as a master (scripted test master or the
// PicoBlaze model) sees it. Implemented by the host model (AvrBoard, firmware
// compiled for the PC) and by the simavr model (SimavrBoard, the chip's ELF run
// instruction by instruction), so the same master drives both.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace pretouch::firmware {

class SlaveBoard {
 public:
  virtual ~SlaveBoard() = default;
  /// nChipSel level at time t (s); the board wires it to INT0 (PD2) and SS (PB2).
  virtual void set_chip_select(bool level, double t) = 0;
  /// A byte starts at t; returns the byte on MISO.
  virtual uint8_t spi_begin(double t) = 0;
  /// The byte ended at t; `mosi` is the byte the master sent.
  virtual void spi_end(uint8_t mosi, double t) = 0;
  /// Lets the board run up to time t.
  virtual void advance_to(double t) = 0;
  /// Called by boards whose firmware blocks inside a handler (host model only).
  virtual void set_pump(std::function<bool()> pump) { (void)pump; }
  virtual std::string board_name() const = 0;
};

}  // namespace pretouch::firmware
