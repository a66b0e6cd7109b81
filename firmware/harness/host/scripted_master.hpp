// A scripted SPI master for the harness tests: a fixed schedule of chip-select
// edges and byte transfers, identical for the host model and the simavr model, so
// their MISO streams can be compared byte for byte.
#pragma once

#include <cstdint>
#include <vector>

#include "slave_board.hpp"

namespace pretouch::firmware {

struct SpiTransaction {
  double t_cs_fall;  ///< s, nChipSel asserted (falling edge on INT0)
  double t_begin;    ///< s, first SCK edge
  double t_end;      ///< s, byte complete
  double t_cs_rise;  ///< s, nChipSel de-asserted
  uint8_t mosi;      ///< byte sent by the master
};

/// Regular schedule: transaction k falls at k*period_s; the byte starts
/// cs_to_sck_s later and lasts 8/sck_hz; the select rises cs_hold_s after the byte.
/// Throws std::invalid_argument naming the bad parameter.
std::vector<SpiTransaction> regular_schedule(int n, double period_s, double cs_to_sck_s,
                                             double sck_hz, double cs_hold_s,
                                             const std::vector<uint8_t>& mosi_cycle);

class ScriptedSpiMaster {
 public:
  ScriptedSpiMaster(SlaveBoard& board, std::vector<SpiTransaction> schedule);
  /// Executes the next edge of the schedule; false when the schedule is done.
  bool step();
  void run();
  const std::vector<uint8_t>& miso() const { return miso_; }

 private:
  SlaveBoard& board_;
  std::vector<SpiTransaction> sched_;
  size_t next_ = 0;  // index of the next edge: 4 per transaction
  std::vector<uint8_t> miso_;
};

}  // namespace pretouch::firmware
