// Fuzz target: the DMC program runner (drivers/galil/dmc_program.h), which
// the emulated controller runs generated brake programs with. The input is
// a program's text: it must either be refused with std::invalid_argument
// naming a line, or run from #AUTO for 100 ms of controller time against a
// controller of variables and axes, never taking more lines than that time
// allows, and stopping only with a named error or at its end.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include "armguard/drivers/galil/dmc_program.h"

namespace {

using armguard::drivers::DmcMachine;
using armguard::drivers::DmcProgram;

void Check(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "contract broken: %s\n", what);
    std::abort();
  }
}

class Machine final : public DmcMachine {
 public:
  bool Read(std::string_view operand, double* value) const override {
    if (operand == "TIME" || operand == "_TM" || operand == "_TPA" || operand == "_MOA") {
      *value = operand == "_TM" ? 1000.0 : 1.0;
      return true;
    }
    const auto found = variables_.find(std::string(operand));
    if (found == variables_.end()) return false;
    *value = found->second;
    return true;
  }
  bool Assign(std::string_view name, double value) override {
    if (variables_.size() >= 510 && variables_.count(std::string(name)) == 0) return false;
    variables_[std::string(name)] = value;
    return true;
  }
  bool SetOffset(int axis, double volts) override {
    Check(volts >= -10.0 && volts <= 10.0, "OF beyond the outputs' range reached the machine");
    return axis < 8;
  }
  void MotorsOff(std::string_view) override {}

 private:
  std::map<std::string, double> variables_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    DmcProgram program(text);
    Machine machine;
    try {
      program.Start("#AUTO", 0.0);
    } catch (const std::invalid_argument& e) {
      Check(std::string(e.what()).find("no label #AUTO") != std::string::npos, "Start's error");
      return 0;
    }
    for (double ms = 0.0; ms <= 100.0 && program.running(); ms += 1.0) program.Advance(ms, machine);
    // 40 us a line: at most 2501 lines in 100 ms.
    Check(program.lines_executed() <= 2501, "more lines than the controller's time allows");
    Check(program.running() || program.error().empty() || program.error().substr(0, 5) == "line ",
          "an error that does not name its line");
  } catch (const std::invalid_argument& e) {
    Check(std::string(e.what()).substr(0, 17) == "DMC program line ", "a refusal without its line");
  }
  return 0;
}
