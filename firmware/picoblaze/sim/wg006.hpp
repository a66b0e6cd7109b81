// Models of the PR2 WG006 gripper FPGA peripherals as the PicoBlaze sees them
// (docs/reference.md section 5): SPI master with clock divisor and two chip selects, timers
// A (0.1 ms tick) and B (1 us tick) with compare, counter and overflow flag, and the
// 512-byte pressure buffer with timestamp latch, index pointer, ready and busy.
#pragma once

#include <cstdint>
#include <vector>

#include "picoblaze.hpp"
#include "slave_board.hpp"

namespace pretouch::picoblaze {

/// Assumptions the facts do not settle, as parameters (seconds).
struct Wg006Config {
  /// Time the buffer block stays busy after "ready" while it hands the 512 bytes to
  /// the EtherCAT chip. [assumption] one byte per PicoBlaze instruction time (80 ns).
  double buffer_transfer_s = 512 * 80e-9;
};

struct Timer {
  double tick_s;          ///< 0.1 ms (A) or 1 us (B)
  uint8_t compare = 0;
  uint8_t counter = 0;
  bool flag = false;
  uint64_t overflows = 0;
  uint64_t missed = 0;    ///< overflows while the flag was still set: a lost period
  uint64_t last_tick = 0; ///< index of the last tick processed (ticks free-run from t = 0)
  std::vector<double> flag_clear_times;  ///< when the program cleared the flag
  void advance(double t);
};

/// One buffer as the host receives it over EtherCAT.
struct HostBuffer {
  double t_ready;                  ///< s, when the program flagged it ready
  std::vector<uint8_t> bytes;      ///< 512 bytes
};

/// One byte clocked over SPI.
struct SpiByte {
  double t_begin, t_end;
  int cs;           ///< 1 or 2, 0 when no slave was selected
  uint8_t mosi, miso;
};

class Wg006 : public PortBus {
 public:
  explicit Wg006(Wg006Config cfg = {});
  /// Slaves on chip select 1 and 2 (either may be null: MISO then reads 0xFF).
  void attach(pretouch::firmware::SlaveBoard* cs1, pretouch::firmware::SlaveBoard* cs2);

  uint8_t input(uint8_t port, double t) override;
  void output(uint8_t port, uint8_t value, double t) override;
  void tick(double t) override;

  const Timer& timer_a() const { return ta_; }
  const Timer& timer_b() const { return tb_; }
  const std::vector<HostBuffer>& buffers() const { return host_; }
  const std::vector<SpiByte>& spi_bytes() const { return spi_; }
  uint64_t ready_while_busy() const { return ready_busy_; }
  uint64_t unknown_port_accesses() const { return unknown_; }
  uint8_t spi_divisor() const { return div_; }

 private:
  void finish_spi(double t);
  Wg006Config cfg_;
  pretouch::firmware::SlaveBoard* slave_[3] = {nullptr, nullptr, nullptr};
  // SPI
  uint8_t div_ = 0;
  int cs_ = 0;
  bool spi_busy_ = false;
  double spi_end_t_ = 0.0;
  uint8_t spi_out_ = 0, spi_in_ = 0xFF, spi_rx_ = 0xFF;
  // timers
  Timer ta_{100e-6, 0, 0, false, 0, 0, 0, {}};
  Timer tb_{1e-6, 0, 0, false, 0, 0, 0, {}};
  // pressure buffer
  std::vector<uint8_t> buf_ = std::vector<uint8_t>(512, 0);
  uint16_t index_ = 0;
  uint32_t ts_latched_ = 0;
  double busy_until_ = -1.0;
  uint64_t ready_busy_ = 0, unknown_ = 0;
  std::vector<HostBuffer> host_;
  std::vector<SpiByte> spi_;
};

}  // namespace pretouch::picoblaze
