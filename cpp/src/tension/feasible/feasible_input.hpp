// What the feasible-set solvers (polygon.cpp: r = 2; polytope.cpp: r = 1, 3, 4) share beyond
// tension_limits.hpp: the orthonormality their basis N must have, and the messages they all give.
#pragma once
#include "cdpr/tension/tension_limits.hpp"

// The literal of kOrthonormalTolerance, for the message that states it (tension_limits.hpp:
// CDPR_STRINGIFY).
#define CDPR_ORTHONORMAL_TOLERANCE 1e-6

namespace cdpr {

// N is accepted as orthonormal when |N^T N - I| <= kOrthonormalTolerance entrywise. The solvers
// measure lam in newtons (|N d| = |d|), so such a basis changes a distance by at most a part in
// 10^6, while the tension space's own N is orthonormal to rounding (1e-15): what fails is a basis
// that is not orthonormal at all (unnormalised, or a null space of another kind), by far more.
inline constexpr double kOrthonormalTolerance = CDPR_ORTHONORMAL_TOLERANCE;

inline constexpr const char* kNotOrthonormalMessage =
    "invalid input: N's columns are not orthonormal (|N^T N - I| > " CDPR_STRINGIFY(CDPR_ORTHONORMAL_TOLERANCE) ")";
inline constexpr const char* kToleranceSettingMessage = "invalid input: tolerance must be finite and >= 0";
inline constexpr const char* kLeastViolatingLamMessage =
    "infeasible: no lam keeps every tension within its limits; least-violating tensions returned";

}  // namespace cdpr
