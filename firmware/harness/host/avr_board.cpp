#include "avr_board.hpp"

#include <signal.h>
#include <setjmp.h>
#include <sys/time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

// Entry points of the two firmware builds: firmware/CMakeLists.txt compiles each
// thesis source with -Dmain=<name>_main and HAL_FW_PREFIX=<name>.
extern "C" {
int seashell_main(void);
void seashell_INT0_vect(void);
void seashell_ADC_vect(void);
int optical_main(void);
void optical_INT0_vect(void);
void optical_ADC_vect(void);
}

namespace pretouch::firmware {

namespace {
// Data-space addresses and bits (the same numbers as hal/host/avr/io.h, which the
// C++ side does not include so that its macros cannot leak into the model).
constexpr uint16_t kPINB = 0x23, kDDRB = 0x24, kPIND = 0x29, kPORTD = 0x2B;
constexpr uint16_t kEIFR = 0x3C, kEIMSK = 0x3D, kSPCR = 0x4C, kSPSR = 0x4D, kSPDR = 0x4E;
constexpr uint16_t kSREG = 0x5F, kEICRA = 0x69, kADCL = 0x78, kADCH = 0x79, kADCSRA = 0x7A;
constexpr uint16_t kADMUX = 0x7C;
constexpr uint8_t bI = 1 << 7, bINTF0 = 1 << 0, bINT0 = 1 << 0;
constexpr uint8_t bSPE = 1 << 6, bSPIF = 1 << 7, bWCOL = 1 << 6, bDDB4 = 1 << 4;
constexpr uint8_t bADEN = 1 << 7, bADSC = 1 << 6, bADIF = 1 << 4, bADIE = 1 << 3;
constexpr uint8_t bADLAR = 1 << 5;

AvrBoard* g_current = nullptr;

// Escape from main()'s idle loop: a CPU-time timer fires while main() spins in
// for(;;){} and jumps back into power_on(). If it fires inside the model (possible
// only if set-up took longer than the timer), it re-arms instead of jumping, so it
// never unwinds through the model's own code.
sigjmp_buf g_escape;
volatile sig_atomic_t g_in_model = 0;
volatile sig_atomic_t g_escape_armed = 0;
void arm_timer(long usec) {
  itimerval it{};
  it.it_value.tv_usec = usec;
  setitimer(ITIMER_VIRTUAL, &it, nullptr);
}
void on_vtalrm(int) {
  if (!g_escape_armed) return;
  if (g_in_model) {
    arm_timer(1000);
    return;
  }
  siglongjmp(g_escape, 1);
}

struct ModelScope {  // marks "inside the model" for the escape handler
  ModelScope() { ++g_in_model; }
  ~ModelScope() { --g_in_model; }
};
}  // namespace

FirmwareEntry seashell_firmware() {
  return {"seashell", &seashell_main, &seashell_INT0_vect, &seashell_ADC_vect};
}
FirmwareEntry optical_firmware() {
  return {"optical", &optical_main, &optical_INT0_vect, &optical_ADC_vect};
}
FirmwareEntry firmware_by_name(const std::string& name) {
  if (name == "seashell") return seashell_firmware();
  if (name == "optical") return optical_firmware();
  throw std::invalid_argument("firmware name: expected 'seashell' or 'optical', got '" + name + "'");
}

AvrBoard::AvrBoard(FirmwareEntry fw, std::function<double(double)> analog, AvrTiming timing)
    : fw_(std::move(fw)), analog_(std::move(analog)), tm_(timing) {
  if (!fw_.main || !fw_.int0 || !fw_.adc)
    throw std::invalid_argument("fw: firmware entry points must all be set");
  if (!analog_) throw std::invalid_argument("analog: an input function is required");
  if (!(tm_.f_cpu_hz > 0)) throw std::invalid_argument("timing.f_cpu_hz: must be > 0");
  // Reset values: SPI idle, PIND2 and PINB2 high (nChipSel de-asserted, pull-up).
  regs_[kPIND] = 0x04;
  regs_[kPINB] = 0x04;
  std::copy(std::begin(regs_), std::end(regs_), std::begin(shadow_));
}

AvrBoard::~AvrBoard() {
  if (g_current == this) g_current = nullptr;
}

namespace {
struct Bind {  // binds a board for the duration of firmware code, restores on exit
  AvrBoard* prev;
  explicit Bind(AvrBoard* b) : prev(g_current) { g_current = b; }
  ~Bind() { g_current = prev; }
};
}  // namespace

void AvrBoard::power_on(double t) {
  now_ = t;
  struct sigaction sa{}, old{};
  sa.sa_handler = on_vtalrm;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGVTALRM, &sa, &old);
  Bind bind(this);
  if (sigsetjmp(g_escape, 1) == 0) {
    g_escape_armed = 1;
    arm_timer(3000);  // 3 ms of CPU: set-up takes microseconds
    fw_.main();
    g_escape_armed = 0;
    throw std::logic_error("firmware main() returned; the model expects an idle loop");
  }
  g_escape_armed = 0;
  arm_timer(0);
  sigaction(SIGVTALRM, &old, nullptr);
  ModelScope ms;
  sync();
}

void AvrBoard::sync() {
  for (int a = 0; a < 256; ++a) {
    if (regs_[a] != shadow_[a]) {
      const uint8_t old_v = shadow_[a];
      const uint8_t new_v = regs_[a];
      shadow_[a] = new_v;
      on_write(static_cast<uint16_t>(a), old_v, new_v);
      shadow_[a] = regs_[a];
    }
  }
}

void AvrBoard::on_write(uint16_t addr, uint8_t old_v, uint8_t new_v) {
  switch (addr) {
    case kPORTD:
      portd_log_.push_back({now_, new_v});
      break;
    case kSPDR:
      // A write loads the shift register (resolved against transfers by time);
      // a read of SPDR keeps returning the last byte received.
      spdr_writes_.push_back({now_, new_v});
      regs_[kSPDR] = old_v;
      break;
    case kSPSR:
      // SPIF and WCOL are read-only; SPI2X is the only writable bit.
      regs_[kSPSR] = static_cast<uint8_t>((old_v & 0xFE) | (new_v & 0x01));
      break;
    case kEIFR:
      // Writing 1 clears a flag, writing 0 leaves it.
      regs_[kEIFR] = static_cast<uint8_t>(old_v & ~new_v);
      break;
    case kADCSRA: {
      uint8_t v = new_v;
      // ADIF: write-one-to-clear, cannot be set by software.
      v = static_cast<uint8_t>((v & ~bADIF) | ((new_v & bADIF) ? 0 : (old_v & bADIF)));
      if ((new_v & bADEN) && !(old_v & bADEN)) {
        adc_enable_t_ = now_;
        first_conversion_ = true;
      }
      const bool start = (new_v & bADSC) && !(old_v & bADSC);
      if (converting_) {
        v |= bADSC;  // stays one until the conversion completes
        if (start) ++stats_.adc_started_busy;
      }
      regs_[kADCSRA] = v;
      if (start && !converting_) {
        if (v & bADEN) {
          start_conversion(now_);
        } else {
          regs_[kADCSRA] = static_cast<uint8_t>(v & ~bADSC);
        }
      }
      break;
    }
    default:
      break;
  }
}

void AvrBoard::start_conversion(double t) {
  static const int kPrescale[8] = {2, 2, 4, 8, 16, 32, 64, 128};
  const double tadc = kPrescale[regs_[kADCSRA] & 7] / tm_.f_cpu_hz;
  // The prescaler runs from ADEN; a single conversion starts on the next ADC clock edge.
  const double k = std::ceil((t - adc_enable_t_) / tadc - 1e-9);
  const double t0 = adc_enable_t_ + std::max(0.0, k) * tadc;
  const double sh = first_conversion_ ? 13.5 : 1.5;
  const double len = first_conversion_ ? 25.0 : 13.0;
  // The input is evaluated when the conversion completes (the S/H instant is then
  // in the past, so an input that depends on the board's own pins sees them).
  adc_sh_t_ = t0 + sh * tadc;
  adc_done_t_ = t0 + len * tadc;
  converting_ = true;
  first_conversion_ = false;
}

void AvrBoard::complete_conversion() {
  converting_ = false;
  const double v = analog_(adc_sh_t_);
  long code = static_cast<long>(std::floor(v / tm_.vref_volts * 1024.0));
  code = std::clamp(code, 0L, 1023L);
  adc_result_ = static_cast<uint16_t>(code);
  const bool adlar = regs_[kADMUX] & bADLAR;
  const uint8_t hi = adlar ? static_cast<uint8_t>(adc_result_ >> 2) : static_cast<uint8_t>(adc_result_ >> 8);
  const uint8_t lo = adlar ? static_cast<uint8_t>((adc_result_ & 3) << 6) : static_cast<uint8_t>(adc_result_ & 0xFF);
  regs_[kADCH] = shadow_[kADCH] = hi;
  regs_[kADCL] = shadow_[kADCL] = lo;
  regs_[kADCSRA] = shadow_[kADCSRA] = static_cast<uint8_t>((regs_[kADCSRA] & ~bADSC) | bADIF);
  ++stats_.adc_conversions;
}

void AvrBoard::process_events(double t) {
  if (converting_ && adc_done_t_ <= t) complete_conversion();
}

void AvrBoard::run_isr(void (*handler)(void), double t) {
  now_ = std::max(now_, t) + tm_.isr_entry_cycles / tm_.f_cpu_hz;
  const double start = now_;
  in_isr_ = true;
  regs_[kSREG] = shadow_[kSREG] = static_cast<uint8_t>(regs_[kSREG] & ~bI);
  {
    Bind bind(this);
    --g_in_model;  // firmware code runs outside the model scope
    try {
      handler();
    } catch (...) {
      ++g_in_model;
      in_isr_ = false;
      throw;
    }
    ++g_in_model;
    sync();
  }
  now_ += tm_.isr_exit_cycles / tm_.f_cpu_hz;
  regs_[kSREG] = shadow_[kSREG] = static_cast<uint8_t>(regs_[kSREG] | bI);
  in_isr_ = false;
  stats_.max_isr_s = std::max(stats_.max_isr_s, now_ - start);
}

void AvrBoard::advance_to(double t) {
  ModelScope ms;
  sync();
  if (in_isr_) {  // handlers are never nested: only let time-driven flags happen
    process_events(std::max(t, now_));
    return;
  }
  for (;;) {
    const double limit = std::max(t, now_);
    process_events(limit);
    if (!(regs_[kSREG] & bI)) return;
    if ((regs_[kEIFR] & bINTF0) && (regs_[kEIMSK] & bINT0)) {
      regs_[kEIFR] = shadow_[kEIFR] = static_cast<uint8_t>(regs_[kEIFR] & ~bINTF0);
      ++stats_.int0_taken;
      run_isr(fw_.int0, int0_pending_t_);
      continue;
    }
    if ((regs_[kADCSRA] & bADIF) && (regs_[kADCSRA] & bADIE)) {
      regs_[kADCSRA] = shadow_[kADCSRA] = static_cast<uint8_t>(regs_[kADCSRA] & ~bADIF);
      run_isr(fw_.adc, adc_done_t_);
      continue;
    }
    return;
  }
}

void AvrBoard::set_chip_select(bool level, double t) {
  advance_to(t);
  ModelScope ms;
  if (cs_level_ && !level) {
    const uint8_t isc = regs_[kEICRA] & 3;
    if (isc == 2 || isc == 1 || isc == 0) {  // falling, any change, low level
      if (regs_[kEIFR] & bINTF0) ++stats_.int0_lost;
      regs_[kEIFR] = shadow_[kEIFR] = static_cast<uint8_t>(regs_[kEIFR] | bINTF0);
      int0_pending_t_ = t;
    }
  } else if (!cs_level_ && level) {
    const uint8_t isc = regs_[kEICRA] & 3;
    if (isc == 3 || isc == 1) {
      if (regs_[kEIFR] & bINTF0) ++stats_.int0_lost;
      regs_[kEIFR] = shadow_[kEIFR] = static_cast<uint8_t>(regs_[kEIFR] | bINTF0);
      int0_pending_t_ = t;
    }
  }
  cs_level_ = level;
  const uint8_t pin = level ? 0x04 : 0x00;
  regs_[kPIND] = shadow_[kPIND] = static_cast<uint8_t>((regs_[kPIND] & ~0x04) | pin);
  regs_[kPINB] = shadow_[kPINB] = static_cast<uint8_t>((regs_[kPINB] & ~0x04) | pin);
  advance_to(t);
}

void AvrBoard::apply_spdr_writes_until(double t, bool during_transfer) {
  auto it = spdr_writes_.begin();
  for (; it != spdr_writes_.end() && it->t < t; ++it) {
    if (during_transfer) {
      ++stats_.spi_wcol;
      regs_[kSPSR] = shadow_[kSPSR] = static_cast<uint8_t>(regs_[kSPSR] | bWCOL);
    } else {
      shift_ = it->v;
      shift_fresh_ = true;
    }
  }
  spdr_writes_.erase(spdr_writes_.begin(), it);
}

uint8_t AvrBoard::spi_begin(double t) {
  advance_to(t);
  ModelScope ms;
  selected_ = (regs_[kSPCR] & bSPE) && !cs_level_;
  if (!selected_) return 0xFF;  // MISO tri-stated: the bus idles high
  apply_spdr_writes_until(t + 1e-12, false);
  transferring_ = true;
  ++stats_.spi_transfers;
  if (!shift_fresh_) ++stats_.spi_stale;
  shift_fresh_ = false;
  return (regs_[kDDRB] & bDDB4) ? shift_ : 0xFF;
}

void AvrBoard::spi_end(uint8_t mosi, double t) {
  advance_to(t);
  ModelScope ms;
  if (!selected_ || !transferring_) return;
  apply_spdr_writes_until(t, true);
  transferring_ = false;
  shift_ = mosi;
  regs_[kSPDR] = shadow_[kSPDR] = mosi;
  regs_[kSPSR] = shadow_[kSPSR] = static_cast<uint8_t>(regs_[kSPSR] | bSPIF);
  spif_t_ = t;
  advance_to(t);
}

volatile uint8_t* AvrBoard::access(uint16_t addr) {
  ModelScope ms;
  if (addr > 0xFF) {
    std::fprintf(stderr, "hal: register address 0x%X outside the I/O space\n", addr);
    std::abort();
  }
  sync();
  now_ += tm_.access_cycles / tm_.f_cpu_hz;
  process_events(now_);
  if (addr == kSPSR) {
    while (!(regs_[kSPSR] & bSPIF)) {
      if (!pump_ || !pump_())
        throw std::runtime_error(fw_.name + ": firmware busy-waits on SPIF but the SPI master has stopped");
      now_ = std::max(now_, spif_t_);
      process_events(now_);
    }
    now_ = std::max(now_, spif_t_);
    spif_armed_ = true;
  } else if (addr == kSPDR && spif_armed_) {
    // Reading SPSR with SPIF set, then accessing SPDR, clears SPIF and WCOL.
    regs_[kSPSR] = shadow_[kSPSR] = static_cast<uint8_t>(regs_[kSPSR] & ~(bSPIF | bWCOL));
    spif_armed_ = false;
  }
  return &regs_[addr];
}

void AvrBoard::delay_us(double us) {
  ModelScope ms;
  sync();
  now_ += us * 1e-6;
  process_events(now_);
}

void AvrBoard::set_interrupts(bool on) {
  ModelScope ms;
  sync();
  regs_[kSREG] = shadow_[kSREG] = static_cast<uint8_t>(on ? (regs_[kSREG] | bI) : (regs_[kSREG] & ~bI));
}

}  // namespace pretouch::firmware

// ---- the C shim's entry points -------------------------------------------------
using pretouch::firmware::AvrBoard;
using pretouch::firmware::g_current;

extern "C" volatile uint8_t* hal_reg_access(uint16_t addr) {
  if (!g_current) {
    std::fprintf(stderr, "hal: register access with no board bound (firmware run outside a harness)\n");
    std::abort();
  }
  return g_current->access(addr);
}
extern "C" void hal_delay_us(double us) {
  if (g_current) g_current->delay_us(us);
}
extern "C" void hal_sei(void) {
  if (g_current) g_current->set_interrupts(true);
}
extern "C" void hal_cli(void) {
  if (g_current) g_current->set_interrupts(false);
}
