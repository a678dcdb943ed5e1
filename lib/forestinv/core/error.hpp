#pragma once
// The one exception type of the library. Messages say what went wrong and where
// (file, topic, stage, key); only main() catches it and maps it to an exit code.
#include <stdexcept>
#include <string>

namespace forestinv {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace forestinv
