#include "wg006.hpp"

#include <cmath>
#include <stdexcept>

namespace pretouch::picoblaze {

void Timer::advance(double t) {
  // Ticks free-run from t = 0 (the FPGA's prescaler is not reset by the program).
  const auto n = static_cast<uint64_t>(std::floor(t / tick_s + 1e-9));
  while (last_tick < n) {
    ++last_tick;
    ++counter;
    if (compare != 0 && counter >= compare) {
      counter = 0;
      ++overflows;
      if (flag) ++missed;
      flag = true;
    }
  }
}

Wg006::Wg006(Wg006Config cfg) : cfg_(cfg) {
  if (!(cfg_.buffer_transfer_s >= 0))
    throw std::invalid_argument("buffer_transfer_s: expected >= 0 s");
}

void Wg006::attach(pretouch::firmware::SlaveBoard* cs1, pretouch::firmware::SlaveBoard* cs2) {
  slave_[1] = cs1;
  slave_[2] = cs2;
}

void Wg006::tick(double t) {
  if (spi_busy_ && t >= spi_end_t_) finish_spi(spi_end_t_);
}

void Wg006::finish_spi(double t) {
  spi_busy_ = false;
  if (cs_ && slave_[cs_]) slave_[cs_]->spi_end(spi_out_, t);
  spi_rx_ = spi_in_;
  spi_.back().t_end = t;
}

uint8_t Wg006::input(uint8_t port, double t) {
  tick(t);
  switch (port) {
    case 0x00: return spi_busy_ ? 0x01 : 0x00;
    case 0x01: return spi_rx_;
    case 0x02: return div_;
    case 0x04: return ta_.compare;
    case 0x05: ta_.advance(t); return ta_.counter;
    case 0x06: ta_.advance(t); return ta_.flag ? 1 : 0;
    case 0x08: return tb_.compare;
    case 0x09: tb_.advance(t); return tb_.counter;
    case 0x0A: tb_.advance(t); return tb_.flag ? 1 : 0;
    case 0x70: return static_cast<uint8_t>((t < busy_until_ ? 0x04 : 0x00) | 0x08);  // enable always set
    case 0x72: return static_cast<uint8_t>(index_ & 0xFF);
    case 0x73: return static_cast<uint8_t>(index_ >> 8);
    case 0x74: case 0x75: case 0x76: case 0x77:
      return static_cast<uint8_t>(ts_latched_ >> (8 * (port - 0x74)));
    default: ++unknown_; return 0;
  }
}

void Wg006::output(uint8_t port, uint8_t v, double t) {
  tick(t);
  switch (port) {
    case 0x00: {
      int cs = cs_;
      if (v & 0x20) cs = 0;
      if (v & 0x08) cs = 1;
      if (v & 0x10) cs = 2;
      if (cs != cs_) {
        if (cs_ && slave_[cs_]) slave_[cs_]->set_chip_select(true, t);
        const int old = cs_;
        cs_ = cs;
        (void)old;
        if (cs_ && slave_[cs_]) slave_[cs_]->set_chip_select(false, t);
      }
      break;  // bits 02/04 (idle MOSI level) have no effect on a byte-level model
    }
    case 0x01: {
      if (spi_busy_) finish_spi(spi_end_t_);  // the FPGA would garble it; count it as back-to-back
      spi_out_ = v;
      spi_busy_ = true;
      // SPI clock = 12.5 MHz / (divisor + 1): a byte is 8 * (divisor + 1) / 12.5 MHz.
      spi_end_t_ = t + 8.0 * (div_ + 1) / 12.5e6;
      spi_.push_back({t, spi_end_t_, cs_, v, 0xFF});
      spi_in_ = (cs_ && slave_[cs_]) ? slave_[cs_]->spi_begin(t) : 0xFF;
      spi_.back().miso = spi_in_;
      break;
    }
    case 0x02: div_ = v; break;
    case 0x04: ta_.advance(t); ta_.compare = v; break;
    case 0x05: ta_.advance(t); ta_.counter = v; break;
    case 0x06: ta_.advance(t); if (v & 1) { ta_.flag = false; ta_.flag_clear_times.push_back(t); } break;
    case 0x08: tb_.advance(t); tb_.compare = v; break;
    case 0x09: tb_.advance(t); tb_.counter = v; break;
    case 0x0A: tb_.advance(t); if (v & 1) { tb_.flag = false; tb_.flag_clear_times.push_back(t); } break;
    case 0x70:
      if (v & 0x01) ts_latched_ = static_cast<uint32_t>(static_cast<uint64_t>(std::floor(t * 1e6 + 1e-9)));
      if (v & 0x02) {
        if (t < busy_until_) ++ready_busy_;
        host_.push_back({t, buf_});  // rotate: the host gets this buffer
        busy_until_ = t + cfg_.buffer_transfer_s;
      }
      break;
    case 0x71: buf_[index_] = v; index_ = static_cast<uint16_t>((index_ + 1) & 0x1FF); break;
    case 0x72: index_ = static_cast<uint16_t>((index_ & 0x100) | v); break;
    case 0x73: index_ = static_cast<uint16_t>((index_ & 0xFF) | ((v & 1) << 8)); break;
    default: ++unknown_; break;
  }
}

}  // namespace pretouch::picoblaze
