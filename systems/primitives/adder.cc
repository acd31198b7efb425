#include "armguard/systems/primitives/adder.h"

#include <stdexcept>

namespace armguard::systems {

Adder::Adder(int num_inputs, int size) {
  if (num_inputs < 1) {
    throw std::invalid_argument("Adder: num_inputs " + std::to_string(num_inputs) +
                                " must be >= 1");
  }
  for (int i = 0; i < num_inputs; ++i) DeclareVectorInputPort("input" + std::to_string(i), size);
  DeclareVectorOutputPort("sum", size, [this](const Context& context, Eigen::VectorXd* y) {
    y->setZero();
    for (int i = 0; i < num_input_ports(); ++i) *y += EvalInput(context, i);
  });
}

}  // namespace armguard::systems
