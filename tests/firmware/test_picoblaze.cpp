// PicoBlaze (KCPSM3) instruction semantics against UG129, the WG006 models, and the
// thesis listings assembled and run.
#include <gtest/gtest.h>

#include "picoblaze.hpp"
#include "wg006.hpp"

using namespace pretouch::picoblaze;

namespace {
struct NullBus : PortBus {
  uint8_t in[256] = {};
  uint8_t out[256] = {};
  bool irq = false;
  uint8_t input(uint8_t p, double) override { return in[p]; }
  void output(uint8_t p, uint8_t v, double) override { out[p] = v; }
  bool interrupt_line() override { return irq; }
};
// Runs `n` instructions of `src`.
PicoBlaze run(const std::string& src, int n, NullBus& bus) {
  PicoBlaze pb(assemble(src));
  for (int i = 0; i < n; ++i) pb.step(bus);
  return pb;
}
PicoBlaze run(const std::string& src, int n) {
  NullBus bus;
  return run(src, n, bus);
}
}  // namespace

TEST(PicoBlazeIsa, AddSetsCarryAndZero) {
  auto pb = run("load s0, ff\nadd s0, 01\n", 2);
  EXPECT_EQ(pb.reg(0), 0x00);
  EXPECT_TRUE(pb.carry());
  EXPECT_TRUE(pb.zero());
  pb = run("load s0, 7f\nadd s0, 01\n", 2);
  EXPECT_EQ(pb.reg(0), 0x80);
  EXPECT_FALSE(pb.carry());
  EXPECT_FALSE(pb.zero());
}

TEST(PicoBlazeIsa, AddcyUsesCarryAndZeroIsTheResultOnly) {
  // 16-bit 0x00FF + 0x0001 = 0x0100: low byte carries into the high byte.
  auto pb = run("load s0, ff\nload s1, 00\nadd s0, 01\naddcy s1, 00\n", 4);
  EXPECT_EQ(pb.reg(0), 0x00);
  EXPECT_EQ(pb.reg(1), 0x01);
  EXPECT_FALSE(pb.carry());
  EXPECT_FALSE(pb.zero());  // KCPSM3: Z reflects this result only (PicoBlaze-6 differs)
}

TEST(PicoBlazeIsa, SubBorrowAndSubcy) {
  auto pb = run("load s0, 00\nsub s0, 01\n", 2);
  EXPECT_EQ(pb.reg(0), 0xFF);
  EXPECT_TRUE(pb.carry());  // borrow
  EXPECT_FALSE(pb.zero());
  pb = run("load s0, 05\nsub s0, 05\n", 2);
  EXPECT_TRUE(pb.zero());
  EXPECT_FALSE(pb.carry());
  // 0x0100 - 0x0001 = 0x00FF with SUBCY propagating the borrow.
  pb = run("load s0, 00\nload s1, 01\nsub s0, 01\nsubcy s1, 00\n", 4);
  EXPECT_EQ(pb.reg(0), 0xFF);
  EXPECT_EQ(pb.reg(1), 0x00);
  EXPECT_FALSE(pb.carry());
  EXPECT_TRUE(pb.zero());
}

TEST(PicoBlazeIsa, CompareLeavesRegisterAndSetsFlags) {
  auto pb = run("load s0, 10\ncompare s0, 20\n", 2);
  EXPECT_EQ(pb.reg(0), 0x10);
  EXPECT_TRUE(pb.carry());  // s0 < kk
  EXPECT_FALSE(pb.zero());
  pb = run("load s0, 20\nload s1, 20\ncompare s0, s1\n", 3);
  EXPECT_TRUE(pb.zero());
  EXPECT_FALSE(pb.carry());
}

TEST(PicoBlazeIsa, TestSetsZeroAndOddParityCarry) {
  auto pb = run("load s0, 07\ntest s0, 03\n", 2);  // 0x03: two ones -> even
  EXPECT_EQ(pb.reg(0), 0x07);
  EXPECT_FALSE(pb.zero());
  EXPECT_FALSE(pb.carry());
  pb = run("load s0, 07\ntest s0, 01\n", 2);  // one one -> odd
  EXPECT_TRUE(pb.carry());
  pb = run("load s0, f0\ntest s0, 0f\n", 2);
  EXPECT_TRUE(pb.zero());
  EXPECT_FALSE(pb.carry());
}

TEST(PicoBlazeIsa, LogicClearsCarry) {
  auto pb = run("load s0, ff\nadd s0, 01\nload s0, f0\nand s0, 0f\n", 4);
  EXPECT_TRUE(pb.zero());
  EXPECT_FALSE(pb.carry());
  pb = run("load s0, ff\nadd s0, 01\nload s0, 0f\nxor s0, ff\n", 4);
  EXPECT_EQ(pb.reg(0), 0xF0);
  EXPECT_FALSE(pb.carry());
  pb = run("load s0, 00\nor s0, 00\n", 2);
  EXPECT_TRUE(pb.zero());
}

TEST(PicoBlazeIsa, LoadDoesNotTouchFlags) {
  auto pb = run("load s0, ff\nadd s0, 01\nload s1, 55\n", 3);
  EXPECT_TRUE(pb.zero());
  EXPECT_TRUE(pb.carry());
}

TEST(PicoBlazeIsa, ShiftsAndRotates) {
  struct C { const char* op; uint8_t in; bool cin; uint8_t out; bool cout; };
  const C cases[] = {
      {"sr0", 0x81, false, 0x40, true}, {"sr1", 0x02, false, 0x81, false}, {"srx", 0x81, false, 0xC0, true},
      {"sra", 0x02, true, 0x81, false}, {"rr", 0x01, false, 0x80, true},   {"sl0", 0x81, false, 0x02, true},
      {"sl1", 0x40, false, 0x81, false}, {"slx", 0x01, false, 0x03, false}, {"sla", 0x40, true, 0x81, false},
      {"rl", 0x80, false, 0x01, true}};
  for (const C& c : cases) {
    // Set C first: load ff, add 01 sets C (and Z); or clear with and.
    std::string src = c.cin ? "load s1, ff\nadd s1, 01\n" : "load s1, 00\nand s1, 00\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "load s0, %02x\n%s s0\n", c.in, c.op);
    auto pb = run(src + buf, 4);
    EXPECT_EQ(pb.reg(0), c.out) << c.op;
    EXPECT_EQ(pb.carry(), c.cout) << c.op;
    EXPECT_EQ(pb.zero(), c.out == 0) << c.op;
  }
  auto pb = run("load s0, 01\nsr0 s0\n", 2);
  EXPECT_TRUE(pb.zero());
  EXPECT_TRUE(pb.carry());
}

TEST(PicoBlazeIsa, ConditionalJumps) {
  // jump NZ loops until s0 reaches 0: 3 x (sub, jump) + load.
  const std::string src = "load s0, 03\nloop: sub s0, 01\njump NZ, loop\nload s1, aa\n";
  auto pb = run(src, 1 + 3 * 2 + 1);
  EXPECT_EQ(pb.reg(1), 0xAA);
  EXPECT_EQ(pb.reg(0), 0x00);
  pb = run("load s0, ff\nadd s0, 01\njump C, yes\nload s1, 11\nyes: load s2, 22\n", 4);
  EXPECT_EQ(pb.reg(1), 0x00);
  EXPECT_EQ(pb.reg(2), 0x22);
  pb = run("load s0, 01\nadd s0, 01\njump NC, yes\nload s1, 11\nyes: load s2, 22\n", 4);
  EXPECT_EQ(pb.reg(2), 0x22);
  EXPECT_EQ(pb.reg(1), 0x00);
}

TEST(PicoBlazeIsa, CallReturnStack) {
  const std::string src =
      "call a\nload s3, 33\njump done\n"
      "a: load s1, 11\ncall b\nreturn\n"
      "b: load s2, 22\nreturn\n"
      "done: jump done\n";
  NullBus bus;
  PicoBlaze pb(assemble(src));
  pb.step(bus);  // call a
  EXPECT_EQ(pb.stack_depth(), 1);
  pb.step(bus);  // load s1
  pb.step(bus);  // call b
  EXPECT_EQ(pb.stack_depth(), 2);
  pb.step(bus);  // load s2
  pb.step(bus);  // return -> after "call b"
  EXPECT_EQ(pb.stack_depth(), 1);
  pb.step(bus);  // return -> address 1
  EXPECT_EQ(pb.pc(), 1);
  pb.step(bus);
  EXPECT_EQ(pb.reg(3), 0x33);
  EXPECT_EQ(pb.stack_depth(), 0);
  // Conditional return only when the condition holds.
  pb = run("call f\nload s5, 55\nf: load s0, 01\nsub s0, 01\nreturn NZ\nreturn Z\n", 6);
  EXPECT_EQ(pb.reg(5), 0x55);
}

TEST(PicoBlazeIsa, StackIs31DeepAndCyclic) {
  // 32 nested calls: the 32nd overwrites the oldest return address.
  const std::string src = "r: call r\n";
  NullBus bus;
  PicoBlaze pb(assemble(src));
  for (int i = 0; i < 32; ++i) pb.step(bus);
  EXPECT_EQ(pb.stack_depth(), 31);
  EXPECT_EQ(pb.stack_overflows(), 1u);
}

TEST(PicoBlazeIsa, ScratchpadAndIndirectPorts) {
  NullBus bus;
  bus.in[0x42] = 0x99;
  auto pb = run("load s0, 5a\nstore s0, 3f\nfetch s1, 3f\nload s2, 42\ninput s3, (s2)\noutput s1, (s2)\n", 6, bus);
  EXPECT_EQ(pb.reg(1), 0x5A);
  EXPECT_EQ(pb.scratch(0x3F), 0x5A);
  EXPECT_EQ(pb.reg(3), 0x99);
  EXPECT_EQ(bus.out[0x42], 0x5A);
}

TEST(PicoBlazeIsa, InterruptPreservesFlagsAndReturns) {
  std::string src = "enable interrupt\nload s0, ff\nadd s0, 01\nload s1, 11\nloop: jump loop\n";
  src += "address 3ff\nload s0, 01\nreturni enable\n";
  // The ISR at 3FF is one instruction then RETURNI: load at 3FF... only 1 slot; put
  // the ISR body elsewhere and jump there, as real programs do.
  src = "enable interrupt\nload s0, ff\nadd s0, 01\nload s1, 11\nloop: jump loop\n"
        "isr: load s7, 77\nand s7, 00\nreturni enable\naddress 3ff\njump isr\n";
  NullBus bus;
  PicoBlaze pb(assemble(src));
  for (int i = 0; i < 3; ++i) pb.step(bus);  // enable, load, add: Z=1 C=1
  bus.irq = true;
  pb.step(bus);  // interrupt response instead of "load s1"
  EXPECT_EQ(pb.pc(), 0x3FF);
  EXPECT_FALSE(pb.interrupt_enabled());
  bus.irq = false;
  pb.step(bus);  // jump isr
  pb.step(bus);  // load s7
  pb.step(bus);  // and s7, 00 -> Z=1 C=0
  EXPECT_FALSE(pb.carry());
  pb.step(bus);  // returni enable
  EXPECT_EQ(pb.pc(), 3);
  EXPECT_TRUE(pb.zero());
  EXPECT_TRUE(pb.carry());  // restored
  EXPECT_TRUE(pb.interrupt_enabled());
  pb.step(bus);
  EXPECT_EQ(pb.reg(1), 0x11);
}

TEST(PicoBlazeIsa, TwoClocksPerInstruction) {
  auto pb = run("l: jump l\n", 125);
  EXPECT_DOUBLE_EQ(pb.time(), 125 * 80e-9);  // 25 MHz, 2 clocks
}

TEST(PicoBlazeAsm, EncodingsMatchOpbasmPb3Table) {
  auto p = assemble("load s1, 2a\nload s1, s2\nadd s3, 01\noutput s0, 71\ninput s0, (s4)\n"
                    "sr0 s5\nrl s6\njump 010\njump NZ, 010\ncall Z, 020\nreturn\nreturn C\n"
                    "returni enable\ndisable interrupt\ntest s0, 01\nsub s0, 01\n");
  const uint32_t expect[] = {0x0012A, 0x01120, 0x18301, 0x2C071, 0x05040, 0x2050E, 0x20602, 0x34010,
                             0x35410, 0x31020, 0x2A000, 0x2B800, 0x38001, 0x3C000, 0x12001, 0x1C001};
  for (size_t i = 0; i < sizeof expect / sizeof expect[0]; ++i) EXPECT_EQ(p.words[i], expect[i]) << i;
}

TEST(PicoBlazeAsm, ErrorsNameTheLine) {
  try {
    assemble("load s0, 00\nload s0, NOT_DEFINED\n", "x.psm");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("x.psm:2"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("NOT_DEFINED"), std::string::npos);
  }
  EXPECT_THROW(assemble("CONSTANT A, 01\nCONSTANT A, 02\n"), std::invalid_argument);
  EXPECT_THROW(assemble("frobnicate s0\n"), std::invalid_argument);
  EXPECT_THROW(assemble_files({}), std::invalid_argument);
}

TEST(Wg006, TimerCountsComparesAndFlagsMissedOverflows) {
  Wg006 bus;
  bus.output(0x08, 0x1C, 0.0);   // timer B compare 28
  bus.output(0x09, 0x00, 0.0);
  EXPECT_EQ(bus.input(0x0A, 27.5e-6), 0);
  EXPECT_EQ(bus.input(0x0A, 28.0e-6), 1);
  bus.output(0x0A, 0x01, 28.1e-6);  // clear
  EXPECT_EQ(bus.input(0x0A, 28.2e-6), 0);
  EXPECT_EQ(bus.input(0x0A, 28e-6 * 4 + 1e-7), 1);  // three more periods, flag never cleared
  EXPECT_EQ(bus.timer_b().overflows, 4u);
  EXPECT_EQ(bus.timer_b().missed, 2u);
}

TEST(Wg006, PressureBufferTimestampIndexAndReady) {
  Wg006 bus;
  bus.output(0x72, 0x00, 0);
  bus.output(0x73, 0x00, 0);
  bus.output(0x70, 0x01, 305419896e-6);  // latch at 0x12345678 us
  for (int p = 0x74; p <= 0x77; ++p) bus.output(0x71, bus.input(static_cast<uint8_t>(p), 0), 0);
  bus.output(0x71, 0xAB, 0);
  EXPECT_EQ(bus.input(0x72, 0), 5);
  bus.output(0x70, 0x02, 1.0);
  ASSERT_EQ(bus.buffers().size(), 1u);
  const auto& b = bus.buffers()[0].bytes;
  EXPECT_EQ(b.size(), 512u);
  EXPECT_EQ(b[0], 0x78);  // LSB first
  EXPECT_EQ(b[3], 0x12);
  EXPECT_EQ(b[4], 0xAB);
  EXPECT_EQ(bus.input(0x70, 1.0 + 1e-6) & 0x04, 0x04);  // busy while it goes out
  EXPECT_EQ(bus.input(0x70, 1.0 + 1e-3) & 0x04, 0x00);
}

TEST(Wg006, SpiByteTimeFollowsTheDivisor) {
  Wg006 bus;
  bus.output(0x02, 0x1E, 0);  // 12.5 MHz / 31 = 403.2 kHz
  bus.output(0x01, 0x04, 0);
  EXPECT_EQ(bus.input(0x00, 19.0e-6) & 1, 1);
  EXPECT_EQ(bus.input(0x00, 19.9e-6) & 1, 0);  // 8 / 403.2 kHz = 19.84 us
  EXPECT_EQ(bus.input(0x01, 20e-6), 0xFF);     // no slave: MISO idles high
}

TEST(PicoBlazeListings, ThesisListingsAssemble) {
  const std::string d = PRETOUCH_PB_DIR;
  auto s = assemble_files({d + "/wg006.psm", d + "/seashell_missing.psm", d + "/seashell.psm"});
  auto o = assemble_files({d + "/wg006.psm", d + "/optical.psm"});
  EXPECT_EQ(s.constants.at("delay_3us_count"), 0x12);
  EXPECT_EQ(o.constants.at("spi_clock_divider"), 0x1E);
  EXPECT_TRUE(s.labels.count("wait_for_timerb_overflow_loop"));
  EXPECT_TRUE(o.labels.count("wait_for_timera_overflow_loop"));
  // Without the documented missing constant the seashell listing does not assemble.
  EXPECT_THROW(assemble_files({d + "/wg006.psm", d + "/seashell.psm"}), std::invalid_argument);
}
