#include "simavr_board.hpp"

#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_io.h>
#include <avr_adc.h>
#include <avr_ioport.h>
#include <sim_cycle_timers.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <sys/stat.h>

namespace pretouch::firmware {

namespace {
constexpr avr_io_addr_t kSPDR = 0x4E, kSPSR = 0x4D, kSPCR = 0x4C, kDDRB = 0x24, kADCSRA = 0x7A;
constexpr uint8_t bSPIF = 0x80, bWCOL = 0x40, bSPE = 0x40, bDDB4 = 0x10;
}  // namespace

struct SimavrBoard::Impl {
  SimavrBoard* owner = nullptr;
  avr_t* avr = nullptr;
  elf_firmware_t fw{};
  std::function<double(double)> analog;
  double f = 16e6;
  avr_irq_t* pd2 = nullptr;
  avr_irq_t* pb2 = nullptr;
  avr_irq_t* adc0 = nullptr;
  uint8_t rx = 0, shift = 0;
  bool fresh = false, transferring = false, armed = false, selected = false, cs = true;
  bool first_conversion = true;

  double t() const { return static_cast<double>(avr->cycle) / f; }

  static uint8_t spdr_read(avr_t*, avr_io_addr_t, void* p) {
    auto* s = static_cast<Impl*>(p);
    s->clear_if_armed();
    return s->rx;
  }
  static void spdr_write(avr_t*, avr_io_addr_t, uint8_t v, void* p) {
    auto* s = static_cast<Impl*>(p);
    s->clear_if_armed();
    if (s->transferring) {  // the chip ignores the write and flags the collision
      ++s->owner->stats_.spi_wcol;
      s->avr->data[kSPSR] |= bWCOL;
    } else {
      s->shift = v;
      s->fresh = true;
    }
  }
  static uint8_t spsr_read(avr_t* avr, avr_io_addr_t, void* p) {
    auto* s = static_cast<Impl*>(p);
    if (avr->data[kSPSR] & bSPIF) s->armed = true;
    return avr->data[kSPSR];
  }
  void clear_if_armed() {
    if (armed) {
      avr->data[kSPSR] &= static_cast<uint8_t>(~(bSPIF | bWCOL));
      armed = false;
    }
  }
  static void adc_trigger(avr_irq_t*, uint32_t, void* p) {
    // Conversion start: give simavr the voltage at the sample-and-hold instant.
    auto* s = static_cast<Impl*>(p);
    static const int kPrescale[8] = {2, 2, 4, 8, 16, 32, 64, 128};
    const double tadc = kPrescale[s->avr->data[kADCSRA] & 7] / s->f;
    const double sh = s->first_conversion ? 13.5 : 1.5;
    s->first_conversion = false;
    // simavr reads ADC0 when the conversion ends: set it at the S/H instant.
    const auto delay = static_cast<avr_cycle_count_t>(std::llround(sh * tadc * s->f));
    avr_cycle_timer_register(s->avr, delay, &Impl::sample_now, s);
    ++s->owner->stats_.adc_conversions;
  }
  static avr_cycle_count_t sample_now(avr_t*, avr_cycle_count_t, void* p) {
    auto* s = static_cast<Impl*>(p);
    const double v = s->analog(s->t());
    avr_raise_irq(s->adc0, static_cast<uint32_t>(std::lround(std::fmax(0.0, v) * 1000.0)));
    return 0;
  }
  static void portd_change(avr_irq_t*, uint32_t v, void* p) {
    auto* s = static_cast<Impl*>(p);
    s->owner->portd_log_.push_back({s->t(), static_cast<uint8_t>(v)});
  }
};

SimavrBoard::SimavrBoard(const std::string& elf_path, const std::string& mcu, std::string name,
                         std::function<double(double)> analog, double f_cpu_hz)
    : impl_(std::make_unique<Impl>()), name_(std::move(name)) {
  if (!analog) throw std::invalid_argument("analog: an input function is required");
  if (!(f_cpu_hz > 0)) throw std::invalid_argument("f_cpu_hz: must be > 0");
  struct stat st {};
  if (stat(elf_path.c_str(), &st) != 0)
    throw std::invalid_argument("elf_path: no such file '" + elf_path + "' (run the firmware.avr_build tests first)");
  Impl& s = *impl_;
  s.owner = this;
  s.analog = std::move(analog);
  s.f = f_cpu_hz;
  std::vector<char> path(elf_path.begin(), elf_path.end());
  path.push_back('\0');
  if (elf_read_firmware(path.data(), &s.fw) != 0)
    throw std::invalid_argument("elf_path: simavr cannot read '" + elf_path + "'");
  s.avr = avr_make_mcu_by_name(mcu.c_str());
  if (!s.avr) throw std::invalid_argument("mcu: simavr has no core named '" + mcu + "'");
  avr_init(s.avr);
  s.avr->log = 0;
  avr_load_firmware(s.avr, &s.fw);
  s.avr->frequency = static_cast<uint32_t>(f_cpu_hz);
  s.avr->vcc = s.avr->avcc = s.avr->aref = 5000;  // AVCC reference, 5 V
  // The datasheet's SPI slave data path (see the header).
  // simavr refuses (aborts) a second read handler on an address, so the SPI module's
  // SPDR handlers are replaced in its io table, the documented field of avr_t.
  s.avr->io[AVR_DATA_TO_IO(kSPDR)].r.c = &Impl::spdr_read;
  s.avr->io[AVR_DATA_TO_IO(kSPDR)].r.param = &s;
  s.avr->io[AVR_DATA_TO_IO(kSPDR)].w.c = &Impl::spdr_write;
  s.avr->io[AVR_DATA_TO_IO(kSPDR)].w.param = &s;
  avr_register_io_read(s.avr, kSPSR, &Impl::spsr_read, &s);
  s.pd2 = avr_io_getirq(s.avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2);
  s.pb2 = avr_io_getirq(s.avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 2);
  s.adc0 = avr_io_getirq(s.avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0);
  avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER), &Impl::adc_trigger, &s);
  avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_IOPORT_GETIRQ('D'), IOPORT_IRQ_PIN_ALL),
                          &Impl::portd_change, &s);
  avr_raise_irq(s.pd2, 1);  // nChipSel idles high
  avr_raise_irq(s.pb2, 1);
}

SimavrBoard::~SimavrBoard() {
  if (impl_ && impl_->avr) {
    avr_terminate(impl_->avr);
    free(impl_->avr);
  }
}

double SimavrBoard::now() const { return impl_->t(); }
uint8_t SimavrBoard::reg(uint16_t addr) const { return impl_->avr->data[addr]; }

void SimavrBoard::advance_to(double t) {
  Impl& s = *impl_;
  const auto target = static_cast<avr_cycle_count_t>(std::llround(t * s.f));
  while (s.avr->cycle < target) {
    const int st = avr_run(s.avr);
    if (st == cpu_Done || st == cpu_Crashed)
      throw std::runtime_error(name_ + ": simavr stopped (state " + std::to_string(st) + ")");
  }
}

void SimavrBoard::set_chip_select(bool level, double t) {
  advance_to(t);
  Impl& s = *impl_;
  if (s.cs && !level) ++stats_.int0_taken;  // edges delivered (taken by the core)
  s.cs = level;
  avr_raise_irq(s.pd2, level ? 1 : 0);
  avr_raise_irq(s.pb2, level ? 1 : 0);
}

uint8_t SimavrBoard::spi_begin(double t) {
  advance_to(t);
  Impl& s = *impl_;
  s.selected = (s.avr->data[kSPCR] & bSPE) && !s.cs;
  if (!s.selected) return 0xFF;
  s.transferring = true;
  ++stats_.spi_transfers;
  if (!s.fresh) ++stats_.spi_stale;
  s.fresh = false;
  return (s.avr->data[kDDRB] & bDDB4) ? s.shift : 0xFF;
}

void SimavrBoard::spi_end(uint8_t mosi, double t) {
  advance_to(t);
  Impl& s = *impl_;
  if (!s.selected || !s.transferring) return;
  s.transferring = false;
  s.rx = mosi;
  s.shift = mosi;
  s.avr->data[kSPSR] |= bSPIF;
}

}  // namespace pretouch::firmware
