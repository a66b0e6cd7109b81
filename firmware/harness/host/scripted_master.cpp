#include "scripted_master.hpp"

#include <stdexcept>
#include <string>

namespace pretouch::firmware {

std::vector<SpiTransaction> regular_schedule(int n, double period_s, double cs_to_sck_s,
                                             double sck_hz, double cs_hold_s,
                                             const std::vector<uint8_t>& mosi_cycle) {
  if (n < 0) throw std::invalid_argument("n: expected >= 0, got " + std::to_string(n));
  if (!(sck_hz > 0)) throw std::invalid_argument("sck_hz: expected > 0, got " + std::to_string(sck_hz));
  if (!(cs_to_sck_s >= 0)) throw std::invalid_argument("cs_to_sck_s: expected >= 0");
  if (!(cs_hold_s >= 0)) throw std::invalid_argument("cs_hold_s: expected >= 0");
  if (mosi_cycle.empty()) throw std::invalid_argument("mosi_cycle: expected at least one byte");
  const double busy = cs_to_sck_s + 8.0 / sck_hz + cs_hold_s;
  if (!(period_s > busy))
    throw std::invalid_argument("period_s: expected > " + std::to_string(busy) + " s (one transaction), got " +
                                std::to_string(period_s));
  std::vector<SpiTransaction> s;
  s.reserve(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    // 100 us after power-on: on the chip the C start-up and main()'s set-up take ~12 us.
    const double t0 = 100e-6 + k * period_s;
    const double b = t0 + cs_to_sck_s;
    const double e = b + 8.0 / sck_hz;
    s.push_back({t0, b, e, e + cs_hold_s, mosi_cycle[static_cast<size_t>(k) % mosi_cycle.size()]});
  }
  return s;
}

ScriptedSpiMaster::ScriptedSpiMaster(SlaveBoard& board, std::vector<SpiTransaction> schedule)
    : board_(board), sched_(std::move(schedule)) {
  board_.set_pump([this] { return step(); });
}

bool ScriptedSpiMaster::step() {
  if (next_ >= 4 * sched_.size()) return false;
  const size_t k = next_ / 4;
  const size_t edge = next_ % 4;
  ++next_;  // before calling the board: the board may call step() re-entrantly
  const SpiTransaction& x = sched_[k];
  switch (edge) {
    case 0: board_.set_chip_select(false, x.t_cs_fall); break;
    case 1: miso_.push_back(board_.spi_begin(x.t_begin)); break;
    case 2: board_.spi_end(x.mosi, x.t_end); break;
    default: board_.set_chip_select(true, x.t_cs_rise); break;
  }
  return true;
}

void ScriptedSpiMaster::run() {
  while (step()) {
  }
  if (!sched_.empty()) board_.advance_to(sched_.back().t_cs_rise + 1e-3);
}

}  // namespace pretouch::firmware
