// The avr-gcc ELF files run under simavr must give the same MISO byte streams as the
// host build of the same sources, for the same input and the same master schedule.
#include <gtest/gtest.h>

#include "avr_board.hpp"
#include "scripted_master.hpp"
#include "simavr_board.hpp"
#include "test_inputs.hpp"

using namespace pretouch::firmware;

namespace {
std::string elf(const std::string& fw, const std::string& mcu) {
  return std::string(PRETOUCH_AVR_OUT_DIR) + "/" + fw + "_" + mcu + ".elf";
}

struct Case {
  std::string fw;
  std::string mcu;
};

class SimavrVsHost : public ::testing::TestWithParam<Case> {};

std::vector<SpiTransaction> schedule_for(const std::string& fw, int n) {
  if (fw == "seashell") return regular_schedule(n, 60e-6, 20e-6, 1e6, 2e-6, {0x00, 0x11, 0x22});
  return regular_schedule(n, 500e-6, 40e-6, 12.5e6 / 31, 40e-6, {4, 3, 2, 1});
}
}  // namespace

TEST_P(SimavrVsHost, SameBytesForTheSameInput) {
  const Case c = GetParam();
  const int n = c.fw == "seashell" ? 300 : 40;
  const auto codes = microphone_codes(n, /*seed=*/11);
  const auto sched = schedule_for(c.fw, n);

  AvrBoard host(firmware_by_name(c.fw), held_input(sched, codes));
  host.power_on();
  ScriptedSpiMaster mh(host, sched);
  mh.run();

  SimavrBoard chip(elf(c.fw, c.mcu), c.mcu, c.fw, held_input(sched, codes));
  ScriptedSpiMaster mc(chip, sched);
  mc.run();

  ASSERT_EQ(mh.miso().size(), static_cast<size_t>(n));
  ASSERT_EQ(mc.miso().size(), static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) EXPECT_EQ(static_cast<int>(mc.miso()[k]), static_cast<int>(mh.miso()[k])) << "byte " << k;
  // And both are what the firmware is meant to send (seashell in order, optical one late).
  const int lag = c.fw == "seashell" ? 0 : 1;
  for (int k = lag; k < n; ++k) EXPECT_EQ(mc.miso()[k], codes[k - lag]) << "byte " << k;
  EXPECT_EQ(chip.stats().spi_wcol, 0u);
}

class OpticalSimavrVsHost : public ::testing::TestWithParam<Case> {};

TEST_P(OpticalSimavrVsHost, SelectPinsMatchTheHostModel) {
  const Case c = GetParam();
  const int n = 12;
  const auto sched = schedule_for(c.fw, n);
  auto rising_pins = [](const std::vector<PinEvent>& log) {
    std::vector<int> out;
    uint8_t prev = 0;
    for (const auto& e : log) {
      const uint8_t r = static_cast<uint8_t>(e.portd & ~prev & 0xF0);
      for (int b = 4; b < 8; ++b)
        if (r & (1 << b)) out.push_back(b);
      prev = e.portd;
    }
    return out;
  };
  AvrBoard host(optical_firmware(), [](double) { return 1.0; });
  host.power_on();
  ScriptedSpiMaster mh(host, sched);
  mh.run();
  SimavrBoard chip(elf(c.fw, c.mcu), c.mcu, c.fw, [](double) { return 1.0; });
  ScriptedSpiMaster mc(chip, sched);
  mc.run();
  const auto ph = rising_pins(host.portd_log());
  const auto pc = rising_pins(chip.portd_log());
  ASSERT_EQ(pc.size(), static_cast<size_t>(n));
  EXPECT_EQ(pc, ph);
  // PD7 (ch 1) first: the initial idx = 2 maps to ch 1.
  EXPECT_EQ(pc.front(), 7);
}

TEST(SimavrBoard, BadPathsNameTheParameter) {
  try {
    SimavrBoard b("/nonexistent.elf", "atmega168pa", "x", [](double) { return 0.0; });
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elf_path"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Boards, SimavrVsHost,
                         ::testing::Values(Case{"seashell", "atmega168pa"}, Case{"seashell", "atmega328p"},
                                           Case{"optical", "atmega168pa"}, Case{"optical", "atmega328p"}),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.fw + "_" + i.param.mcu; });

INSTANTIATE_TEST_SUITE_P(Boards, OpticalSimavrVsHost,
                         ::testing::Values(Case{"optical", "atmega168pa"}, Case{"optical", "atmega328p"}),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.mcu; });
