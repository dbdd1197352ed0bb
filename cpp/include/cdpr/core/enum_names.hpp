// The parsing half of an enum's to_string / *_from_string pair: the enumerator whose to_string
// is `name`, found by trying each of the Count enumerators 0..Count-1 in turn.
#pragma once
#include <cstring>

namespace cdpr {

template <typename Enum, int Count>
bool enum_from_name(const char* name, Enum& out) {
  for (int k = 0; k < Count; ++k) {
    const auto value = static_cast<Enum>(k);
    if (std::strcmp(name, to_string(value)) == 0) {
      out = value;
      return true;
    }
  }
  return false;
}

}  // namespace cdpr
