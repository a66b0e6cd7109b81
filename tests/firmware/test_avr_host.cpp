// Host harness tests: the thesis firmware, compiled for the PC against the register
// shim, driven by a scripted SPI master.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avr_board.hpp"
#include "scripted_master.hpp"
#include "test_inputs.hpp"

using namespace pretouch::firmware;

namespace {
constexpr uint16_t PORTD = 0x2B, DDRD = 0x2A, DDRB = 0x24, EIMSK = 0x3D, EICRA = 0x69;
constexpr uint16_t SPCR = 0x4C, SREG = 0x5F, ADCSRA = 0x7A, ADMUX = 0x7C;
}  // namespace

TEST(AvrHostSeashell, ConfiguresRegistersAsTheListing) {
  AvrBoard b(seashell_firmware(), [](double) { return 0.0; });
  b.power_on();
  EXPECT_EQ(b.reg(ADMUX), 0x60);   // REFS0 | ADLAR: AVCC, left adjusted, ADC0
  EXPECT_EQ(b.reg(ADCSRA), 0x8A);  // ADEN | ADIE | ADPS1 (prescaler 4)
  EXPECT_EQ(b.reg(SPCR), 0x40);    // SPE, slave
  EXPECT_EQ(b.reg(DDRB), 0x10);    // MISO (PB4) output
  EXPECT_EQ(b.reg(EIMSK), 0x01);   // INT0
  EXPECT_EQ(b.reg(EICRA), 0x02);   // ISC01: falling edge
  EXPECT_EQ(b.reg(PORTD) & 0x04, 0x04);  // pull-up on PD2
  EXPECT_TRUE(b.reg(SREG) & 0x80);       // sei() reached SREG.I
}

TEST(AvrHostSeashell, ReturnsLeftAdjustedSamplesInOrder) {
  const int n = 200;
  const auto codes = microphone_codes(n, /*seed=*/7);
  auto sched = regular_schedule(n, 60e-6, 20e-6, 1e6, 2e-6, {0x00});
  AvrBoard b(seashell_firmware(), held_input(sched, codes));
  b.power_on();
  ScriptedSpiMaster m(b, sched);
  m.run();
  ASSERT_EQ(m.miso().size(), static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) EXPECT_EQ(m.miso()[k], codes[k]) << "sample " << k;
  EXPECT_EQ(b.stats().adc_conversions, static_cast<uint64_t>(n));
  EXPECT_EQ(b.stats().spi_wcol, 0u);
}

TEST(AvrHostSeashell, TenBitResultIsTruncatedToTheHighByte) {
  // 10-bit code 0x3FD (just under full scale) -> ADCH 0xFF; 0x002 -> 0x00.
  auto sched = regular_schedule(2, 60e-6, 20e-6, 1e6, 2e-6, {0});
  const std::vector<double> volts = {0x3FD * 5.0 / 1024 + 1e-4, 0x002 * 5.0 / 1024 + 1e-4};
  AvrBoard b(seashell_firmware(), [&](double t) { return t < sched[1].t_cs_fall ? volts[0] : volts[1]; });
  b.power_on();
  ScriptedSpiMaster m(b, sched);
  m.run();
  EXPECT_EQ(m.miso()[0], 0xFF);
  EXPECT_EQ(m.miso()[1], 0x00);
}

TEST(AvrHostSeashell, ByteTooEarlyIsLostToAWriteCollision) {
  // The master clocks 1 us after the select: the conversion (>= 3.25 us) is not done,
  // the ADC handler's SPDR write lands during the byte and is lost (WCOL).
  auto sched = regular_schedule(10, 60e-6, 1e-6, 1e6, 2e-6, {0x5A});
  AvrBoard b(seashell_firmware(), [](double) { return 2.5; });
  b.power_on();
  ScriptedSpiMaster m(b, sched);
  m.run();
  // The first conversion (25 ADC clocks) finishes just after the first byte, so its
  // sample goes out one transfer late; every later write collides.
  EXPECT_EQ(b.stats().spi_wcol, 9u);
  EXPECT_EQ(m.miso()[1], 0x80);
  for (size_t k = 2; k < m.miso().size(); ++k) EXPECT_EQ(m.miso()[k], 0x5A) << k;  // echo of the master
}

TEST(AvrHostOptical, SelectsChannelsLaggingIdxByOne) {
  const int n = 12;
  // PicoBlaze A.8 sends s2 = 4,3,2,1 in each buffer.
  auto sched = regular_schedule(n, 500e-6, 40e-6, 12.5e6 / 31, 40e-6, {4, 3, 2, 1});
  AvrBoard b(optical_firmware(), [](double) { return 1.0; });
  b.power_on();
  ScriptedSpiMaster m(b, sched);
  m.run();
  // Select pulses: PORTD bits 4..7 go high then low once per transaction.
  std::vector<int> selected;
  uint8_t prev = b.portd_log().empty() ? 0 : 0x04;
  for (const auto& e : b.portd_log()) {
    const uint8_t rising = static_cast<uint8_t>(e.portd & ~prev & 0xF0);
    if (rising) {
      int bit = 0;
      while (!(rising & (1 << bit))) ++bit;
      EXPECT_EQ(rising, 1 << bit) << "one select pin at a time";
      selected.push_back(8 - bit);  // PORTD |= _BV(8-ch)
    }
    prev = e.portd;
  }
  ASSERT_EQ(selected.size(), static_cast<size_t>(n));
  // First handler uses the initial idx = 2 -> ch 1; then idx is the byte received
  // in the previous transfer: 4 -> 3, 3 -> 4, 2 -> 1, 1 -> 2 (idx_to_ch = {2,1,4,3}).
  const int expected[] = {1, 3, 4, 1, 2, 3, 4, 1, 2, 3, 4, 1};
  for (int k = 0; k < n; ++k) EXPECT_EQ(selected[k], expected[k]) << "transaction " << k;
  // Channel order 1-2-3-4 means PD7 -> PD6 -> PD5 -> PD4.
  EXPECT_EQ(b.reg(DDRD) & 0xF0, 0xF0);
  EXPECT_EQ(b.reg(PORTD) & 0xF0, 0x00);  // de-selected after each handler
}

TEST(AvrHostOptical, DataLagsTheSelectByOneTransfer) {
  // The ADC handler cannot run while INT0's handler busy-waits on SPIF, so the byte
  // of transfer k is the conversion started in transfer k-1.
  const int n = 16;
  const auto codes = microphone_codes(n, /*seed=*/3);
  auto sched = regular_schedule(n, 500e-6, 40e-6, 12.5e6 / 31, 40e-6, {4, 3, 2, 1});
  AvrBoard b(optical_firmware(), held_input(sched, codes));
  b.power_on();
  ScriptedSpiMaster m(b, sched);
  m.run();
  ASSERT_EQ(m.miso().size(), static_cast<size_t>(n));
  EXPECT_EQ(m.miso()[0], 0x00);  // nothing converted yet: SPDR's reset value
  for (int k = 1; k < n; ++k) EXPECT_EQ(m.miso()[k], codes[k - 1]) << "transfer " << k;
}

TEST(AvrHostOptical, HangsLoudlyWhenTheMasterStops) {
  // CS falls but no byte is ever clocked: the handler's busy-wait cannot finish.
  std::vector<SpiTransaction> none;
  AvrBoard b(optical_firmware(), [](double) { return 0.0; });
  b.power_on();
  b.set_pump([] { return false; });
  EXPECT_THROW(b.set_chip_select(false, 1e-3), std::runtime_error);
}

TEST(AvrHostHarness, BadParametersNameThemselves) {
  try {
    regular_schedule(4, 1e-6, 40e-6, 1e6, 1e-6, {1});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("period_s"), std::string::npos);
  }
  try {
    firmware_by_name("sonar");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("firmware name"), std::string::npos);
  }
}
