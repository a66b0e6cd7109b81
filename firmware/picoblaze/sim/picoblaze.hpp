// PicoBlaze (KCPSM3) instruction-set simulator and assembler.
//
// Semantics follow Xilinx UG129 (PicoBlaze 8-bit Embedded Microcontroller User
// Guide, KCPSM3): 16 registers, 64-byte scratchpad, 1024 x 18-bit program store,
// a 31-deep cyclic call/return stack, flags Z and C, every instruction (and the
// interrupt response) 2 clock cycles. The assembler takes the KCPSM3 syntax the
// thesis listings use (CONSTANT, NAMEREG, ADDRESS, labels, hexadecimal values) and
// emits the same opcodes as opbasm -3 (checked by a ctest test when opbasm exists).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pretouch::picoblaze {

constexpr int kProgramSize = 1024;
constexpr int kStackDepth = 31;
constexpr double kClockHz = 25e6;        // WG006 FPGA clock (docs/reference.md section 5)
constexpr int kClocksPerInstruction = 2;

struct Program {
  std::array<uint32_t, kProgramSize> words{};   ///< 18-bit instructions
  std::map<std::string, int> labels;            ///< lower-case label -> address
  std::map<std::string, int> constants;         ///< lower-case name -> value
  int size = 0;                                 ///< highest used address + 1
};

/// Assembles KCPSM3 source. Throws std::invalid_argument with "<name>:<line>: ..."
/// for any error (unknown instruction, undefined name, value out of range, ...).
Program assemble(const std::string& source, const std::string& name = "source");
/// Reads files and concatenates them in order (include files first), then assembles.
Program assemble_files(const std::vector<std::string>& paths);

/// I/O seen by the processor. `t` is the time (s) at which the port access happens.
class PortBus {
 public:
  virtual ~PortBus() = default;
  virtual uint8_t input(uint8_t port, double t) = 0;
  virtual void output(uint8_t port, uint8_t value, double t) = 0;
  /// Called before each instruction: lets peripherals finish what is due by t.
  virtual void tick(double t) { (void)t; }
  /// Level of the INTERRUPT input.
  virtual bool interrupt_line() { return false; }
};

class PicoBlaze {
 public:
  explicit PicoBlaze(const Program& p) : prog_(p) { reset(); }
  /// Reset as the KCPSM3 RESET input: pc 0, flags and interrupt enable cleared,
  /// stack emptied; registers and scratchpad keep their contents (as the hardware).
  void reset();
  /// Executes one instruction (or the interrupt response). State is updated before
  /// any port access, so a peripheral may re-enter step() from an output callback.
  void step(PortBus& bus);

  uint64_t instructions() const { return count_; }
  double time() const { return static_cast<double>(count_) * kClocksPerInstruction / kClockHz; }
  int pc() const { return pc_; }
  bool zero() const { return z_; }
  bool carry() const { return c_; }
  bool interrupt_enabled() const { return ie_; }
  uint8_t reg(int i) const { return s_[i & 15]; }
  void set_reg(int i, uint8_t v) { s_[i & 15] = v; }
  uint8_t scratch(int i) const { return ram_[i & 63]; }
  int stack_depth() const { return depth_; }
  uint64_t stack_overflows() const { return overflows_; }
  uint64_t stack_underflows() const { return underflows_; }

 private:
  void push(int addr);
  int pop();
  Program prog_;
  std::array<uint8_t, 16> s_{};
  std::array<uint8_t, 64> ram_{};
  std::array<uint16_t, kStackDepth> stack_{};
  int sp_ = 0, depth_ = 0;
  int pc_ = 0;
  bool z_ = false, c_ = false, ie_ = false, pz_ = false, pc_flag_ = false;
  uint64_t count_ = 0, overflows_ = 0, underflows_ = 0;
};

}  // namespace pretouch::picoblaze
