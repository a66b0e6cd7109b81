#include "picoblaze.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pretouch::picoblaze {

// ---------------------------------------------------------------- assembler ----
namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}
std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}
std::vector<std::string> split_operands(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!trim(cur).empty() || !out.empty()) out.push_back(trim(cur));
  return out;
}

// KCPSM3 opcodes (bits 17..12) as opbasm 1.3's PB3 table; the register-register
// form is the constant form + 0x1000.
const std::map<std::string, uint32_t> kTwoOperand = {
    {"load", 0x00000}, {"and", 0x0A000}, {"or", 0x0C000},     {"xor", 0x0E000},   {"test", 0x12000},
    {"compare", 0x14000}, {"add", 0x18000}, {"addcy", 0x1A000}, {"sub", 0x1C000},  {"subcy", 0x1E000},
    {"input", 0x04000}, {"output", 0x2C000}, {"fetch", 0x06000}, {"store", 0x2E000}};
const std::map<std::string, uint32_t> kShift = {
    {"sla", 0x20000}, {"rl", 0x20002}, {"slx", 0x20004}, {"sl0", 0x20006}, {"sl1", 0x20007},
    {"sra", 0x20008}, {"srx", 0x2000A}, {"rr", 0x2000C}, {"sr0", 0x2000E}, {"sr1", 0x2000F}};
const std::map<std::string, uint32_t> kCond = {{"z", 0x1000}, {"nz", 0x1400}, {"c", 0x1800}, {"nc", 0x1C00}};

struct Line {
  int number;
  std::string mnemonic;
  std::vector<std::string> ops;
  int address;
};

[[noreturn]] void fail(const std::string& name, int line, const std::string& msg) {
  throw std::invalid_argument(name + ":" + std::to_string(line) + ": " + msg);
}

int parse_hex(const std::string& s, bool& ok) {
  ok = !s.empty() && s.size() <= 4;
  int v = 0;
  for (char ch : s) {
    if (!std::isxdigit(static_cast<unsigned char>(ch))) {
      ok = false;
      return 0;
    }
    v = v * 16 + (std::isdigit(static_cast<unsigned char>(ch)) ? ch - '0' : std::tolower(ch) - 'a' + 10);
  }
  return v;
}
}  // namespace

Program assemble(const std::string& source, const std::string& name) {
  Program p;
  std::map<std::string, int> regnames;
  for (int i = 0; i < 16; ++i) {
    const char* hx = "0123456789abcdef";
    regnames[std::string("s") + hx[i]] = i;
  }
  std::vector<Line> lines;
  std::istringstream in(source);
  std::string raw;
  int number = 0, addr = 0;
  // Pass 1: labels, constants, addresses.
  while (std::getline(in, raw)) {
    ++number;
    std::string s = raw.substr(0, raw.find(';'));
    s = trim(s);
    while (true) {
      const size_t colon = s.find(':');
      if (colon == std::string::npos) break;
      const std::string label = lower(trim(s.substr(0, colon)));
      if (label.empty() || label.find_first_of(" \t,") != std::string::npos) break;
      if (p.labels.count(label)) fail(name, number, "label '" + label + "' defined twice");
      p.labels[label] = addr;
      s = trim(s.substr(colon + 1));
    }
    if (s.empty()) continue;
    const size_t sp = s.find_first_of(" \t");
    std::string mn = lower(s.substr(0, sp));
    std::string rest = sp == std::string::npos ? "" : trim(s.substr(sp));
    auto ops = split_operands(rest);
    if (mn == "constant") {
      if (ops.size() != 2) fail(name, number, "CONSTANT needs a name and a value");
      bool ok;
      const int v = parse_hex(ops[1], ok);
      if (!ok || v > 0xFF) fail(name, number, "CONSTANT value '" + ops[1] + "' is not an 8-bit hex number");
      const std::string cn = lower(ops[0]);
      if (p.constants.count(cn)) fail(name, number, "CONSTANT '" + ops[0] + "' defined twice");
      p.constants[cn] = v;
      continue;
    }
    if (mn == "namereg") {
      if (ops.size() != 2 || !regnames.count(lower(ops[0]))) fail(name, number, "NAMEREG needs a register and a name");
      regnames[lower(ops[1])] = regnames[lower(ops[0])];
      continue;
    }
    if (mn == "address") {
      bool ok;
      addr = parse_hex(ops.empty() ? "" : ops[0], ok);
      if (!ok || addr >= kProgramSize) fail(name, number, "ADDRESS out of range");
      continue;
    }
    if (addr >= kProgramSize) fail(name, number, "program exceeds 1024 instructions");
    lines.push_back({number, mn, ops, addr});
    ++addr;
    p.size = std::max(p.size, addr);
  }
  // Pass 2: encode.
  auto reg = [&](const Line& l, const std::string& op) {
    auto it = regnames.find(lower(op));
    if (it == regnames.end()) fail(name, l.number, "'" + op + "' is not a register");
    return static_cast<uint32_t>(it->second);
  };
  auto is_reg = [&](const std::string& op) { return regnames.count(lower(op)) > 0; };
  auto value = [&](const Line& l, const std::string& op, int max) {
    auto it = p.constants.find(lower(op));
    if (it != p.constants.end()) return static_cast<uint32_t>(it->second);
    auto lt = p.labels.find(lower(op));
    if (lt != p.labels.end() && max > 0xFF) return static_cast<uint32_t>(lt->second);
    bool ok;
    const int v = parse_hex(op, ok);
    if (!ok) fail(name, l.number, "undefined name '" + op + "'");
    if (v > max) fail(name, l.number, "value '" + op + "' out of range");
    return static_cast<uint32_t>(v);
  };
  std::vector<bool> used(kProgramSize, false);
  for (const Line& l : lines) {
    uint32_t w = 0;
    const auto& o = l.ops;
    if (kTwoOperand.count(l.mnemonic)) {
      if (o.size() != 2) fail(name, l.number, l.mnemonic + " needs two operands");
      const uint32_t base = kTwoOperand.at(l.mnemonic);
      const uint32_t x = reg(l, o[0]);
      std::string b = o[1];
      const bool indirect = b.size() > 2 && b.front() == '(' && b.back() == ')';
      if (indirect) b = trim(b.substr(1, b.size() - 2));
      if (is_reg(b)) {
        w = base | 0x1000 | (x << 8) | (reg(l, b) << 4);
      } else {
        if (indirect) fail(name, l.number, "'(" + b + ")' is not a register");
        const int max = (l.mnemonic == "fetch" || l.mnemonic == "store") ? 0x3F : 0xFF;
        w = base | (x << 8) | value(l, b, max);
      }
    } else if (kShift.count(l.mnemonic)) {
      if (o.size() != 1) fail(name, l.number, l.mnemonic + " needs one register");
      w = kShift.at(l.mnemonic) | (reg(l, o[0]) << 8);
    } else if (l.mnemonic == "jump" || l.mnemonic == "call") {
      const uint32_t base = l.mnemonic == "jump" ? 0x34000 : 0x30000;
      if (o.size() == 1) {
        w = base | value(l, o[0], 0x3FF);
      } else if (o.size() == 2 && kCond.count(lower(o[0]))) {
        w = base | kCond.at(lower(o[0])) | value(l, o[1], 0x3FF);
      } else {
        fail(name, l.number, l.mnemonic + " needs [Z|NZ|C|NC,] address");
      }
    } else if (l.mnemonic == "return") {
      if (o.empty()) {
        w = 0x2A000;
      } else if (o.size() == 1 && kCond.count(lower(o[0]))) {
        w = 0x2A000 | kCond.at(lower(o[0]));
      } else {
        fail(name, l.number, "return takes an optional Z|NZ|C|NC");
      }
    } else if (l.mnemonic == "returni") {
      const std::string a = o.empty() ? "" : lower(o[0]);
      if (a != "enable" && a != "disable") fail(name, l.number, "RETURNI needs ENABLE or DISABLE");
      w = 0x38000 | (a == "enable" ? 1u : 0u);
    } else if (l.mnemonic == "enable" || l.mnemonic == "disable") {
      if (o.empty() || lower(o[0]) != "interrupt") fail(name, l.number, l.mnemonic + " needs INTERRUPT");
      w = 0x3C000 | (l.mnemonic == "enable" ? 1u : 0u);
    } else {
      fail(name, l.number, "unknown instruction '" + l.mnemonic + "'");
    }
    if (used[static_cast<size_t>(l.address)]) fail(name, l.number, "two instructions at one address");
    used[static_cast<size_t>(l.address)] = true;
    p.words[static_cast<size_t>(l.address)] = w;
  }
  return p;
}

Program assemble_files(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::invalid_argument("paths: at least one source file is required");
  std::string all;
  for (const auto& path : paths) {
    std::ifstream f(path);
    if (!f) throw std::invalid_argument("paths: cannot read '" + path + "'");
    std::stringstream ss;
    ss << f.rdbuf();
    all += ss.str();
    all += "\n";
  }
  return assemble(all, paths.back());
}

// ---------------------------------------------------------------- processor ----
void PicoBlaze::reset() {
  pc_ = 0;
  z_ = c_ = ie_ = false;
  sp_ = depth_ = 0;
}

void PicoBlaze::push(int addr) {
  stack_[static_cast<size_t>(sp_)] = static_cast<uint16_t>(addr & 0x3FF);
  sp_ = (sp_ + 1) % kStackDepth;  // cyclic: the 32nd push overwrites the oldest
  if (depth_ == kStackDepth) {
    ++overflows_;
  } else {
    ++depth_;
  }
}

int PicoBlaze::pop() {
  sp_ = (sp_ + kStackDepth - 1) % kStackDepth;
  if (depth_ == 0) {
    ++underflows_;
  } else {
    --depth_;
  }
  return stack_[static_cast<size_t>(sp_)];
}

namespace {
bool parity(uint8_t v) {
  v ^= static_cast<uint8_t>(v >> 4);
  v ^= static_cast<uint8_t>(v >> 2);
  v ^= static_cast<uint8_t>(v >> 1);
  return v & 1;
}
}  // namespace

void PicoBlaze::step(PortBus& bus) {
  bus.tick(time());
  if (ie_ && bus.interrupt_line()) {
    // Interrupt response (UG129): push the address of the instruction that would
    // have run, preserve Z and C, disable interrupts, go to 3FF. Two cycles.
    push(pc_);
    pz_ = z_;
    pc_flag_ = c_;
    ie_ = false;
    pc_ = 0x3FF;
    ++count_;
    return;
  }
  const uint32_t w = prog_.words[static_cast<size_t>(pc_)];
  const int next = (pc_ + 1) & 0x3FF;
  const uint32_t op = (w >> 12) & 0x3F;
  const int x = static_cast<int>((w >> 8) & 0xF);
  const uint8_t kk = static_cast<uint8_t>(w & 0xFF);
  const uint8_t sy = s_[(w >> 4) & 0xF];
  const bool regform = op & 1;
  const uint8_t b = regform ? sy : kk;
  const int addr = static_cast<int>(w & 0x3FF);
  ++count_;
  pc_ = next;
  auto cond_ok = [&]() {
    if (!(w & 0x1000)) return true;
    switch ((w >> 10) & 3) {
      case 0: return z_;
      case 1: return !z_;
      case 2: return c_;
      default: return !c_;
    }
  };
  uint8_t& r = s_[static_cast<size_t>(x)];
  switch (op & 0x3E) {
    case 0x00: r = b; break;                                                          // LOAD
    case 0x0A: r = static_cast<uint8_t>(r & b); z_ = r == 0; c_ = false; break;       // AND
    case 0x0C: r = static_cast<uint8_t>(r | b); z_ = r == 0; c_ = false; break;       // OR
    case 0x0E: r = static_cast<uint8_t>(r ^ b); z_ = r == 0; c_ = false; break;       // XOR
    case 0x12: {                                                                      // TEST
      const uint8_t t = static_cast<uint8_t>(r & b);
      z_ = t == 0;
      c_ = parity(t);  // odd number of ones in the result
      break;
    }
    case 0x14: z_ = r == b; c_ = r < b; break;                                        // COMPARE
    case 0x18:
    case 0x1A: {                                                                      // ADD, ADDCY
      const int cin = (op & 0x3E) == 0x1A && c_ ? 1 : 0;
      const int sum = r + b + cin;
      r = static_cast<uint8_t>(sum);
      c_ = sum > 0xFF;
      z_ = r == 0;
      break;
    }
    case 0x1C:
    case 0x1E: {                                                                      // SUB, SUBCY
      const int bin = (op & 0x3E) == 0x1E && c_ ? 1 : 0;
      const int diff = r - b - bin;
      r = static_cast<uint8_t>(diff);
      c_ = diff < 0;  // borrow
      z_ = r == 0;
      break;
    }
    case 0x04: r = bus.input(b, time()); break;                                       // INPUT
    case 0x2C: bus.output(b, r, time()); break;                                       // OUTPUT (state already advanced)
    case 0x06: r = ram_[b & 63]; break;                                               // FETCH
    case 0x2E: ram_[b & 63] = r; break;                                               // STORE
    case 0x20: {                                                                      // shifts and rotates
      const uint8_t v = r;
      const int kind = static_cast<int>(w & 0xF);
      uint8_t res = 0;
      bool cout = false;
      if (kind & 0x8) {  // right
        cout = v & 1;
        uint8_t in7 = 0;
        switch (kind) {
          case 0x0E: in7 = 0; break;              // SR0
          case 0x0F: in7 = 0x80; break;           // SR1
          case 0x0A: in7 = v & 0x80; break;       // SRX
          case 0x08: in7 = c_ ? 0x80 : 0; break;  // SRA
          case 0x0C: in7 = cout ? 0x80 : 0; break;  // RR
          default: throw std::runtime_error("picoblaze: invalid shift code at " + std::to_string(pc_ - 1));
        }
        res = static_cast<uint8_t>((v >> 1) | in7);
      } else {
        cout = v & 0x80;
        uint8_t in0 = 0;
        switch (kind) {
          case 0x06: in0 = 0; break;             // SL0
          case 0x07: in0 = 1; break;             // SL1
          case 0x04: in0 = v & 1; break;         // SLX
          case 0x00: in0 = c_ ? 1 : 0; break;    // SLA
          case 0x02: in0 = cout ? 1 : 0; break;  // RL
          default: throw std::runtime_error("picoblaze: invalid shift code at " + std::to_string(pc_ - 1));
        }
        res = static_cast<uint8_t>((v << 1) | in0);
      }
      r = res;
      c_ = cout;
      z_ = res == 0;
      break;
    }
    case 0x34: if (cond_ok()) pc_ = addr; break;                                      // JUMP
    case 0x30: if (cond_ok()) { push(next); pc_ = addr; } break;                      // CALL
    case 0x2A: if (cond_ok()) pc_ = pop(); break;                                     // RETURN
    case 0x38:                                                                        // RETURNI
      pc_ = pop();
      z_ = pz_;
      c_ = pc_flag_;
      ie_ = w & 1;
      break;
    case 0x3C: ie_ = w & 1; break;                                                    // ENABLE/DISABLE INTERRUPT
    default:
      throw std::runtime_error("picoblaze: invalid opcode " + std::to_string(w) + " at " + std::to_string(pc_ - 1));
  }
}

}  // namespace pretouch::picoblaze
