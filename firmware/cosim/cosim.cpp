// Co-simulation of the signal path of the thesis's Fig. 3.5: analog input -> AVR ADC
// -> SPI -> PicoBlaze (WG006) -> 512-byte EtherCAT buffers, for the seashell board
// pair (A.3 + A.4) or the optical board (A.7 + A.8). Prints the timing report and
// writes the buffers and the per-channel samples.
//
//   pretouch_fw_cosim --board seashell|optical [--seconds 1] [--avr host|simavr]
//                     [--variant listing|corrected] [--seed 1] [--out DIR]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "avr_board.hpp"
#include "picoblaze.hpp"
#include "wg006.hpp"
#ifdef PRETOUCH_HAVE_SIMAVR
#include "simavr_board.hpp"
#endif

using namespace pretouch;
using firmware::SlaveBoard;

namespace {

struct Options {
  std::string board = "seashell";
  double seconds = 1.0;
  std::string avr = "host";
  std::string variant = "listing";
  unsigned seed = 1;
  std::string out;
  double optical_tau_s = 20e-6;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "pretouch_fw_cosim: %s\n", msg.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto val = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + ": missing value");
      return argv[++i];
    };
    if (a == "--board") o.board = val();
    else if (a == "--seconds") o.seconds = std::atof(val().c_str());
    else if (a == "--avr") o.avr = val();
    else if (a == "--variant") o.variant = val();
    else if (a == "--seed") o.seed = static_cast<unsigned>(std::strtoul(val().c_str(), nullptr, 10));
    else if (a == "--out") o.out = val();
    else if (a == "--optical-tau") o.optical_tau_s = std::atof(val().c_str());
    else usage_error("unknown option '" + a + "'");
  }
  if (o.board != "seashell" && o.board != "optical") usage_error("--board: expected seashell or optical, got '" + o.board + "'");
  if (!(o.seconds > 0 && o.seconds <= 100)) usage_error("--seconds: expected 0 < seconds <= 100");
  if (o.avr != "host" && o.avr != "simavr") usage_error("--avr: expected host or simavr, got '" + o.avr + "'");
  if (o.variant != "listing" && o.variant != "corrected") usage_error("--variant: expected listing or corrected");
  if (o.variant == "corrected" && o.board != "seashell") usage_error("--variant corrected: only the seashell has one");
  if (!(o.optical_tau_s > 0)) usage_error("--optical-tau: expected > 0 s");
  return o;
}

// Seeded band-limited noise: a 1-MHz grid of Gaussian values, linearly interpolated.
struct Noise {
  std::vector<float> v;
  explicit Noise(double seconds, unsigned seed) : v(static_cast<size_t>(seconds * 1e6) + 16) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.f, 1.f);
    for (auto& x : v) x = g(rng);
  }
  double at(double t) const {
    const double u = std::fmax(0.0, t * 1e6);
    size_t i = static_cast<size_t>(u);
    if (i + 1 >= v.size()) i = v.size() - 2;
    const double f = u - static_cast<double>(i);
    return v[i] * (1 - f) + v[i + 1] * f;
  }
};

struct Stats {
  double mean = 0, sd = 0, min = 0, max = 0;
  size_t n = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  s.n = x.size();
  if (x.empty()) return s;
  s.min = s.max = x[0];
  for (double v : x) {
    s.mean += v;
    s.min = std::fmin(s.min, v);
    s.max = std::fmax(s.max, v);
  }
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.sd += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(x.size()));
  return s;
}
std::vector<double> diffs(const std::vector<double>& t) {
  std::vector<double> d;
  for (size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return d;
}

void write_wav_u8(const std::string& path, int channels, int rate, const std::vector<uint8_t>& interleaved) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("--out: cannot write '" + path + "'");
  auto u32 = [&](uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](uint16_t v) { f.write(reinterpret_cast<const char*>(&v), 2); };
  const auto n = static_cast<uint32_t>(interleaved.size());
  f.write("RIFF", 4); u32(36 + n); f.write("WAVE", 4);
  f.write("fmt ", 4); u32(16); u16(1); u16(static_cast<uint16_t>(channels)); u32(static_cast<uint32_t>(rate));
  u32(static_cast<uint32_t>(rate * channels)); u16(static_cast<uint16_t>(channels)); u16(8);
  f.write("data", 4); u32(n);
  f.write(reinterpret_cast<const char*>(interleaved.data()), n);
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  const std::string dir = PRETOUCH_PB_DIR;
  std::vector<std::string> src = {dir + "/wg006.psm"};
  if (o.board == "seashell") {
    if (o.variant == "listing") src.push_back(dir + "/seashell_missing.psm");
    src.push_back(dir + (o.variant == "listing" ? "/seashell.psm" : "/seashell_corrected.psm"));
  } else {
    src.push_back(dir + "/optical.psm");
  }
  const picoblaze::Program prog = picoblaze::assemble_files(src);

  // ---- analog inputs --------------------------------------------------------------
  Noise n1(o.seconds + 0.01, o.seed), n2(o.seconds + 0.01, o.seed + 1);
  std::vector<std::unique_ptr<SlaveBoard>> boards;
  std::vector<const std::vector<firmware::PinEvent>*> portd_logs;
  const std::vector<double> beam_volts = {4.0, 3.0, 2.0, 0.5};  // ch1..ch4 steady levels
  const double dark = 0.2;
  std::function<double(double)> optical_in;
  const std::vector<firmware::PinEvent>* optical_log = nullptr;
  if (o.board == "optical") {
    // Photodiode amplifier: each channel's emitter is on while its PD(8-ch) pin is
    // high; the output follows with a first-order time constant tau [assumption].
    optical_in = [&, tau = o.optical_tau_s](double t) {
      double v = dark;
      if (!optical_log) return v;
      const auto& log = *optical_log;
      // Last rise and fall of each select pin at or before t (forward scan of the log).
      double tr[5] = {-1, -1, -1, -1, -1}, tf[5] = {-1, -1, -1, -1, -1};
      uint8_t prev = 0;
      for (const auto& e : log) {
        if (e.t > t) break;
        for (int ch = 1; ch <= 4; ++ch) {
          const uint8_t bit = static_cast<uint8_t>(1u << (8 - ch));
          if ((e.portd & bit) && !(prev & bit)) { tr[ch] = e.t; tf[ch] = -1; }
          if (!(e.portd & bit) && (prev & bit)) tf[ch] = e.t;
        }
        prev = e.portd;
      }
      for (int ch = 1; ch <= 4; ++ch) {
        if (tr[ch] < 0) continue;
        const double off = tf[ch] < 0 ? t : tf[ch];  // still selected: on until t
        const double on = 1 - std::exp(-(off - tr[ch]) / tau);
        const double resp = on * std::exp(-(t - off) / tau);
        v += (beam_volts[static_cast<size_t>(ch - 1)] - dark) * resp;
      }
      return v;
    };
  }
  auto seashell_ref = [&](double t) { return 2.5 + 0.4 * std::sin(2 * M_PI * 3000 * t) + 0.3 * n1.at(t); };
  auto seashell_sens = [&](double t) { return 2.5 + 0.8 * std::sin(2 * M_PI * 9000 * t) + 0.3 * n2.at(t); };

  auto make = [&](const std::string& fw, std::function<double(double)> in, const std::string& label) -> std::unique_ptr<SlaveBoard> {
    if (o.avr == "host") {
      auto b = std::make_unique<firmware::AvrBoard>(firmware::firmware_by_name(fw), std::move(in));
      b->power_on(0.0);
      portd_logs.push_back(&b->portd_log());
      return b;
    }
#ifdef PRETOUCH_HAVE_SIMAVR
    auto b = std::make_unique<firmware::SimavrBoard>(std::string(PRETOUCH_AVR_OUT_DIR) + "/" + fw + "_atmega168pa.elf",
                                                     "atmega168pa", label, std::move(in));
    portd_logs.push_back(&b->portd_log());
    return b;
#else
    (void)label;
    throw std::invalid_argument("--avr simavr: this build has no simavr (install libsimavr-dev)");
#endif
  };
  if (o.board == "seashell") {
    boards.push_back(make("seashell", seashell_ref, "reference"));
    boards.push_back(make("seashell", seashell_sens, "sensing"));
  } else {
    boards.push_back(make("optical", optical_in, "optical"));
    optical_log = portd_logs.back();
  }

  // ---- the PicoBlaze and its bus ------------------------------------------------------
  picoblaze::PicoBlaze pb(prog);
  picoblaze::Wg006 bus;
  bus.attach(boards[0].get(), boards.size() > 1 ? boards[1].get() : nullptr);
  const std::string wait_label = o.board == "seashell" ? "wait_for_timerb_overflow_loop" : "wait_for_timera_overflow_loop";
  const int wait_pc = prog.labels.at(wait_label);
  uint64_t idle = 0;
  auto step = [&] {
    const int pc = pb.pc();
    if (pc >= wait_pc && pc < wait_pc + 3) ++idle;  // input, test, jump Z of the wait loop
    pb.step(bus);
  };
  const double t_end = o.seconds;
  for (auto& b : boards)
    b->set_pump([&] {
      if (pb.time() > t_end + 1.0) return false;  // the firmware hung: let the board say so
      step();
      return true;
    });
  while (pb.time() < t_end) step();
  for (auto& b : boards) b->advance_to(pb.time());

  // ---- what the host receives -----------------------------------------------------------
  const auto& bufs = bus.buffers();
  std::vector<double> ts_us;
  for (const auto& hb : bufs)
    ts_us.push_back(static_cast<double>(hb.bytes[0] | (hb.bytes[1] << 8) | (hb.bytes[2] << 16) |
                                        (static_cast<uint32_t>(hb.bytes[3]) << 24)));
  const auto& tm = o.board == "seashell" ? bus.timer_b() : bus.timer_a();
  const double period_s = tm.compare * tm.tick_s;
  const auto iter = stats(diffs(tm.flag_clear_times));
  const double idle_s = static_cast<double>(idle) * 2 / picoblaze::kClockHz;
  const double iters = static_cast<double>(tm.flag_clear_times.size());
  const double work_per_iter = iters > 0 ? (pb.time() - idle_s) / iters : 0;

  std::printf("pretouch firmware co-simulation: board=%s variant=%s avr=%s seconds=%.3f seed=%u\n", o.board.c_str(),
              o.variant.c_str(), o.avr.c_str(), o.seconds, o.seed);
  std::printf("PicoBlaze: %llu instructions (%.3f s at 12.5 MIPS), SPI clock %.1f kHz (divisor %u)\n",
              static_cast<unsigned long long>(pb.instructions()), pb.time(), 12.5e3 / (bus.spi_divisor() + 1),
              bus.spi_divisor());
  std::printf("timer %s: period %.1f us (compare 0x%02X), overflows %llu, missed overflows %llu\n",
              o.board == "seashell" ? "B" : "A", period_s * 1e6, tm.compare,
              static_cast<unsigned long long>(tm.overflows), static_cast<unsigned long long>(tm.missed));
  std::printf("loop iteration: %zu iterations, period mean %.3f us sd %.3f us (min %.3f max %.3f); work per iteration %.3f us vs timer period %.3f us -> %s\n",
              iter.n + 1, iter.mean * 1e6, iter.sd * 1e6, iter.min * 1e6, iter.max * 1e6, work_per_iter * 1e6,
              period_s * 1e6, work_per_iter > period_s ? "OVER BUDGET" : "fits");
  // Per-channel sample instants: the start of each byte clocked from that chip select.
  const int nch = o.board == "seashell" ? 2 : 4;
  const char* names_s[] = {"reference (CS1)", "sensing (CS2)"};
  std::vector<std::vector<double>> ch_t(static_cast<size_t>(nch));
  size_t opt_k = 0;
  for (const auto& b : bus.spi_bytes()) {
    if (o.board == "seashell") {
      if (b.cs >= 1) ch_t[static_cast<size_t>(b.cs - 1)].push_back(b.t_begin);
    } else {
      ch_t[opt_k++ % 4].push_back(b.t_begin);
    }
  }
  const double thesis_rate = o.board == "seashell" ? 44100.0 : 500.0;
  for (int c = 0; c < nch; ++c) {
    const auto d = stats(diffs(ch_t[static_cast<size_t>(c)]));
    const double rate = d.mean > 0 ? 1.0 / d.mean : 0;
    std::printf("channel %s: %zu samples, rate %.1f Hz (thesis %.0f Hz: %+.1f%%), jitter sd %.3f us, p-p %.3f us\n",
                o.board == "seashell" ? names_s[c] : ("ch" + std::to_string(c + 1)).c_str(), d.n + 1, rate,
                thesis_rate, 100 * (rate - thesis_rate) / thesis_rate, d.sd * 1e6, (d.max - d.min) * 1e6);
  }
  const auto bd = stats(diffs(ts_us));
  std::printf("EtherCAT buffers: %zu (512 bytes each), timestamp spacing mean %.1f us sd %.3f us -> %.2f buffers/s%s\n",
              bufs.size(), bd.mean, bd.sd, bd.mean > 0 ? 1e6 / bd.mean : 0.0,
              o.board == "seashell" && bd.mean > 0 ? (", " + std::to_string(254e6 / bd.mean) + " samples/s per channel as the host sees it").c_str() : "");
  std::printf("buffer ready while previous transfer busy: %llu\n", static_cast<unsigned long long>(bus.ready_while_busy()));
  for (size_t i = 0; i < boards.size(); ++i) {
    const firmware::AvrStats* st = nullptr;
    if (auto* h = dynamic_cast<firmware::AvrBoard*>(boards[i].get())) st = &h->stats();
#ifdef PRETOUCH_HAVE_SIMAVR
    if (auto* s = dynamic_cast<firmware::SimavrBoard*>(boards[i].get())) st = &s->stats();
#endif
    if (st)
      std::printf("AVR %zu (%s): INT0 edges %llu (lost %llu), ADC conversions %llu, SPI bytes %llu, write collisions (WCOL) %llu, bytes with no new sample %llu\n",
                  i + 1, o.avr.c_str(), static_cast<unsigned long long>(st->int0_taken), static_cast<unsigned long long>(st->int0_lost),
                  static_cast<unsigned long long>(st->adc_conversions), static_cast<unsigned long long>(st->spi_transfers),
                  static_cast<unsigned long long>(st->spi_wcol), static_cast<unsigned long long>(st->spi_stale));
  }
  if (o.board == "optical" && optical_log) {
    // Select window vs ADC sample-and-hold instant.
    std::vector<double> widths;
    const auto& log = *optical_log;
    for (size_t i = 1; i < log.size(); ++i)
      if ((log[i - 1].portd & 0xF0) && !(log[i].portd & 0xF0)) {
        size_t j = i - 1;
        while (j > 0 && (log[j - 1].portd & 0xF0)) --j;
        widths.push_back(log[i].t - log[j].t);
      }
    const auto w = stats(widths);
    std::printf("optical select pulse: %.2f us mean; ADC S/H 1.5 ADC clocks (12 us at prescaler 128, 16 MHz) after ADSC -> the S/H comes %s the select pulse ends\n",
                w.mean * 1e6, w.mean < 12e-6 ? "AFTER" : "before");
    std::vector<double> sum(4, 0);
    size_t nread = 0;
    for (const auto& hb : bufs) {
      for (int c = 0; c < 4; ++c) sum[static_cast<size_t>(c)] += hb.bytes[static_cast<size_t>(4 + c)];
      ++nread;
    }
    std::printf("optical readings: mean byte per channel (x4 = the host's 10-bit scale):");
    for (int c = 0; c < 4; ++c)
      std::printf(" ch%d %.1f (steady state %.0f)", c + 1, nread ? sum[static_cast<size_t>(c)] / static_cast<double>(nread) : 0.0,
                  std::floor(beam_volts[static_cast<size_t>(c)] / 5.0 * 256));
    std::printf("  [tau %.0f us, assumption]\n", o.optical_tau_s * 1e6);
  }

  if (!o.out.empty()) {
    std::ofstream f(o.out + "/buffers.bin", std::ios::binary);
    if (!f) throw std::invalid_argument("--out: cannot write to '" + o.out + "'");
    for (const auto& hb : bufs) f.write(reinterpret_cast<const char*>(hb.bytes.data()), 512);
    std::vector<uint8_t> inter;
    for (const auto& hb : bufs) {
      if (o.board == "seashell") inter.insert(inter.end(), hb.bytes.begin() + 4, hb.bytes.end());
      else inter.insert(inter.end(), hb.bytes.begin() + 4, hb.bytes.begin() + 8);
    }
    const double r = bd.mean > 0 ? (o.board == "seashell" ? 254e6 / bd.mean : 1e6 / bd.mean) : 1;
    write_wav_u8(o.out + "/channels.wav", nch, static_cast<int>(std::lround(r)), inter);
    std::printf("wrote %s/buffers.bin (%zu x 512 bytes) and %s/channels.wav (%d channels, 8-bit, %ld Hz)\n", o.out.c_str(),
                bufs.size(), o.out.c_str(), nch, std::lround(r));
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "pretouch_fw_cosim: %s\n", e.what());
  return 1;
}
