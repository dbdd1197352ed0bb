// The status every computation of the core returns (the real-time path never throws), and the
// message that says why a result is not Ok.
#pragma once

namespace cdpr {

enum class Status {
  Ok = 0,        // result valid
  Infeasible,    // the feasible set is empty (heuristic TDAs: their point is outside the limits); result
                 // is the least-violating tensions the method gives
  Singular,      // the wrench matrix is rank deficient (singular pose) or a solve met a singular matrix
  NotConverged,  // an iterative method hit its iteration cap; result is the last iterate
  InvalidInput,  // wrong size, non-finite number or out-of-range setting
};

// The status as the lower-case string used by the Python API ("ok", "infeasible", ...).
inline const char* to_string(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::Infeasible: return "infeasible";
    case Status::Singular: return "singular";
    case Status::NotConverged: return "not_converged";
    case Status::InvalidInput: return "invalid_input";
  }
  return "invalid_input";
}

// Every result that carries a Status also carries `const char* message`: "" when Ok, otherwise one
// line that says what went wrong, naming the input or setting at fault. Messages are string
// literals (static storage), so setting one never allocates; a caller may keep the pointer.
inline constexpr const char* kNoMessage = "";

}  // namespace cdpr
