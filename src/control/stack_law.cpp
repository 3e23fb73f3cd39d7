#include "hitrack/control/stack_law.hpp"

namespace hitrack {

StackLaw::~StackLaw() = default;

}  // namespace hitrack
